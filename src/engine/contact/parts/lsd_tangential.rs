//! The linear tangential spring-dashpot of LSD (Table 2): constant `k_t` (N/m) and constant
//! `eta_t` (kg/s), with the Coulomb limit and the Maw/Tsuji rescaling of Eqs. 6-8
//! ([`crate::engine::contact::coulomb::table_two`]).

use super::linear::NORMAL_STIFFNESS;
use crate::engine::contact::axes::{Build, History, Impact, Tangential};
use crate::engine::contact::coulomb::table_two;
use crate::engine::contact::part::{
    Axis, FRICTION, Inputs, Key, ModelError, Part, PartInfo, Range, tangential_damping,
};
use crate::engine::contact::{Contact, Loads, NormalForce};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearTangential {
    pub k_t: f64,
    pub eta_t: f64,
    /// Friction coefficient `mu`.
    pub mu: f64,
}

/// `[model] tangential_stiffness`.
pub const TANGENTIAL_STIFFNESS: Key = Key::derived(
    "tangential_stiffness",
    "kt_over_kn x normal_stiffness when normal = \"lsd\"",
    Range::Positive,
    "N/m",
    "spring stiffness k_t of the linear tangential law",
);

/// `[model] kt_over_kn`.
pub const KT_OVER_KN: Key = Key::optional(
    "kt_over_kn",
    2.0 / 7.0,
    Range::Positive,
    "-",
    "k_t / k_n when tangential_stiffness is left out and the normal spring is linear",
);

impl Part for LinearTangential {
    const INFO: PartInfo = PartInfo {
        model_keys: &[TANGENTIAL_STIFFNESS, KT_OVER_KN],
        pair_keys: &[
            FRICTION,
            tangential_damping("kg/s", "tangential dashpot eta_t of F_t0 = -k_t d_t - eta_t v_t"),
        ],
        ..PartInfo::new(
            Axis::Tangential,
            "lsd",
            "linear spring-dashpot F_t0 = -k_t d_t - eta_t v_t with the Coulomb limit (Table 2, Eqs. 5-8)",
        )
    };
}

impl Build for LinearTangential {
    fn build(inputs: &Inputs) -> Result<Self, ModelError> {
        let model = inputs.model;
        let k_t = match (
            model.get_number(TANGENTIAL_STIFFNESS.name),
            model.get_number(NORMAL_STIFFNESS.name),
        ) {
            (Some(k), _) => k,
            (None, Some(k_n)) => model.number(KT_OVER_KN.name) * k_n,
            (None, None) => {
                return Err(ModelError::model(
                    TANGENTIAL_STIFFNESS.name,
                    "tangential = \"lsd\" with a Hertz normal law needs its own stiffness",
                    "add [model] tangential_stiffness = <N/m>",
                ));
            }
        };
        Ok(Self {
            k_t,
            eta_t: inputs.pair.number("tangential_damping"),
            mu: inputs.pair.number(FRICTION.name),
        })
    }
}

impl Tangential for LinearTangential {
    fn inert(&self) -> bool {
        self.mu == 0.0
    }

    fn stiffness(&self, _at: &Impact) -> (f64, f64) {
        (self.k_t, self.eta_t)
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
        table_two(c, normal, self.mu, history, state, loads, |_| {
            (self.k_t, self.eta_t)
        })
    }
}
