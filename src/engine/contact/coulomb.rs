//! What the tangential laws of the paper's Table 2 share: the trial force of Eq. 5, the Coulomb
//! limit of Eqs. 6-7 and the Maw/Tsuji rescaling of the stored displacement (Eq. 8), and the
//! micro-slip spring of LTHt and ZZYt.

use super::axes::History;
use super::{Contact, Loads, NormalForce};
use crate::Vec3;
use crate::engine::material::Material;

/// One step of a Table 2 law with friction `mu`, whose `(k_t, eta_t)` follow from `|d_t|` by
/// `coefficients`; adds `F_t` to `loads` and returns `k_t`.
///
/// - Eq. 5: trial force `F_t0 = -k_t d_t - eta_t v_t`, `d_t` from the history (Eqs. 11-13).
/// - Eqs. 6-7: `F_t = F_t0` if `|F_t0| <= mu |F_n|`, else `mu |F_n| F_t0/|F_t0|`, with
///   `|F_n|` the compressive normal force, [`NormalForce::compressive`].
/// - Eq. 8 (Maw/Tsuji): when sliding, the spring is reset to carry the Coulomb force,
///   `d_t = -F_t/k_t` (the paper's `delta_t = f_C t / k_t`). Not `-(F_t + eta_t v_t)/k_t`
///   (LAMMPS, Luding), which leaves the spring the Coulomb force less the dashpot's share:
///   at the onset of a sliding contact, where the dashpot exceeds the small Coulomb force, that
///   spring points along the slip, and as `k_t` grows with the overlap the next step's friction
///   can push the slip on (see `docs/physics.md`).
#[inline(always)]
pub fn table_two<H: History>(
    c: &Contact,
    normal: &NormalForce,
    mu: f64,
    history: &H,
    state: &mut H::State,
    loads: &mut Loads,
    coefficients: impl FnOnce(f64) -> (f64, f64),
) -> f64 {
    let n = c.normal;
    let v_t = c.tangential_velocity();
    let d_t = history.advance(state, n, v_t, c.dt);
    let (k_t, eta_t) = coefficients(d_t.length());
    let trial = -k_t * d_t - eta_t * v_t;
    let coulomb = mu * normal.compressive();
    let trial_sq = trial.length_squared();
    let force = if trial_sq > coulomb * coulomb {
        let limited = trial * (coulomb / trial_sq.sqrt());
        let carried = if k_t > 0.0 {
            -limited / k_t
        } else {
            Vec3::ZERO
        };
        history.store(state, carried);
        limited
    } else {
        history.store(state, d_t);
        trial
    };
    loads.add_at_contact(c, force);
    k_t
}

/// `d_tmax = mu dn (2 - nu) / (2 (1 - nu))` (Mindlin & Deresiewicz; `d_r,max` in Table 2) is
/// `mu dn` times this factor.
pub fn slip_displacement_factor(nu: f64) -> f64 {
    (2.0 - nu) / (2.0 * (1.0 - nu))
}

/// The Poisson ratio and shear modulus a pair's micro-slip laws use: the mean of the two
/// bodies, ignoring a rigid one (whose elastic constants do not enter its deformation).
pub fn slip_constants(a: &Material, b: &Material) -> (f64, f64) {
    match (a.youngs_modulus, b.youngs_modulus) {
        (Some(_), None) => (a.poisson, a.shear_modulus()),
        (None, Some(_)) => (b.poisson, b.shear_modulus()),
        _ => (
            0.5 * (a.poisson + b.poisson),
            0.5 * (a.shear_modulus() + b.shear_modulus()),
        ),
    }
}

/// The micro-slip spring shared by LTHt and ZZYt, for `x = s/d_tmax` in `[0, 1]`:
/// `[1 - (1 - x)^{3/2}] / x`, written as `(3 - 3x + x^2) / (1 + (1 - x)^{3/2})` so that it is
/// exact at `x -> 0` (limit 3/2) without cancellation.
#[inline(always)]
fn micro_slip_secant(x: f64, sqrt_1mx: f64) -> f64 {
    (3.0 - 3.0 * x + x * x) / (1.0 + (1.0 - x) * sqrt_1mx)
}

/// The micro-slip spring of one step: its stiffness and what the damping laws use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MicroSlip {
    /// Table 2: `k_t = mu |F_n| [1 - (1 - s/d_tmax)^{3/2}] / s`, `s = min(|d_t|, d_tmax)`.
    pub k_t: f64,
    /// `sqrt(1 - s/d_tmax)`.
    pub sqrt_1mx: f64,
    /// `d_tmax`.
    pub d_max: f64,
}

/// The micro-slip spring at overlap `dn`, normal force `f_n`, friction `mu` and displacement
/// `s`, or `None` when there is no slip range (`mu dn = 0`).
#[inline(always)]
pub fn micro_slip(dn: f64, f_n: f64, mu: f64, s: f64, factor: f64) -> Option<MicroSlip> {
    let d_max = mu * dn * factor;
    if d_max <= 0.0 {
        return None;
    }
    let x = (s / d_max).min(1.0);
    let sqrt_1mx = (1.0 - x).sqrt();
    let k_t = mu * f_n * micro_slip_secant(x, sqrt_1mx) / d_max;
    Some(MicroSlip {
        k_t,
        sqrt_1mx,
        d_max,
    })
}

#[cfg(test)]
mod tests {
    use super::super::axes::ElasticForce;
    use super::super::parts::VectorCorrection;
    use super::*;

    #[test]
    fn after_a_sliding_step_the_spring_alone_carries_the_coulomb_force() {
        // Eq. 8: a contact dragged at constant v_t slides; afterwards -k_t d_t equals the
        // limited force (the paper's delta_t = f_C t / k_t), whatever the dashpot.
        let normal = NormalForce {
            total: 10.0,
            elastic: ElasticForce {
                force: 10.0,
                constant: 0.0,
                tangent: 0.0,
                secant: 0.0,
            },
        };
        let v = Vec3::new(0.0, 2.0, 1.0);
        let c = Contact {
            normal: Vec3::X,
            overlap: 1e-4,
            r_eff: 0.005,
            m_eff: 0.01,
            velocity: v,
            normal_speed: 0.0,
            branch: (0.005, 0.005),
            radii: (0.01, 0.01),
            masses: (0.02, 0.02),
            distance: 0.02,
            spin: Vec3::ZERO,
            wall: false,
            dt: 1e-5,
        };
        let (k_t, eta_t, mu) = (2e4, 0.3, 0.3);
        let mut d = Vec3::ZERO;
        let mut last = Loads::new(Vec3::ZERO);
        for _ in 0..200 {
            last = Loads::new(Vec3::ZERO);
            table_two(
                &c,
                &normal,
                mu,
                &VectorCorrection,
                &mut d,
                &mut last,
                |_| (k_t, eta_t),
            );
        }
        let f_t = last.force;
        assert!((f_t.length() - mu * 10.0).abs() < 1e-12, "{f_t:?}");
        assert!(
            (-k_t * d - f_t).length() < 1e-12,
            "spring {:?}, force {f_t:?}",
            -k_t * d
        );
        assert!(f_t.dot(v) < 0.0);
    }

    #[test]
    fn micro_slip_force_reaches_coulomb_at_d_tmax() {
        // Table 2: the elastic force k_t s = mu f_n [1 - (1 - s/d_max)^1.5] equals the
        // Coulomb force at s = d_max and has slope 1.5 mu f_n / d_max at s = 0.
        let (dn, f_n, mu) = (1e-4, 100.0, 0.3);
        let factor = slip_displacement_factor(0.25);
        let d_max = mu * dn * factor;
        let at = |s: f64| micro_slip(dn, f_n, mu, s, factor).map_or(f64::NAN, |m| m.k_t);
        let k0 = at(0.0);
        assert!((k0 - 1.5 * mu * f_n / d_max).abs() < 1e-9 * k0);
        assert!((at(d_max) * d_max - mu * f_n).abs() < 1e-9 * f_n);
        for s in [0.1f64, 0.5, 0.9] {
            let exact = mu * f_n * (1.0 - (1.0 - s).powf(1.5));
            assert!((at(s * d_max) * s * d_max - exact).abs() < 1e-12 * f_n);
        }
        assert!(micro_slip(dn, f_n, 0.0, 0.0, factor).is_none());
    }
}
