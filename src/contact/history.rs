//! Tangential displacement history and its corrections (Eqs. 9-13, SPEC section 5).
//!
//! A contact keeps one [`HistoryModel::State`] from its first step until it separates. The
//! kernel calls [`HistoryModel::advance`] once per step to get this step's displacement `d_t`,
//! then [`HistoryModel::store`] with the displacement the spring carries after the Coulomb
//! limit (Eq. 8).

use crate::Vec3;

/// How the tangential displacement is remembered between steps.
pub trait HistoryModel: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// Name used in case files and reports.
    const NAME: &'static str;
    /// Per-contact memory; zero-sized for [`NoHistory`].
    type State: Copy
        + Default
        + PartialEq
        + Send
        + Sync
        + std::fmt::Debug
        + serde::Serialize
        + serde::de::DeserializeOwned;

    /// This step's tangential displacement from the stored state, the unit normal `n` and
    /// the tangential relative velocity `v_t` (already perpendicular to `n`).
    fn advance(state: &mut Self::State, n: Vec3, v_t: Vec3, dt: f64) -> Vec3;

    /// Remembers the displacement `d_t` that the spring carries after this step.
    fn store(state: &mut Self::State, d_t: Vec3);

    /// The stored displacement vector (for diagnostics and tests).
    fn displacement(state: &Self::State) -> Vec3;

    /// The same contact seen from the other sphere: the displacement changes sign.
    fn reversed(state: Self::State) -> Self::State;
}

/// Eqs. 11-12, the paper's choice and the default: `d* = d_t + v_t dt`, then
/// `d_t = d* - (n . d*) n`, which keeps `d_t` in the current tangent plane as the contact
/// rotates.
#[derive(Clone, Copy, Debug, Default)]
pub struct VectorCorrection;

impl HistoryModel for VectorCorrection {
    const NAME: &'static str = "vector";
    type State = Vec3;

    #[inline(always)]
    fn advance(state: &mut Vec3, n: Vec3, v_t: Vec3, dt: f64) -> Vec3 {
        let d_star = *state + v_t * dt; // Eq. 11
        d_star - n.dot(d_star) * n // Eq. 12
    }

    #[inline(always)]
    fn store(state: &mut Vec3, d_t: Vec3) {
        *state = d_t;
    }

    fn displacement(state: &Vec3) -> Vec3 {
        *state
    }

    fn reversed(state: Vec3) -> Vec3 {
        -state
    }
}

/// Eq. 9 without Eq. 10: `d_t = d_t + v_t dt`, never projected. Only for tests and reports that
/// show why the correction matters: the spring then acquires a normal component.
#[derive(Clone, Copy, Debug, Default)]
pub struct Uncorrected;

impl HistoryModel for Uncorrected {
    const NAME: &'static str = "uncorrected";
    type State = Vec3;

    #[inline(always)]
    fn advance(state: &mut Vec3, _n: Vec3, v_t: Vec3, dt: f64) -> Vec3 {
        *state + v_t * dt
    }

    #[inline(always)]
    fn store(state: &mut Vec3, d_t: Vec3) {
        *state = d_t;
    }

    fn displacement(state: &Vec3) -> Vec3 {
        *state
    }

    fn reversed(state: Vec3) -> Vec3 {
        -state
    }
}

/// State of the scalar correction: a signed displacement along the last tangent.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScalarState {
    /// Signed displacement `delta_t` along `tangent`.
    pub delta: f64,
    /// Unit tangent `t` of the last step (zero before the first slip).
    pub tangent: Vec3,
}

/// Eq. 13, the scalar correction: `d_t = sign(t_prev, t) delta_t t + v_t dt`, with
/// `t = v_t/|v_t|` and the sign `+1` when the tangent keeps its sense (`t_prev . t >= 0`),
/// `-1` when it reverses. When `v_t = 0` the previous tangent, projected onto the current
/// tangent plane, is kept.
#[derive(Clone, Copy, Debug, Default)]
pub struct ScalarCorrection;

impl HistoryModel for ScalarCorrection {
    const NAME: &'static str = "scalar";
    type State = ScalarState;

    #[inline(always)]
    fn advance(state: &mut ScalarState, n: Vec3, v_t: Vec3, dt: f64) -> Vec3 {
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
    fn store(state: &mut ScalarState, d_t: Vec3) {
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

/// No stored displacement at all (`history = "none"`): the trial force is the dashpot
/// `-eta_t v_t` alone, Coulomb limited, as LIGGGHTS' `tangential no_history`. Costs no memory.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoHistory;

impl HistoryModel for NoHistory {
    const NAME: &'static str = "none";
    type State = ();

    #[inline(always)]
    fn advance(_state: &mut (), _n: Vec3, _v_t: Vec3, _dt: f64) -> Vec3 {
        Vec3::ZERO
    }

    #[inline(always)]
    fn store(_state: &mut (), _d_t: Vec3) {}

    fn displacement(_state: &()) -> Vec3 {
        Vec3::ZERO
    }

    fn reversed(_state: ()) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vector_correction_keeps_displacement_in_tangent_plane() {
        // Rotate the normal by a small angle per step; Eq. 12 must leave d_t perpendicular
        // to n to round-off while Eq. 9 alone drifts out of the plane.
        let mut corrected = Vec3::ZERO;
        let mut raw = Vec3::ZERO;
        let dt = 1e-3;
        for k in 0..1000 {
            let a = k as f64 * 1e-3;
            let n = Vec3::new(a.cos(), a.sin(), 0.0);
            let v_t = Vec3::new(-a.sin(), a.cos(), 0.0) * 0.1 + Vec3::Z * 0.05;
            let d = VectorCorrection::advance(&mut corrected, n, v_t, dt);
            VectorCorrection::store(&mut corrected, d);
            assert!(d.dot(n).abs() < 1e-15 * (1.0 + d.length()) + 1e-18);
            let r = Uncorrected::advance(&mut raw, n, v_t, dt);
            Uncorrected::store(&mut raw, r);
        }
        let n_last = Vec3::new(0.999f64.cos(), 0.999f64.sin(), 0.0);
        assert!(raw.dot(n_last).abs() > 1e-5);
    }

    #[test]
    fn scalar_correction_unloads_on_reversal() {
        let n = Vec3::Z;
        let mut s = ScalarState::default();
        let dt = 1.0;
        let d = ScalarCorrection::advance(&mut s, n, Vec3::X, dt);
        ScalarCorrection::store(&mut s, d);
        assert_eq!(d, Vec3::X);
        // Reversed slip: the stored spring flips onto the new tangent and unloads.
        let d = ScalarCorrection::advance(&mut s, n, -0.25 * Vec3::X, dt);
        ScalarCorrection::store(&mut s, d);
        assert!((d - Vec3::new(0.75, 0.0, 0.0)).length() < 1e-15);
    }
}
