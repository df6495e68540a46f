//! No rolling resistance (the default).

use crate::engine::contact::axes::{Build, Impact, Rolling};
use crate::engine::contact::part::{Axis, Inputs, ModelError, Part, PartInfo};
use crate::engine::contact::{Contact, Loads, NormalForce};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoRolling;

impl Part for NoRolling {
    const INFO: PartInfo = PartInfo::new(Axis::Rolling, "none", "no rolling resistance");
}

impl Build for NoRolling {
    fn build(_inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self)
    }
}

impl Rolling for NoRolling {
    const ACTIVE: bool = false;
    type State = ();

    #[inline(always)]
    fn apply(&self, _: &Contact, _: &NormalForce, _: f64, _: &mut (), _: &mut Loads) {}

    fn stiffness(&self, _at: &Impact, _k_t: f64) -> (f64, f64) {
        (0.0, 0.0)
    }

    fn reversed(_state: ()) {}
}
