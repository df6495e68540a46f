//! The Zheng-Zhu-Yu dashpot (Table 1, ZZYn = Hertz + this; Zheng, Zhu & Yu 2012):
//! `f_diss = C_n eta_n sqrt(R* dn) v_rn`, with `eta_n` the material's viscosity (Pa s) and
//! `C_n` the paper's correction factor; only their product enters, so it is one value.
//! Calibrated per material pair like the Kuwabara-Kono dashpot; for one material pair the two
//! laws differ only in how the constant is named (`C_n eta_n = 2 A E*`).

use crate::engine::contact::axes::{Build, Damping, ElasticForce};
use crate::engine::contact::part::{
    Axis, Inputs, Key, ModelError, Part, PartInfo, RESTITUTION, Shorthand,
};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZhengZhuYuDashpot {
    /// `C_n eta_n` in Pa s.
    pub c_eta: f64,
}

/// `[model] damping` of the Zheng-Zhu-Yu dashpot: calibration only.
pub const DAMPING: Key = Key::choice(
    "damping",
    &["calibrated"],
    "C_n eta_n from the restitution by calibrating the isolated impact at the reference speed \
     (the restitution depends on the impact speed: there is no closed form)",
);

impl Part for ZhengZhuYuDashpot {
    const INFO: PartInfo = PartInfo {
        model_keys: &[DAMPING],
        pair_keys: &[RESTITUTION],
        shorthand: Some(Shorthand {
            name: "zzyn",
            elastic: "hertz",
        }),
        ..PartInfo::new(
            Axis::Damping,
            "zheng_zhu_yu",
            "viscoelastic dashpot f_diss = C_n eta_n sqrt(R* dn) v_rn (Table 1, ZZYn), calibrated to the restitution",
        )
    };
}

impl Build for ZhengZhuYuDashpot {
    fn build(_inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self { c_eta: 0.0 })
    }
}

impl Damping for ZhengZhuYuDashpot {
    #[inline(always)]
    fn force(&self, dn: f64, v_rn: f64, r_eff: f64, _m_eff: f64, _el: &ElasticForce) -> f64 {
        r_eff.sqrt() * dn.sqrt() * (self.c_eta * v_rn)
    }

    fn parameter(&self) -> f64 {
        self.c_eta
    }

    fn with_parameter(self, c_eta: f64) -> Self {
        Self { c_eta }
    }

    fn meaning(&self) -> &'static str {
        "C_n eta_n (Pa s)"
    }

    fn closed_form(&self, _method: &str, _e: f64) -> Option<f64> {
        None
    }

    fn scale(&self, k: f64, m_eff: f64, r_eff: f64, v: f64) -> f64 {
        // As the Kuwabara-Kono dashpot with 3/2 A k_H = C_n eta_n sqrt(R*).
        let x0 = (m_eff * v * v / k).powf(0.4);
        m_eff * v / (r_eff.sqrt() * x0 * x0.sqrt())
    }
}
