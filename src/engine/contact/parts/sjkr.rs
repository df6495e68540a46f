//! Simplified JKR cohesion (LIGGGHTS `cohesion sjkr`, `cohesion_model_sjkr.h`): an attractive
//! normal force proportional to the contact area,
//!
//! ```text
//! F_coh = k_c A,   on i along +n (towards j), on j the opposite,
//! ```
//!
//! with `k_c` the cohesion energy density (J/m^3) and `A = pi a^2` the area of the circle in
//! which the two undeformed spheres intersect, `a^2 = -(d-R_i-R_j)(d+R_i-R_j)(d-R_i+R_j)(d+R_i+R_j)
//! / (4 d^2)` at centre distance `d` (a wall: `A = pi (R^2 - d^2)`, `d` from the centre to the
//! wall). It acts only while the bodies overlap. The Coulomb limit and the rolling limits keep
//! the compressive part of the normal law's force, without the cohesion (LIGGGHTS subtracts the
//! cohesion from the force its friction limit uses).

use crate::engine::contact::axes::{Adhesion, Build, Impact};
use crate::engine::contact::part::{Axis, Inputs, Key, ModelError, Part, PartInfo, Range};
use crate::engine::contact::{Contact, Loads, NormalForce};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimplifiedJkr {
    /// Cohesion energy density `k_c`, J/m^3.
    pub energy_density: f64,
}

/// `[[pair]] cohesion_energy_density`.
pub const COHESION_ENERGY_DENSITY: Key = Key::required(
    "cohesion_energy_density",
    Range::NonNegative,
    "J/m^3",
    "cohesion energy density k_c: the cohesive force is k_c times the contact area",
    "1.0e5",
);

impl Part for SimplifiedJkr {
    const INFO: PartInfo = PartInfo {
        pair_keys: &[COHESION_ENERGY_DENSITY],
        ..PartInfo::new(
            Axis::Adhesion,
            "sjkr",
            "simplified JKR cohesion F = k_c pi a^2, a the radius of the spheres' intersection circle (LIGGGHTS cohesion sjkr)",
        )
    };
}

impl Build for SimplifiedJkr {
    fn build(inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self {
            energy_density: inputs.pair.number(COHESION_ENERGY_DENSITY.name),
        })
    }
}

impl Adhesion for SimplifiedJkr {
    #[inline(always)]
    fn apply(&self, c: &Contact, _normal: &NormalForce, loads: &mut Loads) {
        let d = c.distance;
        let (ri, rj) = c.radii;
        let area = if c.wall {
            std::f64::consts::PI * (ri * ri - d * d)
        } else {
            -std::f64::consts::FRAC_PI_4 * ((d - ri - rj) * (d + ri - rj) * (d - ri + rj) * (d + ri + rj))
                / (d * d)
        };
        loads.force += self.energy_density * area * c.normal;
    }

    /// The attraction grows with the contact area, `A ~ 2 pi R* dn` at small overlap: the
    /// stiffness `-2 pi k R*` softens the contact.
    fn stiffness(&self, at: &Impact) -> f64 {
        -2.0 * std::f64::consts::PI * self.energy_density * at.r_eff
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec3;
    use crate::engine::contact::axes::ElasticForce;

    #[test]
    fn the_force_is_k_c_times_the_intersection_circle() {
        let normal = NormalForce {
            total: 0.0,
            elastic: ElasticForce {
                force: 0.0,
                constant: 0.0,
                tangent: 0.0,
                secant: 0.0,
            },
        };
        let (ri, rj, d) = (0.01, 0.004, 0.0135);
        // The circle where the spheres meet: at x = (d^2 + R_i^2 - R_j^2)/(2d) from i's centre,
        // of radius sqrt(R_i^2 - x^2).
        let x = (d * d + ri * ri - rj * rj) / (2.0 * d);
        let a2 = ri * ri - x * x;
        let mut c = Contact {
            normal: Vec3::X,
            overlap: ri + rj - d,
            r_eff: ri * rj / (ri + rj),
            m_eff: 1e-3,
            velocity: Vec3::ZERO,
            normal_speed: 0.0,
            branch: (0.0, 0.0),
            radii: (ri, rj),
            masses: (1e-3, 1e-3),
            distance: d,
            spin: Vec3::ZERO,
            wall: false,
            dt: 1e-6,
        };
        let law = SimplifiedJkr {
            energy_density: 2e5,
        };
        let mut loads = Loads::new(Vec3::ZERO);
        law.apply(&c, &normal, &mut loads);
        let expected = 2e5 * std::f64::consts::PI * a2;
        assert!((loads.force.x / expected - 1.0).abs() < 1e-12, "{:?} vs {expected}", loads.force);
        assert_eq!((loads.force.y, loads.force.z), (0.0, 0.0));
        // A wall: the circle of the sphere's section by the plane at distance d.
        c.wall = true;
        c.radii = (ri, f64::INFINITY);
        c.distance = 0.009;
        let mut loads = Loads::new(Vec3::ZERO);
        law.apply(&c, &normal, &mut loads);
        let expected = 2e5 * std::f64::consts::PI * (ri * ri - 0.009 * 0.009);
        assert!((loads.force.x / expected - 1.0).abs() < 1e-12);
    }
}
