//! No tangential force at all. A scene whose tangential law would give no force for any pair
//! (zero friction everywhere) runs with this, so that it computes no torque and integrates no
//! rotation.

use crate::engine::contact::axes::{Build, History, Impact, Tangential};
use crate::engine::contact::part::{Axis, Inputs, ModelError, Part, PartInfo};
use crate::engine::contact::{Contact, Loads, NormalForce};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Frictionless;

impl Part for Frictionless {
    const INFO: PartInfo = PartInfo::new(
        Axis::Tangential,
        "none",
        "no tangential force (what zero friction everywhere runs as)",
    );
}

impl Build for Frictionless {
    fn build(_inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self)
    }
}

impl Tangential for Frictionless {
    const ACTIVE: bool = false;

    fn inert(&self) -> bool {
        true
    }

    fn stiffness(&self, _at: &Impact) -> (f64, f64) {
        (0.0, 0.0)
    }

    #[inline(always)]
    fn apply<H: History>(
        &self,
        _c: &Contact,
        _normal: &NormalForce,
        _history: &H,
        _state: &mut H::State,
        _loads: &mut Loads,
    ) -> f64 {
        0.0
    }
}
