//! The tangential law of the Hertz-Mindlin (no slip) model, as LIGGGHTS
//! `model hertz tangential history` (`normal_model_hertz.h`, `tangential_model_history.h`) and
//! EDEM compute it:
//!
//! - spring `k_t = 8 G* sqrt(R* dn)` on the stored displacement `d_t` (advanced and corrected
//!   by the history part; LIGGGHTS' is the vector correction, Eqs. 11-12);
//! - dashpot `gamma_t = 2 sqrt(5/6) beta sqrt(k_t m*)`, with the `beta` of the normal
//!   damping, `-ln e / sqrt(ln^2 e + pi^2)`, from the pair's restitution;
//! - the Coulomb limit as LIGGGHTS applies it, to the spring: if `k_t |d_t| > mu |F_n|` the
//!   contact slides, the force is the spring scaled to `mu |F_n|` without the dashpot, and the
//!   stored displacement becomes `d_t = -F_t / k_t`; otherwise it sticks and
//!   `F_t = -k_t d_t - gamma_t v_t`.
//!
//! While the spring sticks, LIGGGHTS lets the dashpot take the total past `mu |F_n|`. With
//! `[model] coulomb_limit = "total"` (the default) tumble scales such a total back to
//! `mu |F_n|` (the stored spring unchanged), so that `|F_t| <= mu |F_n|` always holds, as
//! Coulomb's law says of the whole tangential force, and `|F_n|` is the compressive normal
//! force ([`NormalForce::compressive`]). `"liggghts"` reproduces LIGGGHTS 3.8: the limit on
//! the spring alone, with `|F_n|` the modulus of the normal force even when it is tensile. In
//! gross sliding under compression both give `|F_t| = mu |F_n|` exactly, along the spring.
//! With no stored displacement (`history = "none"`) the spring is zero and the dashpot alone
//! is Coulomb limited under either setting, as LIGGGHTS' `tangential no_history`.

use super::mindlin_damping::beta;
use crate::engine::contact::axes::{Build, History, Impact, Tangential};
use crate::engine::contact::part::{
    Axis, FRICTION, Inputs, Key, ModelError, Part, PartInfo, RESTITUTION,
};
use crate::engine::contact::{Contact, Loads, NormalForce};
use crate::engine::material::effective_shear_modulus;

/// `2 sqrt(5/6)`.
const TWO_SQRT_FIVE_SIXTHS: f64 = 2.0 * 0.912_870_929_175_276_9;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MindlinTangential {
    /// `8 G*`.
    pub g_factor: f64,
    /// `beta = -ln e / sqrt(ln^2 e + pi^2)` of the pair's restitution.
    pub beta: f64,
    /// Friction coefficient `mu`.
    pub mu: f64,
    /// `coulomb_limit = "liggghts"`: the limit bounds only the spring, with the modulus of
    /// the normal force (LIGGGHTS 3.8); else the total, with its compressive part.
    pub liggghts: bool,
}

/// `[model] coulomb_limit`.
pub const COULOMB_LIMIT: Key = Key::choice(
    "coulomb_limit",
    &["total", "liggghts"],
    "what the Coulomb limit bounds: the total force, spring and dashpot, by mu times the \
     compressive normal force (|F_t| <= mu max(F_n, 0) always), or, as LIGGGHTS 3.8, the \
     spring alone by mu |F_n| (the dashpot may take the total past it while the spring \
     sticks, and a tensile F_n still allows friction)",
);

impl Part for MindlinTangential {
    const INFO: PartInfo = PartInfo {
        model_keys: &[COULOMB_LIMIT],
        pair_keys: &[FRICTION, RESTITUTION],
        ..PartInfo::new(
            Axis::Tangential,
            "mindlin",
            "Hertz-Mindlin no-slip spring k_t = 8 G* sqrt(R* dn), dashpot 2 sqrt(5/6) beta sqrt(k_t m*), Coulomb limit on the spring (LIGGGHTS tangential history, EDEM)",
        )
    };
}

impl Build for MindlinTangential {
    fn build(inputs: &Inputs) -> Result<Self, ModelError> {
        let (a, b) = inputs.materials;
        Ok(Self {
            g_factor: 8.0 * effective_shear_modulus(a, b),
            beta: beta(inputs.pair.number(RESTITUTION.name)),
            mu: inputs.pair.number(FRICTION.name),
            liggghts: inputs.model.choice(COULOMB_LIMIT.name) == "liggghts",
        })
    }
}

impl Tangential for MindlinTangential {
    fn inert(&self) -> bool {
        self.mu == 0.0
    }

    /// The spring and the dashpot of the stuck contact.
    fn stiffness(&self, at: &Impact) -> (f64, f64) {
        let k_t = self.g_factor * (at.r_eff * at.overlap).sqrt();
        (
            k_t,
            TWO_SQRT_FIVE_SIXTHS * self.beta * (k_t * at.m_eff).sqrt(),
        )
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
        let v_t = c.tangential_velocity();
        let d_t = history.advance(state, c.normal, v_t, c.dt);
        let k_t = self.g_factor * (c.r_eff * c.overlap).sqrt();
        let spring = -(k_t * d_t);
        let f_spring = k_t * d_t.length();
        let f_coulomb = self.mu
            * if self.liggghts {
                normal.total.abs()
            } else {
                normal.compressive()
            };
        let force = if f_spring > f_coulomb {
            // Sliding: the spring carries the Coulomb force, the dashpot is off.
            let limited = spring * (f_coulomb / f_spring);
            history.store(state, -limited / k_t);
            limited
        } else {
            history.store(state, d_t);
            let gamma_t = TWO_SQRT_FIVE_SIXTHS * self.beta * (k_t * c.m_eff).sqrt();
            let total = spring - gamma_t * v_t;
            let magnitude = total.length();
            if (!self.liggghts || f_spring == 0.0) && magnitude > f_coulomb {
                total * (f_coulomb / magnitude)
            } else {
                total
            }
        };
        loads.add_at_contact(c, force);
        k_t
    }
}
