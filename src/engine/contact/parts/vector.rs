//! The vector history correction (Eqs. 11-12, the paper's choice and the default):
//! `d* = d_t + v_t dt`, then `d_t = d* - (n . d*) n`, which keeps `d_t` in the current tangent
//! plane as the contact rotates.

use crate::Vec3;
use crate::engine::contact::axes::{Build, History};
use crate::engine::contact::part::{Axis, Inputs, ModelError, Part, PartInfo};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VectorCorrection;

impl Part for VectorCorrection {
    const INFO: PartInfo = PartInfo::new(
        Axis::History,
        "vector",
        "d* = d_t + v_t dt projected onto the tangent plane (Eqs. 11-12)",
    );
}

impl Build for VectorCorrection {
    fn build(_inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self)
    }
}

impl History for VectorCorrection {
    type State = Vec3;

    #[inline(always)]
    fn advance(&self, state: &mut Vec3, n: Vec3, v_t: Vec3, dt: f64) -> Vec3 {
        let d_star = *state + v_t * dt; // Eq. 11
        d_star - n.dot(d_star) * n // Eq. 12
    }

    #[inline(always)]
    fn store(&self, state: &mut Vec3, d_t: Vec3) {
        *state = d_t;
    }

    fn displacement(state: &Vec3) -> Vec3 {
        *state
    }

    fn reversed(state: Vec3) -> Vec3 {
        -state
    }
}

#[cfg(test)]
mod tests {
    use super::super::uncorrected::Uncorrected;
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
            let d = VectorCorrection.advance(&mut corrected, n, v_t, dt);
            VectorCorrection.store(&mut corrected, d);
            assert!(d.dot(n).abs() < 1e-15 * (1.0 + d.length()) + 1e-18);
            let r = Uncorrected.advance(&mut raw, n, v_t, dt);
            Uncorrected.store(&mut raw, r);
        }
        let n_last = Vec3::new(0.999f64.cos(), 0.999f64.sin(), 0.0);
        assert!(raw.dot(n_last).abs() > 1e-5);
    }
}
