//! No adhesion (the default).

use crate::engine::contact::axes::{Adhesion, Build, Impact};
use crate::engine::contact::part::{Axis, Inputs, ModelError, Part, PartInfo};
use crate::engine::contact::{Contact, Loads, NormalForce};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoAdhesion;

impl Part for NoAdhesion {
    const INFO: PartInfo = PartInfo::new(Axis::Adhesion, "none", "no adhesion");
}

impl Build for NoAdhesion {
    fn build(_inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self)
    }
}

impl Adhesion for NoAdhesion {
    const ACTIVE: bool = false;

    #[inline(always)]
    fn apply(&self, _: &Contact, _: &NormalForce, _: &mut Loads) {}

    fn stiffness(&self, _at: &Impact) -> f64 {
        0.0
    }
}
