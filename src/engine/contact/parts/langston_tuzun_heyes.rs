//! The Langston-Tuzun-Heyes tangential law (Table 2, LTHt; Langston, Tuzun & Heyes 1994/95):
//! the micro-slip spring `k_t = mu |F_n| [1 - (1 - s/d_tmax)^{3/2}] / s` and the damping
//! `eta_t' = eta_t (6 m* mu |F_n| sqrt(1 - s/d_tmax) / d_tmax)^{1/2}` with `eta_t`
//! dimensionless, `s = min(|d_t|, d_tmax)`.

use crate::engine::contact::axes::{Build, History, Impact, Tangential};
use crate::engine::contact::coulomb::{micro_slip, slip_constants, slip_displacement_factor, table_two};
use crate::engine::contact::part::{
    Axis, FRICTION, Inputs, ModelError, Part, PartInfo, tangential_damping,
};
use crate::engine::contact::{Contact, Loads, NormalForce};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LangstonTuzunHeyes {
    /// [`slip_displacement_factor`] of the pair's Poisson ratio.
    pub slip_factor: f64,
    /// Dimensionless damping `eta_t`.
    pub eta_t: f64,
    /// Friction coefficient `mu`.
    pub mu: f64,
}

impl Part for LangstonTuzunHeyes {
    const INFO: PartInfo = PartInfo {
        pair_keys: &[
            FRICTION,
            tangential_damping("-", "dimensionless eta_t of eta_t' = eta_t (6 m* mu |F_n| sqrt(1 - s/d_tmax) / d_tmax)^1/2"),
        ],
        ..PartInfo::new(
            Axis::Tangential,
            "ltht",
            "micro-slip spring mu |F_n| [1 - (1 - s/d_tmax)^1.5] / s with its damping, Coulomb limit (Table 2 LTHt)",
        )
    };
}

impl Build for LangstonTuzunHeyes {
    fn build(inputs: &Inputs) -> Result<Self, ModelError> {
        let (a, b) = inputs.materials;
        Ok(Self {
            slip_factor: slip_displacement_factor(slip_constants(a, b).0),
            eta_t: inputs.pair.number("tangential_damping"),
            mu: inputs.pair.number(FRICTION.name),
        })
    }
}

impl Tangential for LangstonTuzunHeyes {
    fn inert(&self) -> bool {
        self.mu == 0.0
    }

    /// The micro-slip spring at zero displacement (Mindlin's initial stiffness) and its
    /// dashpot, under the elastic force of the reference impact.
    fn stiffness(&self, at: &Impact) -> (f64, f64) {
        let f_n = at.elastic.force;
        match micro_slip(at.overlap, f_n, self.mu, 0.0, self.slip_factor) {
            Some(m) => (
                m.k_t,
                self.eta_t * (6.0 * at.m_eff * self.mu * f_n / m.d_max).sqrt(),
            ),
            None => (0.0, 0.0),
        }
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
        let f_n = normal.compressive();
        table_two(c, normal, self.mu, history, state, loads, |s| {
            match micro_slip(c.overlap, f_n, self.mu, s, self.slip_factor) {
                Some(m) => {
                    let eta =
                        self.eta_t * (6.0 * c.m_eff * self.mu * f_n * m.sqrt_1mx / m.d_max).sqrt();
                    (m.k_t, eta)
                }
                None => (0.0, 0.0),
            }
        })
    }
}
