//! Rolling resistance by a constant directional torque (CDT; Ai et al. 2011 model A, LIGGGHTS
//! `rolling_friction cdt`, `rolling_model_cdt.h`): a couple of constant size against the
//! relative rotation of the two bodies,
//!
//! ```text
//! M = mu_r R* f_el w_r / |w_r|,   then the part along n removed (no torsion),
//! ```
//!
//! on `i` `-M`, on `j` `+M`, with `w_r = w_i - w_j` (a wall's: its angular velocity), `mu_r`
//! the rolling friction coefficient and `f_el` the elastic normal force (LIGGGHTS' `kn dn`).
//! A sphere rolling on a plane under gravity therefore decelerates at `5/7 mu_r g` (tested).
//! The torque does not vanish as `w_r -> 0`; it flips with `w_r`, so a sphere at rest keeps a
//! small rocking of one step's size, as in LIGGGHTS.
//!
//! For a wall, LIGGGHTS uses the sphere's own spin and the contact radius `R - dn/2` in place
//! of the relative spin and `R*`; tumble uses `w_i - W_wall` (so a bead turning with a drum
//! wall feels no rolling resistance) and `R* = R`.

use crate::engine::contact::axes::{Build, Impact, Rolling};
use crate::engine::contact::part::{Axis, Inputs, Key, ModelError, Part, PartInfo, Range};
use crate::engine::contact::{Contact, Loads, NormalForce};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantTorque {
    /// Rolling friction coefficient `mu_r`.
    pub mu_r: f64,
}

/// `[[pair]] rolling_friction`.
pub const ROLLING_FRICTION: Key = Key::required(
    "rolling_friction",
    Range::NonNegative,
    "-",
    "rolling friction coefficient mu_r: the rolling torque is mu_r R* times the normal force",
    "0.05",
);

impl Part for ConstantTorque {
    const INFO: PartInfo = PartInfo {
        pair_keys: &[ROLLING_FRICTION],
        ..PartInfo::new(
            Axis::Rolling,
            "cdt",
            "constant directional torque mu_r R* f_el against the relative rolling (Ai et al. 2011 model A, LIGGGHTS cdt)",
        )
    };
}

impl Build for ConstantTorque {
    fn build(inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self {
            mu_r: inputs.pair.number(ROLLING_FRICTION.name),
        })
    }
}

impl Rolling for ConstantTorque {
    type State = ();

    #[inline(always)]
    fn apply(&self, c: &Contact, normal: &NormalForce, _k_t: f64, _: &mut (), loads: &mut Loads) {
        let w = c.spin;
        let w_mag = w.length();
        if w_mag > 0.0 {
            let m = w * (self.mu_r * normal.elastic.force * c.r_eff / w_mag);
            let rolling = m - m.dot(c.normal) * c.normal;
            loads.add_couple(-rolling);
        }
    }

    /// A constant torque has no spring or dashpot: nothing to resolve.
    fn stiffness(&self, _at: &Impact, _k_t: f64) -> (f64, f64) {
        (0.0, 0.0)
    }

    fn reversed(_state: ()) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec3;
    use crate::engine::contact::axes::ElasticForce;

    #[test]
    fn the_torque_opposes_the_relative_rolling_with_size_mu_r_r_f_el() {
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
            // Rolling about z and twisting about the normal y.
            spin: Vec3::new(0.0, 3.0, -4.0),
            wall: false,
            dt: 1e-6,
        };
        let normal = NormalForce {
            total: 2.0,
            elastic: ElasticForce {
                force: 1.5,
                constant: 0.0,
                tangent: 0.0,
                secant: 0.0,
            },
        };
        let mut loads = Loads::new(Vec3::ZERO);
        ConstantTorque { mu_r: 0.1 }.apply(&c, &normal, 0.0, &mut (), &mut loads);
        // |w| = 5, the rolling part -4 z: M = 0.1 * 0.005 * 1.5 * (-4/5) z on j, -M on i.
        let expected = Vec3::new(0.0, 0.0, 0.1 * 0.005 * 1.5 * 4.0 / 5.0);
        assert!((loads.torque_i - expected).length() < 1e-18, "{:?}", loads.torque_i);
        assert_eq!(loads.torque_j, -loads.torque_i);
        assert!(loads.torque_i.dot(c.normal).abs() <= 1e-15 * loads.torque_i.length());
        assert_eq!(loads.force, Vec3::ZERO);
    }
}
