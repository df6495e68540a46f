//! The linear dashpot of LSD (Table 1, Cundall & Strack; LSD = linear spring + this):
//! `f_diss = eta_n v_rn` with `eta_n = beta sqrt(m* k)`, `k` the elastic law's constant (`k_n`
//! for the linear spring). SPEC section 3 gives `beta` exactly for a restitution `e` without
//! clipping, [`beta_exact`].

use crate::engine::contact::axes::{Build, Damping, ElasticForce};
use crate::engine::contact::part::{
    Axis, Inputs, Key, ModelError, Part, PartInfo, RESTITUTION, Shorthand,
};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViscousDashpot {
    /// Dimensionless damping `beta = eta_n / sqrt(m* k_n)`.
    pub beta: f64,
}

/// `[model] damping` of the linear dashpot.
pub const DAMPING: Key = Key::choice(
    "damping",
    &["exact", "calibrated"],
    "beta from the restitution: exact -2 ln e / sqrt(ln^2 e + pi^2) (without clipping), or a \
     calibration of the isolated impact at the reference speed honouring clip_tensile",
);

impl Part for ViscousDashpot {
    const INFO: PartInfo = PartInfo {
        model_keys: &[DAMPING],
        pair_keys: &[RESTITUTION],
        shorthand: Some(Shorthand {
            name: "lsd",
            elastic: "linear",
        }),
        ..PartInfo::new(
            Axis::Damping,
            "viscous",
            "linear dashpot f_diss = beta sqrt(m* k_n) v_rn (Table 1, LSD), beta from the restitution",
        )
    };
}

impl Build for ViscousDashpot {
    fn build(_inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self { beta: 0.0 })
    }
}

impl Damping for ViscousDashpot {
    #[inline(always)]
    fn force(&self, _dn: f64, v_rn: f64, _r_eff: f64, m_eff: f64, el: &ElasticForce) -> f64 {
        let eta_n = self.beta * (m_eff * el.constant).sqrt();
        eta_n * v_rn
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
        (method == "exact").then(|| beta_exact(e))
    }

    fn scale(&self, _k: f64, _m_eff: f64, _r_eff: f64, _v: f64) -> f64 {
        1.0
    }
}

/// SPEC section 3, LSD: exact `eta_n / sqrt(m* k_n)` for restitution `e` without clipping.
pub fn beta_exact(e: f64) -> f64 {
    let l = e.ln();
    -2.0 * l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_matches_the_reference_table() {
        // chung_ooi.toml linear_dashpot_restitution: zeta = beta/2 = 0.59116 at e = 0.1,
        // 0.21545 at 0.5.
        assert!((beta_exact(0.1) / 2.0 - 0.59116).abs() < 1e-5);
        assert!((beta_exact(0.5) / 2.0 - 0.21545).abs() < 1e-5);
        assert_eq!(beta_exact(1.0), 0.0);
    }
}
