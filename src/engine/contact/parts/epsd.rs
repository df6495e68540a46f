//! The elastic-plastic spring-dashpot rolling resistance (EPSD; Ai, Chen, Rotter & Ooi 2011,
//! model C; LIGGGHTS `rolling_friction epsd`, `rolling_model_epsd.h`). A spring of the relative
//! rolling rotation, limited at full mobilisation, with a dashpot while it is not:
//!
//! ```text
//! w_t = w_r - (w_r . n) n                      (the rolling part of the relative spin)
//! k_r = 2.25 k_n mu_r^2 R*^2                    (k_n the normal law's secant stiffness)
//! M   = M_prev + k_r w_t dt
//! if |M| > mu_r R* f_n:  M scaled to mu_r R* f_n, stored, and no dashpot
//! else:                  M stored, and the torque is M + eta_r 2 sqrt(I_r k_r) w_t
//! ```
//!
//! on `i` `-M`, on `j` `+M`; `w_r = w_i - w_j` (a wall's: its angular velocity), `f_n` the
//! compressive normal force (as the Coulomb limit; LIGGGHTS takes `|F_n|`),
//! `I_r = 1.4 (m_i R_i^2)(m_j R_j^2)/(m_i R_i^2 + m_j R_j^2)` (a wall: `1.4 m_i R_i^2`), the
//! moment of inertia about the contact point. Fully mobilised, the torque is the constant
//! `mu_r R* f_n` of the CDT law; below, the bodies rock elastically.

use crate::Vec3;
use crate::engine::contact::axes::{Build, Impact, Rolling};
use crate::engine::contact::part::{Axis, Inputs, Key, ModelError, Part, PartInfo, Range};
use crate::engine::contact::{Contact, Loads, NormalForce};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Epsd {
    /// Rolling friction coefficient `mu_r`.
    pub mu_r: f64,
    /// Rolling viscous damping ratio `eta_r`.
    pub eta_r: f64,
}

/// `[[pair]] rolling_friction`.
pub const ROLLING_FRICTION: Key = Key::required(
    "rolling_friction",
    Range::NonNegative,
    "-",
    "rolling friction coefficient mu_r: the rolling torque is at most mu_r R* times the normal force",
    "0.05",
);

/// `[[pair]] rolling_damping`.
pub const ROLLING_DAMPING: Key = Key::optional(
    "rolling_damping",
    0.0,
    Range::NonNegative,
    "-",
    "rolling viscous damping ratio eta_r: the dashpot eta_r 2 sqrt(I_r k_r) w_t acts while the spring is not fully mobilised",
);

impl Part for Epsd {
    const INFO: PartInfo = PartInfo {
        pair_keys: &[ROLLING_FRICTION, ROLLING_DAMPING],
        ..PartInfo::new(
            Axis::Rolling,
            "epsd",
            "elastic-plastic spring-dashpot: rolling spring k_r = 2.25 k_n mu_r^2 R*^2 limited at mu_r R* f_n, dashpot below it (Ai et al. 2011 model C, LIGGGHTS epsd)",
        )
    };
}

impl Build for Epsd {
    fn build(inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self {
            mu_r: inputs.pair.number(ROLLING_FRICTION.name),
            eta_r: inputs.pair.number(ROLLING_DAMPING.name),
        })
    }
}

impl Rolling for Epsd {
    /// The spring's torque `M` (on `j`).
    type State = Vec3;

    #[inline(always)]
    fn apply(
        &self,
        c: &Contact,
        normal: &NormalForce,
        _k_t: f64,
        state: &mut Vec3,
        loads: &mut Loads,
    ) {
        let n = c.normal;
        let w_t = c.spin - c.spin.dot(n) * n;
        let k_r = 2.25 * normal.elastic.secant * self.mu_r * self.mu_r * c.r_eff * c.r_eff;
        let spring = *state + k_r * c.dt * w_t;
        let limit = self.mu_r * c.r_eff * normal.compressive();
        let size = spring.length();
        let torque = if size > limit {
            let limited = spring * (limit / size);
            *state = limited;
            limited
        } else {
            *state = spring;
            let inertia = if c.wall {
                1.4 * c.masses.0 * c.radii.0 * c.radii.0
            } else {
                let (a, b) = (
                    c.masses.0 * c.radii.0 * c.radii.0,
                    c.masses.1 * c.radii.1 * c.radii.1,
                );
                1.4 * a * b / (a + b)
            };
            spring + self.eta_r * 2.0 * (inertia * k_r).sqrt() * w_t
        };
        loads.add_couple(-torque);
    }

    /// The rolling spring `k_r` and its dashpot `2 eta_r sqrt(I_r k_r)`, with the elastic
    /// law's secant stiffness at the reference impact.
    fn stiffness(&self, at: &Impact, _k_t: f64) -> (f64, f64) {
        let k_r = 2.25 * at.elastic.secant * self.mu_r * self.mu_r * at.r_eff * at.r_eff;
        (k_r, self.eta_r * 2.0 * (at.inertia * k_r).sqrt())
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

    fn contact(spin: Vec3) -> Contact {
        Contact {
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
            spin,
            wall: false,
            dt: 1e-5,
        }
    }

    const NORMAL: NormalForce = NormalForce {
        total: 2.0,
        elastic: ElasticForce {
            force: 2.0,
            constant: 0.0,
            tangent: 3e5,
            secant: 2e5,
        },
    };

    #[test]
    fn the_spring_rises_at_k_r_until_mobilised_with_its_dashpot_below() {
        let (mu_r, eta_r) = (0.1, 0.3);
        let law = Epsd { mu_r, eta_r };
        // k_r = 2.25 k_n mu_r^2 R*^2, the limit mu_r R* f_n (Ai et al. 2011, eqs. 19-20).
        let k_r = 2.25 * 2e5 * mu_r * mu_r * 0.005 * 0.005;
        let limit = mu_r * 0.005 * 2.0;
        let w = 2.0;
        // Rolling about z, plus a twist about the normal that the law ignores.
        let c = contact(Vec3::new(0.0, 5.0, w));
        let inertia = 1.4 * (2e-3 * 1e-4) / 2.0;
        let dashpot = eta_r * 2.0 * (inertia * k_r).sqrt() * w;
        let mut m = Vec3::ZERO;
        let mut mobilised = 0;
        for step in 1..=1000 {
            let mut loads = Loads::new(Vec3::ZERO);
            law.apply(&c, &NORMAL, 0.0, &mut m, &mut loads);
            let spring = k_r * w * 1e-5 * step as f64;
            if spring < limit {
                assert!((m.z - spring).abs() < 1e-12 * spring, "step {step}");
                assert!((-loads.torque_i.z - spring - dashpot).abs() < 1e-12 * limit);
            } else {
                mobilised += 1;
                assert!((m.z - limit).abs() < 1e-15, "step {step}: {m:?}");
                assert!((-loads.torque_i.z - limit).abs() < 1e-15);
            }
            assert_eq!((m.x, m.y), (0.0, 0.0));
            assert_eq!(loads.torque_j, -loads.torque_i);
        }
        assert!(mobilised > 100, "{mobilised}");
    }
}
