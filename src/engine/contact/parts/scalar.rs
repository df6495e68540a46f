//! The scalar history correction (Eq. 13): `d_t = sign(t_prev, t) delta_t t + v_t dt`, with
//! `t = v_t/|v_t|` and the sign `+1` when the tangent keeps its sense (`t_prev . t >= 0`), `-1`
//! when it reverses. When `v_t = 0` the previous tangent, projected onto the current tangent
//! plane, is kept.

use crate::Vec3;
use crate::engine::contact::axes::{Build, History};
use crate::engine::contact::part::{Axis, Inputs, ModelError, Part, PartInfo};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ScalarCorrection;

/// State of the scalar correction: a signed displacement along the last tangent.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScalarState {
    /// Signed displacement `delta_t` along `tangent`.
    pub delta: f64,
    /// Unit tangent `t` of the last step (zero before the first slip).
    pub tangent: Vec3,
}

impl Part for ScalarCorrection {
    const INFO: PartInfo = PartInfo::new(
        Axis::History,
        "scalar",
        "a signed length along the last tangent, flipped when the slip reverses (Eq. 13)",
    );
}

impl Build for ScalarCorrection {
    fn build(_inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self)
    }
}

impl History for ScalarCorrection {
    type State = ScalarState;

    #[inline(always)]
    fn advance(&self, state: &mut ScalarState, n: Vec3, v_t: Vec3, dt: f64) -> Vec3 {
        let speed = v_t.length();
        let previous = state.tangent;
        let tangent = if speed > 0.0 {
            v_t / speed
        } else {
            (previous - n.dot(previous) * n).normalize_or_zero()
        };
        let sign = if previous.dot(tangent) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        state.tangent = tangent;
        (sign * state.delta + speed * dt) * tangent
    }

    #[inline(always)]
    fn store(&self, state: &mut ScalarState, d_t: Vec3) {
        state.delta = d_t.dot(state.tangent);
    }

    fn displacement(state: &ScalarState) -> Vec3 {
        state.delta * state.tangent
    }

    /// The tangent (the direction of `v_t`) reverses; the signed length along it stays.
    fn reversed(state: ScalarState) -> ScalarState {
        ScalarState {
            delta: state.delta,
            tangent: -state.tangent,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_correction_unloads_on_reversal() {
        let n = Vec3::Z;
        let mut s = ScalarState::default();
        let dt = 1.0;
        let h = ScalarCorrection;
        let d = h.advance(&mut s, n, Vec3::X, dt);
        h.store(&mut s, d);
        assert_eq!(d, Vec3::X);
        // Reversed slip: the stored spring flips onto the new tangent and unloads.
        let d = h.advance(&mut s, n, -0.25 * Vec3::X, dt);
        h.store(&mut s, d);
        assert!((d - Vec3::new(0.75, 0.0, 0.0)).length() < 1e-15);
    }
}
