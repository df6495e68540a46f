//! The Tsuji dashpot (Table 1, TTIn = Hertz + this; Tsuji, Tanaka & Ishida 1992):
//! `f_diss = eta_n dn^{1/4} v_rn` with `eta_n = beta sqrt(m* k)`, `k` the elastic law's
//! constant (`k_H` for Hertz). `beta` follows from the restitution: the paper's fit
//! [`beta_paper`] or the exact value [`beta_exact`] (SPEC section 3), or calibration.

use crate::engine::contact::axes::{Build, Damping, ElasticForce};
use crate::engine::contact::part::{
    Axis, Inputs, Key, ModelError, Part, PartInfo, RESTITUTION, Shorthand,
};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TsujiDashpot {
    /// Dimensionless damping `beta = eta_n / sqrt(m* k_H)`.
    pub beta: f64,
}

/// `[model] damping` of the Tsuji dashpot.
pub const DAMPING: Key = Key::choice(
    "damping",
    &["paper_fit", "exact", "calibrated"],
    "beta from the restitution: the paper's fit -2.2664 ln e / sqrt(ln^2 e + 10.1354), the exact \
     -sqrt(5) ln e / sqrt(ln^2 e + pi^2) (without clipping), or a calibration of the isolated \
     impact at the reference speed honouring clip_tensile",
);

impl Part for TsujiDashpot {
    const INFO: PartInfo = PartInfo {
        model_keys: &[DAMPING],
        pair_keys: &[RESTITUTION],
        shorthand: Some(Shorthand {
            name: "ttin",
            elastic: "hertz",
        }),
        ..PartInfo::new(
            Axis::Damping,
            "tsuji",
            "Tsuji dashpot f_diss = beta sqrt(m* k_H) dn^1/4 v_rn (Table 1, TTIn), beta from the restitution",
        )
    };
}

impl Build for TsujiDashpot {
    fn build(_inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self { beta: 0.0 })
    }
}

impl Damping for TsujiDashpot {
    #[inline(always)]
    fn force(&self, dn: f64, v_rn: f64, _r_eff: f64, m_eff: f64, el: &ElasticForce) -> f64 {
        let eta_n = self.beta * (m_eff * el.constant).sqrt();
        eta_n * dn.sqrt().sqrt() * v_rn
    }

    fn parameter(&self) -> f64 {
        self.beta
    }

    fn with_parameter(self, beta: f64) -> Self {
        Self { beta }
    }

    fn meaning(&self) -> &'static str {
        "beta = eta_n / sqrt(m* k) (dimensionless)"
    }

    fn closed_form(&self, method: &str, e: f64) -> Option<f64> {
        match method {
            "paper_fit" => Some(beta_paper(e)),
            "exact" => Some(beta_exact(e)),
            _ => None,
        }
    }

    fn scale(&self, _k: f64, _m_eff: f64, _r_eff: f64, _v: f64) -> f64 {
        1.0
    }
}

/// The paper's TTIn damping (after Norouzi et al. 2016):
/// `eta_n = -2.2664 ln(e) sqrt(m* k_H) / sqrt(ln(e)^2 + 10.1354)`. A fit, 1.7% low at e = 0.1.
pub fn beta_paper(e: f64) -> f64 {
    let l = e.ln();
    -2.2664 * l / (l * l + 10.1354).sqrt()
}

/// SPEC section 3: the exact TTIn damping without clipping,
/// `eta_n = -sqrt(5) ln(e) sqrt(m* k_H) / sqrt(ln(e)^2 + pi^2)`
/// (`y = dn^{5/4}` turns TTIn into a linear oscillator).
pub fn beta_exact(e: f64) -> f64 {
    let l = e.ln();
    -(5.0f64).sqrt() * l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms_match_reference_tables() {
        // ../shared/reference/chung_ooi.toml, tsuji_hertz_dashpot_restitution:
        // alpha_exact_no_clip and alpha_approx_2_2664 at e = 0.1, 0.5, 0.9 (5 digits given).
        let cases = [
            (0.1, 1.32186, 1.32821),
            (0.5, 0.48177, 0.48215),
            (0.9, 0.07495, 0.07496),
        ];
        for (e, exact, paper) in cases {
            assert!((beta_exact(e) - exact).abs() < 1e-5, "exact at {e}");
            assert!((beta_paper(e) - paper).abs() < 1e-5, "paper at {e}");
        }
    }
}
