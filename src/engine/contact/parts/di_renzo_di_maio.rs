//! The Di Renzo-Di Maio tangential law (Table 2, DDt; Di Renzo & Di Maio 2004): the Mindlin
//! no-slip stiffness `k_t = 16/3 G* sqrt(R* dn)` and a constant `eta_t` (kg/s; the paper
//! uses 0), with the Coulomb limit and the Maw/Tsuji rescaling of Eqs. 6-8.

use crate::engine::contact::axes::{Build, History, Impact, Tangential};
use crate::engine::contact::coulomb::table_two;
use crate::engine::contact::part::{
    Axis, FRICTION, Inputs, ModelError, Part, PartInfo, tangential_damping,
};
use crate::engine::contact::{Contact, Loads, NormalForce};
use crate::engine::material::effective_shear_modulus;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiRenzoDiMaio {
    /// `16/3 G*`.
    pub g_factor: f64,
    pub eta_t: f64,
    /// Friction coefficient `mu`.
    pub mu: f64,
}

impl Part for DiRenzoDiMaio {
    const INFO: PartInfo = PartInfo {
        pair_keys: &[
            FRICTION,
            tangential_damping("kg/s", "tangential dashpot eta_t of F_t0 = -k_t d_t - eta_t v_t"),
        ],
        ..PartInfo::new(
            Axis::Tangential,
            "ddt",
            "Mindlin spring k_t = 16/3 G* sqrt(R* dn), dashpot eta_t, Coulomb limit (Table 2 DDt, Eqs. 5-8)",
        )
    };
}

impl Build for DiRenzoDiMaio {
    fn build(inputs: &Inputs) -> Result<Self, ModelError> {
        let (a, b) = inputs.materials;
        Ok(Self {
            g_factor: 16.0 / 3.0 * effective_shear_modulus(a, b),
            eta_t: inputs.pair.number("tangential_damping"),
            mu: inputs.pair.number(FRICTION.name),
        })
    }
}

impl Tangential for DiRenzoDiMaio {
    fn inert(&self) -> bool {
        self.mu == 0.0
    }

    fn stiffness(&self, at: &Impact) -> (f64, f64) {
        (self.g_factor * (at.r_eff * at.overlap).sqrt(), self.eta_t)
    }

    #[inline(always)]
    fn apply<H: History>(
        &self,
        c: &Contact,
        normal: &NormalForce,
        history: &H,
        state: &mut H::State,
        loads: &mut Loads,
    ) -> f64 {
        let k_t = self.g_factor * (c.r_eff * c.overlap).sqrt();
        table_two(c, normal, self.mu, history, state, loads, |_| {
            (k_t, self.eta_t)
        })
    }
}
