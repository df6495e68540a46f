//! No stored displacement at all (`history = "none"`): the trial force is the dashpot
//! `-eta_t v_t` alone, Coulomb limited, as LIGGGHTS' `tangential no_history`. Costs no memory.

use crate::Vec3;
use crate::engine::contact::axes::{Build, History};
use crate::engine::contact::part::{Axis, Inputs, ModelError, Part, PartInfo};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoHistory;

impl Part for NoHistory {
    const INFO: PartInfo = PartInfo::new(
        Axis::History,
        "none",
        "no stored displacement: the tangential force is the dashpot alone, Coulomb limited",
    );
}

impl Build for NoHistory {
    fn build(_inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self)
    }
}

impl History for NoHistory {
    type State = ();

    #[inline(always)]
    fn advance(&self, _state: &mut (), _n: Vec3, _v_t: Vec3, _dt: f64) -> Vec3 {
        Vec3::ZERO
    }

    #[inline(always)]
    fn store(&self, _state: &mut (), _d_t: Vec3) {}

    fn displacement(_state: &()) -> Vec3 {
        Vec3::ZERO
    }

    fn reversed(_state: ()) {}
}
