//! Eq. 9 without Eq. 10: `d_t = d_t + v_t dt`, never projected. Only for tests and reports that
//! show why the correction matters: the spring then acquires a normal component.

use crate::Vec3;
use crate::engine::contact::axes::{Build, History};
use crate::engine::contact::part::{Axis, Inputs, ModelError, Part, PartInfo};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Uncorrected;

impl Part for Uncorrected {
    const INFO: PartInfo = PartInfo::new(
        Axis::History,
        "uncorrected",
        "d_t = d_t + v_t dt, never projected (Eq. 9 alone; for showing why correction matters)",
    );
}

impl Build for Uncorrected {
    fn build(_inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self)
    }
}

impl History for Uncorrected {
    type State = Vec3;

    #[inline(always)]
    fn advance(&self, state: &mut Vec3, _n: Vec3, v_t: Vec3, dt: f64) -> Vec3 {
        *state + v_t * dt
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
