//! The normal damping of the Hertz-Mindlin model, as LIGGGHTS `model hertz` and EDEM compute
//! it: `f_diss = 2 sqrt(5/6) beta sqrt(S_n m*) v_rn` with `S_n = d f_el / d dn` the elastic
//! law's tangent stiffness (`2 E* sqrt(R* dn)` for Hertz) and
//! `beta = -ln e / sqrt(ln^2 e + pi^2)` (LIGGGHTS' `betaeff`, with the opposite sign so that
//! `beta >= 0`).
//!
//! With the Hertz spring this is the Tsuji dashpot of the exact restitution: `S_n = 3/2 k_H
//! sqrt(dn)` makes `f_diss = sqrt(5) beta sqrt(m* k_H) dn^{1/4} v_rn`, the TTIn damping of
//! SPEC section 3, so `beta` realises `e` exactly without clipping.

use crate::engine::contact::axes::{Build, Damping, ElasticForce};
use crate::engine::contact::part::{Axis, Inputs, Key, ModelError, Part, PartInfo, RESTITUTION};

/// `2 sqrt(5/6)` (the constant of LIGGGHTS' `sqrtFiveOverSix`, doubled).
const TWO_SQRT_FIVE_SIXTHS: f64 = 2.0 * 0.912_870_929_175_276_9;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MindlinDashpot {
    /// `beta = -ln e / sqrt(ln^2 e + pi^2)`, dimensionless.
    pub beta: f64,
}

/// `[model] damping` of the Hertz-Mindlin dashpot.
pub const DAMPING: Key = Key::choice(
    "damping",
    &["exact", "calibrated"],
    "beta from the restitution: -ln e / sqrt(ln^2 e + pi^2) as LIGGGHTS and EDEM (exact without \
     clipping), or a calibration of the isolated impact at the reference speed honouring \
     clip_tensile",
);

impl Part for MindlinDashpot {
    const INFO: PartInfo = PartInfo {
        model_keys: &[DAMPING],
        pair_keys: &[RESTITUTION],
        ..PartInfo::new(
            Axis::Damping,
            "mindlin",
            "Hertz-Mindlin dashpot f_diss = 2 sqrt(5/6) beta sqrt(S_n m*) v_rn, S_n = 2 E* sqrt(R* dn) (LIGGGHTS hertz, EDEM)",
        )
    };
}

impl Build for MindlinDashpot {
    fn build(_inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self { beta: 0.0 })
    }
}

impl Damping for MindlinDashpot {
    #[inline(always)]
    fn force(&self, _dn: f64, v_rn: f64, _r_eff: f64, m_eff: f64, el: &ElasticForce) -> f64 {
        TWO_SQRT_FIVE_SIXTHS * self.beta * (el.tangent * m_eff).sqrt() * v_rn
    }

    fn parameter(&self) -> f64 {
        self.beta
    }

    fn with_parameter(self, beta: f64) -> Self {
        Self { beta }
    }

    fn meaning(&self) -> &'static str {
        "beta in 2 sqrt(5/6) beta sqrt(S_n m*) (dimensionless)"
    }

    fn closed_form(&self, method: &str, e: f64) -> Option<f64> {
        (method == "exact").then(|| beta(e))
    }

    fn scale(&self, _k: f64, _m_eff: f64, _r_eff: f64, _v: f64) -> f64 {
        1.0
    }
}

/// `-ln e / sqrt(ln^2 e + pi^2)`: LIGGGHTS' `betaeff` (`MODEL_PARAMS::createBetaEff`) with the
/// opposite sign.
pub fn beta(e: f64) -> f64 {
    let l = e.ln();
    -l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::super::{Hertz, tsuji};
    use super::*;
    use crate::engine::contact::NormalLaw;
    use crate::engine::contact::calibrate::restitution;

    #[test]
    fn with_the_hertz_spring_it_is_the_exact_tsuji_dashpot() {
        // sqrt(5) beta = tsuji::beta_exact (SPEC section 3), to round-off.
        for e in [0.1, 0.5, 0.8, 0.972] {
            assert!((5f64.sqrt() * beta(e) - tsuji::beta_exact(e)).abs() < 1e-15);
        }
        // And so the isolated impact without clipping rebounds with e (RK4 of the impact, as
        // calibration integrates it: error ~1e-6).
        let law = NormalLaw {
            elastic: Hertz {
                k_factor: 4.0 / 3.0 * 2.5e10,
            },
            damping: MindlinDashpot { beta: beta(0.5) },
            clip_tensile: false,
        };
        let e = restitution(&law, 0.0117286 / 2.0, 0.005, 2.0, false);
        assert!((e - 0.5).abs() < 1e-5, "{e}");
    }
}
