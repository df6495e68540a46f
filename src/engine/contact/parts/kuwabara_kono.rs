//! The Kuwabara-Kono dashpot (Table 1, KKn = Hertz + this; Kuwabara & Kono 1987):
//! `f_diss = 3/2 A k dn^{1/2} v_rn`, `k` the elastic law's constant (`k_H`).
//!
//! `A` (seconds) is the material's dissipative constant of the viscoelastic theory
//! (Brilliantov et al. 1996), so the restitution falls with impact speed and grows with size,
//! as it physically does. There is no closed form: `A` is calibrated per material pair at the
//! case's reference impact speed (SPEC section 3).

use crate::engine::contact::axes::{Build, Damping, ElasticForce};
use crate::engine::contact::part::{
    Axis, Inputs, Key, ModelError, Part, PartInfo, RESTITUTION, Shorthand,
};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KuwabaraKonoDashpot {
    /// Dissipative constant `A` in s.
    pub a: f64,
}

/// `[model] damping` of the Kuwabara-Kono dashpot: calibration only.
pub const DAMPING: Key = Key::choice(
    "damping",
    &["calibrated"],
    "A from the restitution by calibrating the isolated impact at the reference speed (the \
     restitution depends on the impact speed: there is no closed form)",
);

impl Part for KuwabaraKonoDashpot {
    const INFO: PartInfo = PartInfo {
        model_keys: &[DAMPING],
        pair_keys: &[RESTITUTION],
        shorthand: Some(Shorthand {
            name: "kkn",
            elastic: "hertz",
        }),
        ..PartInfo::new(
            Axis::Damping,
            "kuwabara_kono",
            "viscoelastic dashpot f_diss = 3/2 A k_H dn^1/2 v_rn (Table 1, KKn), A calibrated to the restitution",
        )
    };
}

impl Build for KuwabaraKonoDashpot {
    fn build(_inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self { a: 0.0 })
    }
}

impl Damping for KuwabaraKonoDashpot {
    #[inline(always)]
    fn force(&self, dn: f64, v_rn: f64, _r_eff: f64, _m_eff: f64, el: &ElasticForce) -> f64 {
        el.constant * dn.sqrt() * (1.5 * self.a * v_rn)
    }

    fn parameter(&self) -> f64 {
        self.a
    }

    fn with_parameter(self, a: f64) -> Self {
        Self { a }
    }

    fn meaning(&self) -> &'static str {
        "A in eta_n = 3/2 A k_H (s)"
    }

    fn closed_form(&self, _method: &str, _e: f64) -> Option<f64> {
        None
    }

    fn scale(&self, k: f64, m_eff: f64, _r_eff: f64, v: f64) -> f64 {
        // Scaling x = x0 X, t = (x0/v) T with x0 = (m v^2/k_H)^{2/5} makes the impact
        // X'' + beta X^{1/2} X' + X^{3/2} = 0 with beta = 3/2 A k_H x0^{3/2}/(m v).
        let x0 = (m_eff * v * v / k).powf(0.4);
        m_eff * v / (1.5 * k * x0 * x0.sqrt())
    }
}
