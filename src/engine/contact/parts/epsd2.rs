//! The EPSD rolling resistance as LIGGGHTS' `rolling_friction epsd2` (`rolling_model_epsd2.h`):
//! the spring of [`super::epsd`] with the stiffness of Iwashita & Oda (1998),
//! `k_r = k_t R*^2`, `k_t` the tangential law's stiffness this step, and no dashpot:
//!
//! ```text
//! M = M_prev + k_t R*^2 w_t dt,   limited at |M| <= mu_r R* f_n,
//! ```
//!
//! on `i` `-M`, on `j` `+M`, `w_t` the rolling part of the relative spin and `f_n` the
//! compressive normal force. Without a tangential stiffness (no tangential law, or zero friction
//! everywhere) the spring has none either and gives no torque.

use crate::Vec3;
use crate::engine::contact::axes::{Build, Impact, Rolling};
use crate::engine::contact::part::{Axis, Inputs, Key, ModelError, Part, PartInfo, Range};
use crate::engine::contact::{Contact, Loads, NormalForce};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Epsd2 {
    /// Rolling friction coefficient `mu_r`.
    pub mu_r: f64,
}

/// `[[pair]] rolling_friction`.
pub const ROLLING_FRICTION: Key = Key::required(
    "rolling_friction",
    Range::NonNegative,
    "-",
    "rolling friction coefficient mu_r: the rolling torque is at most mu_r R* times the normal force",
    "0.05",
);

impl Part for Epsd2 {
    const INFO: PartInfo = PartInfo {
        pair_keys: &[ROLLING_FRICTION],
        ..PartInfo::new(
            Axis::Rolling,
            "epsd2",
            "rolling spring k_r = k_t R*^2 limited at mu_r R* f_n, no dashpot (LIGGGHTS epsd2)",
        )
    };
}

impl Build for Epsd2 {
    fn build(inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self {
            mu_r: inputs.pair.number(ROLLING_FRICTION.name),
        })
    }
}

impl Rolling for Epsd2 {
    /// The spring's torque `M` (on `j`).
    type State = Vec3;

    #[inline(always)]
    fn apply(
        &self,
        c: &Contact,
        normal: &NormalForce,
        k_t: f64,
        state: &mut Vec3,
        loads: &mut Loads,
    ) {
        let n = c.normal;
        let w_t = c.spin - c.spin.dot(n) * n;
        let k_r = k_t * c.r_eff * c.r_eff;
        let mut spring = *state + k_r * c.dt * w_t;
        let limit = self.mu_r * c.r_eff * normal.compressive();
        let size = spring.length();
        if size > limit {
            spring *= limit / size;
        }
        *state = spring;
        loads.add_couple(-spring);
    }

    /// The rolling spring `k_t R*^2` (none with no rolling friction: it makes no torque).
    fn stiffness(&self, at: &Impact, k_t: f64) -> (f64, f64) {
        let k_r = if self.mu_r > 0.0 { k_t * at.r_eff * at.r_eff } else { 0.0 };
        (k_r, 0.0)
    }

    /// Seen from `j` the relative rotation, and so the spring, reverses.
    fn reversed(state: Vec3) -> Vec3 {
        -state
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::contact::axes::ElasticForce;

    #[test]
    fn the_spring_rises_at_k_t_r_squared_until_mobilised() {
        let c = Contact {
            normal: Vec3::Y,
            overlap: 1e-5,
            r_eff: 0.005,
            m_eff: 1e-3,
            velocity: Vec3::ZERO,
            normal_speed: 0.0,
            branch: (0.01, 0.01),
            radii: (0.01, 0.01),
            masses: (2e-3, 2e-3),
            distance: 0.02,
            spin: Vec3::new(0.0, 5.0, 2.0),
            wall: false,
            dt: 1e-5,
        };
        let normal = NormalForce {
            total: 2.0,
            elastic: ElasticForce {
                force: 2.0,
                constant: 0.0,
                tangent: 0.0,
                secant: 0.0,
            },
        };
        let (mu_r, k_t) = (0.1, 4e3);
        let (k_r, limit) = (k_t * 0.005 * 0.005, mu_r * 0.005 * 2.0);
        let mut m = Vec3::ZERO;
        let mut mobilised = 0;
        for step in 1..=2000 {
            let mut loads = Loads::new(Vec3::ZERO);
            Epsd2 { mu_r }.apply(&c, &normal, k_t, &mut m, &mut loads);
            let spring = (k_r * 2.0 * 1e-5 * step as f64).min(limit);
            mobilised += (spring == limit) as usize;
            assert!((m.z - spring).abs() < 1e-12 * limit, "step {step}: {m:?}");
            assert_eq!((m.x, m.y), (0.0, 0.0));
            assert_eq!(loads.torque_i, -m);
            assert_eq!(loads.torque_j, m);
        }
        assert!(mobilised > 100, "{mobilised}");
        // No tangential stiffness, no rolling spring.
        let mut m = Vec3::ZERO;
        Epsd2 { mu_r }.apply(&c, &normal, 0.0, &mut m, &mut Loads::new(Vec3::ZERO));
        assert_eq!(m, Vec3::ZERO);
    }
}
