//! Morrell's C-model (continuum model) of a tumbling mill's net power draw: an empirical
//! correlation for the charge's toe and shoulder, fitted to laboratory and industrial mills,
//! and the rate at which the charge gains potential and kinetic energy in that shape
//! (Morrell 1996, Trans. IMM C105, C54-C62; Napier-Munn et al. 1996, JKMRC monograph,
//! ch. 6). Cylindrical section only, dry charge (no slurry pool), SI units.
//! docs/validation.md ("Lifter mill power against Morrell's C-model") lists the equations,
//! the coefficients and where they were read.

use std::f64::consts::PI;

const G: f64 = 9.81;

/// The mill and its charge.
#[derive(Clone, Copy, Debug)]
pub struct Mill {
    /// Radius inside the liners, m.
    pub radius: f64,
    /// Length of the cylindrical section, m.
    pub length: f64,
    /// Bulk density of the charge (solid density times packing fraction), kg/m^3.
    pub density: f64,
}

/// The model's charge shape and power at one fill and speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Power {
    /// Toe and shoulder angles, rad (Morrell's convention: from the horizontal, the toe
    /// beyond pi/2 and the shoulder below it).
    pub toe: f64,
    pub shoulder: f64,
    /// Radius of the charge's inner surface, m.
    pub inner_radius: f64,
    /// The potential-energy (lift) and kinetic-energy terms of the net power, W.
    pub lift: f64,
    pub kinetic: f64,
}

impl Power {
    /// Net power, W.
    pub fn net(&self) -> f64 {
        self.lift + self.kinetic
    }
}

/// Critical speed, rev/s: `N_c = 42.3 / sqrt(D)` RPM, D in m.
pub fn critical_speed(radius: f64) -> f64 {
    42.3 / (2.0 * radius).sqrt() / 60.0
}

/// Toe and shoulder angles (Morrell's Eqs. for theta_T and theta_S) at fill `j` and fraction
/// of critical speed `phi`:
/// `theta_T = 2.5307 (1.2796 - J)(1 - exp(-19.42 (phi_c - phi))) + pi/2`,
/// `theta_S = pi/2 - (theta_T - pi/2)((0.3386 + 0.1041 phi) + (1.54 - 2.5673 phi) J)`,
/// with `phi_c = max(phi, 0.35 (3.364 - J))`, the speed at which the charge centrifuges.
pub fn toe_and_shoulder(j: f64, phi: f64) -> (f64, f64) {
    let phi_c = phi.max(0.35 * (3.364 - j));
    let toe = 2.5307 * (1.2796 - j) * (1.0 - (-19.42 * (phi_c - phi)).exp()) + PI / 2.0;
    let shoulder =
        PI / 2.0 - (toe - PI / 2.0) * ((0.3386 + 0.1041 * phi) + (1.54 - 2.5673 * phi) * j);
    (toe, shoulder)
}

/// The model at fill `j` (charge volume, voids included, over the mill volume) and fraction
/// of critical speed `phi`. The inner surface radius comes from the charge's time in the
/// rising shell, `t_c = (2 pi - theta_T + theta_S) / (2 pi N/2)`, against its free fall from
/// the shoulder at the mean radius `r = R/2 (1 + sqrt(1 - 2 pi J / (2 pi + theta_S -
/// theta_T)))`, `t_f = sqrt(2 r (sin theta_S - sin theta_T) / g)`:
/// `r_i = R sqrt(1 - 2 pi beta J / (2 pi + theta_S - theta_T))`, `beta = t_c / (t_f + t_c)`.
/// The net power is Morrell's
/// `P = pi g L N R / (3 (R - z r_i)) (2 R^3 - 3 z R^2 r_i + r_i^3 (3z - 2)) rho (sin theta_S -
/// sin theta_T) + L rho (N R pi / (R - z r_i))^3 ((R - z r_i)^4 - r_i^4 (z - 1)^4)`,
/// `z = (1 - J)^0.4532`, N the mill speed in rev/s.
pub fn power(mill: &Mill, j: f64, phi: f64) -> Power {
    let Mill {
        radius: r,
        length: l,
        density: rho,
    } = *mill;
    let n = phi * critical_speed(r);
    let (toe, shoulder) = toe_and_shoulder(j, phi);
    let span = 2.0 * PI + shoulder - toe;
    let r_mean = r / 2.0 * (1.0 + (1.0 - 2.0 * PI * j / span).sqrt());
    let t_c = (2.0 * PI - toe + shoulder) / (2.0 * PI * n / 2.0);
    let t_f = (2.0 * r_mean * (shoulder.sin() - toe.sin()) / G).sqrt();
    let beta = t_c / (t_f + t_c);
    let r_i = r * (1.0 - 2.0 * PI * beta * j / span).sqrt();
    let z = (1.0 - j).powf(0.4532);
    let arm = r - z * r_i;
    let lift = PI * G * l * n * r / (3.0 * arm)
        * (2.0 * r.powi(3) - 3.0 * z * r * r * r_i + r_i.powi(3) * (3.0 * z - 2.0))
        * rho
        * (shoulder.sin() - toe.sin());
    let kinetic =
        l * rho * (n * r * PI / arm).powi(3) * (arm.powi(4) - r_i.powi(4) * (z - 1.0).powi(4));
    Power {
        toe,
        shoulder,
        inner_radius: r_i,
        lift,
        kinetic,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DRUM: Mill = Mill {
        radius: 0.1205,
        length: 0.064,
        density: 1473.6,
    };

    /// Against bench/morrell/morrell.py, a second implementation written apart from this one
    /// from the same equations (its output, `python3 bench/morrell/morrell.py`). Both are
    /// double precision with the same operations up to their order: 1e-12 relative.
    #[test]
    fn agrees_with_the_second_implementation() {
        let cases = [
            (
                DRUM,
                0.192,
                0.5,
                [
                    4.323166000359128,
                    0.36011368037993674,
                    0.08946010648377693,
                    1.3073485999338819,
                    0.07425764930506867,
                ],
            ),
            (
                DRUM,
                0.384,
                0.75,
                [
                    3.829631876074167,
                    0.9639542835085924,
                    0.07560988165601522,
                    3.1598088833005398,
                    0.3807926725869721,
                ],
            ),
            (
                DRUM,
                0.384,
                0.9,
                [
                    3.6962672834078893,
                    1.2809009624949788,
                    0.08273322331394178,
                    3.4693927045123814,
                    0.5924394546920427,
                ],
            ),
            (
                Mill {
                    radius: 2.5,
                    length: 6.0,
                    density: 4650.0,
                },
                0.35,
                0.75,
                [
                    3.917025320303131,
                    0.9097257783702583,
                    1.6370584741871241,
                    1761873.2634604224,
                    205285.1957424569,
                ],
            ),
        ];
        for (mill, j, phi, want) in cases {
            let p = power(&mill, j, phi);
            let got = [p.toe, p.shoulder, p.inner_radius, p.lift, p.kinetic];
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g - w).abs() <= 1e-12 * w.abs(),
                    "J {j} phi {phi}: {g} against {w}"
                );
            }
        }
    }

    /// Power is proportional to the length and to the charge density (both enter only as
    /// factors), and the critical speed is 42.3 / sqrt(D) RPM.
    #[test]
    fn scales_with_length_and_density() {
        let p = power(&DRUM, 0.3, 0.7).net();
        let longer = Mill {
            length: 3.0 * DRUM.length,
            density: 0.5 * DRUM.density,
            ..DRUM
        };
        let q = power(&longer, 0.3, 0.7).net();
        assert!((q / p - 1.5).abs() < 1e-14);
        assert!((critical_speed(0.5) * 60.0 - 42.3).abs() < 1e-12);
    }

    /// Below the centrifuging speed the toe lies beyond the bottom of the mill (theta_T > 3
    /// pi / 2 is not reached) and the shoulder above the horizontal: sin theta_S > sin theta_T,
    /// so the lift term is positive.
    #[test]
    fn the_charge_is_lifted_at_every_fill_and_speed_of_the_study() {
        for j in [0.1, 0.2, 0.3, 0.4, 0.45] {
            for phi in [0.5, 0.6, 0.7, 0.8, 0.9] {
                let p = power(&DRUM, j, phi);
                assert!(p.toe > PI / 2.0 && p.toe < 1.5 * PI, "J {j} phi {phi}");
                assert!(p.shoulder.sin() > p.toe.sin());
                assert!(p.lift > 0.0 && p.kinetic > 0.0);
            }
        }
    }
}
