//! Normal force models of the paper's Table 1 (Eqs. 3-4, SPEC section 3).
//!
//! Each model is a small `Copy` type holding the constants of one material pair; the per-contact
//! quantities (`R*`, `m*`, overlap, normal speed) are arguments. The kernel is generic over
//! [`NormalModel`], so the choice costs nothing per contact.
//!
//! Every model is parameterised by one damping value, so that [`crate::contact::calibrate`]
//! can find the value that gives a target restitution for any of them.

/// A normal contact law: the scalar normal force, positive when repulsive.
pub trait NormalModel: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// Name used in case files and reports.
    const NAME: &'static str;

    /// `f_el + f_diss` of Eqs. 3-4 for overlap `dn > 0` and normal approach speed `v_rn`
    /// (positive while approaching), before any tensile clipping.
    fn force(&self, dn: f64, v_rn: f64, r_eff: f64, m_eff: f64) -> f64;

    /// The elastic part alone, `f_el`.
    fn elastic(&self, dn: f64, r_eff: f64) -> f64;

    /// The model's damping parameter (its meaning is model specific, see each type).
    fn damping(&self) -> f64;

    /// The same model with another damping parameter.
    fn with_damping(self, damping: f64) -> Self;

    /// A damping value on the natural scale of an impact of reduced mass `m_eff`, radius
    /// `r_eff` at speed `v`: the unit in which calibration searches.
    fn damping_scale(&self, m_eff: f64, r_eff: f64, v: f64) -> f64;

    /// Duration of an elastic impact at speed `v`, to size integration steps.
    fn elastic_contact_time(&self, m_eff: f64, r_eff: f64, v: f64) -> f64;
}

/// `x^{3/2}` without `powf`.
#[inline(always)]
fn pow_1_5(x: f64) -> f64 {
    x * x.sqrt()
}

/// Elastic Hertz impact time from the stiffness factor `k_H / sqrt(R*) = 4/3 E*`
/// (SPEC section 6 with `E* = 3/4 * factor`).
fn hertz_time(k_factor: f64, m_eff: f64, r_eff: f64, v: f64) -> f64 {
    crate::material::hertz_contact_time(m_eff, r_eff, 0.75 * k_factor, v)
}

/// Table 1, LSD (Cundall & Strack): `f_el = k_n dn`, `f_diss = eta_n v_rn`, with
/// `eta_n = beta sqrt(m* k_n)`.
///
/// `beta` is dimensionless; SPEC section 3 gives the exact value for a restitution `e` without
/// clipping, `beta = -2 ln(e) / sqrt(ln(e)^2 + pi^2)` ([`lsd_beta`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearSpringDashpot {
    /// Spring stiffness `k_n` in N/m.
    pub k_n: f64,
    /// Dimensionless damping `beta = eta_n / sqrt(m* k_n)`.
    pub beta: f64,
}

impl NormalModel for LinearSpringDashpot {
    const NAME: &'static str = "lsd";

    #[inline(always)]
    fn force(&self, dn: f64, v_rn: f64, _r_eff: f64, m_eff: f64) -> f64 {
        let eta_n = self.beta * (m_eff * self.k_n).sqrt();
        self.k_n * dn + eta_n * v_rn
    }

    fn elastic(&self, dn: f64, _r_eff: f64) -> f64 {
        self.k_n * dn
    }

    fn damping(&self) -> f64 {
        self.beta
    }

    fn with_damping(self, beta: f64) -> Self {
        Self { beta, ..self }
    }

    fn damping_scale(&self, _m: f64, _r: f64, _v: f64) -> f64 {
        1.0
    }

    fn elastic_contact_time(&self, m_eff: f64, _r: f64, _v: f64) -> f64 {
        crate::material::linear_contact_time(m_eff, self.k_n)
    }
}

/// SPEC section 3, LSD: exact `eta_n / sqrt(m* k_n)` for restitution `e` without clipping.
pub fn lsd_beta(e: f64) -> f64 {
    let l = e.ln();
    -2.0 * l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
}

/// Table 1, TTIn (Tsuji, Tanaka & Ishida 1992): `f_el = k_H dn^{3/2}`,
/// `f_diss = eta_n dn^{1/4} v_rn`, `k_H = 4/3 E* sqrt(R*)`, `eta_n = beta sqrt(m* k_H)`.
///
/// `beta` is dimensionless and independent of impact speed (SPEC section 3): the paper's fit
/// [`tsuji_beta_paper`] or the exact value [`tsuji_beta_exact`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TsujiTanakaIshida {
    /// `4/3 E*`, so that `k_H = k_factor sqrt(R*)`.
    pub k_factor: f64,
    /// Dimensionless damping `beta = eta_n / sqrt(m* k_H)`.
    pub beta: f64,
}

impl NormalModel for TsujiTanakaIshida {
    const NAME: &'static str = "ttin";

    #[inline(always)]
    fn force(&self, dn: f64, v_rn: f64, r_eff: f64, m_eff: f64) -> f64 {
        let k_h = self.k_factor * r_eff.sqrt();
        let eta_n = self.beta * (m_eff * k_h).sqrt();
        let sqrt_dn = dn.sqrt();
        k_h * dn * sqrt_dn + eta_n * sqrt_dn.sqrt() * v_rn
    }

    fn elastic(&self, dn: f64, r_eff: f64) -> f64 {
        self.k_factor * r_eff.sqrt() * pow_1_5(dn)
    }

    fn damping(&self) -> f64 {
        self.beta
    }

    fn with_damping(self, beta: f64) -> Self {
        Self { beta, ..self }
    }

    fn damping_scale(&self, _m: f64, _r: f64, _v: f64) -> f64 {
        1.0
    }

    fn elastic_contact_time(&self, m_eff: f64, r_eff: f64, v: f64) -> f64 {
        hertz_time(self.k_factor, m_eff, r_eff, v)
    }
}

/// The paper's TTIn damping (after Norouzi et al. 2016):
/// `eta_n = -2.2664 ln(e) sqrt(m* k_H) / sqrt(ln(e)^2 + 10.1354)`. A fit, 1.7% low at e = 0.1.
pub fn tsuji_beta_paper(e: f64) -> f64 {
    let l = e.ln();
    -2.2664 * l / (l * l + 10.1354).sqrt()
}

/// SPEC section 3: the exact TTIn damping without clipping,
/// `eta_n = -sqrt(5) ln(e) sqrt(m* k_H) / sqrt(ln(e)^2 + pi^2)`
/// (`y = dn^{5/4}` turns TTIn into a linear oscillator).
pub fn tsuji_beta_exact(e: f64) -> f64 {
    let l = e.ln();
    -(5.0f64).sqrt() * l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
}

/// Table 1, KKn (Kuwabara & Kono 1987): `f_el = k_H dn^{3/2}`, `f_diss = eta_n dn^{1/2} v_rn`
/// with `eta_n = 3/2 A k_H`.
///
/// `A` (seconds) is the material's dissipative constant of the viscoelastic theory
/// (Brilliantov et al. 1996), so the restitution falls with impact speed and grows with size,
/// as it physically does. There is no closed form: `A` is calibrated per material pair at the
/// case's reference impact speed (SPEC section 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KuwabaraKono {
    /// `4/3 E*`, so that `k_H = k_factor sqrt(R*)`.
    pub k_factor: f64,
    /// Dissipative constant `A` in s.
    pub a: f64,
}

impl NormalModel for KuwabaraKono {
    const NAME: &'static str = "kkn";

    #[inline(always)]
    fn force(&self, dn: f64, v_rn: f64, r_eff: f64, _m_eff: f64) -> f64 {
        let k_h = self.k_factor * r_eff.sqrt();
        let sqrt_dn = dn.sqrt();
        k_h * sqrt_dn * (dn + 1.5 * self.a * v_rn)
    }

    fn elastic(&self, dn: f64, r_eff: f64) -> f64 {
        self.k_factor * r_eff.sqrt() * pow_1_5(dn)
    }

    fn damping(&self) -> f64 {
        self.a
    }

    fn with_damping(self, a: f64) -> Self {
        Self { a, ..self }
    }

    fn damping_scale(&self, m_eff: f64, r_eff: f64, v: f64) -> f64 {
        // Scaling x = x0 X, t = (x0/v) T with x0 = (m v^2/k_H)^{2/5} makes the impact
        // X'' + beta X^{1/2} X' + X^{3/2} = 0 with beta = 3/2 A k_H x0^{3/2}/(m v).
        let k_h = self.k_factor * r_eff.sqrt();
        let x0 = (m_eff * v * v / k_h).powf(0.4);
        m_eff * v / (1.5 * k_h * pow_1_5(x0))
    }

    fn elastic_contact_time(&self, m_eff: f64, r_eff: f64, v: f64) -> f64 {
        hertz_time(self.k_factor, m_eff, r_eff, v)
    }
}

/// Table 1, ZZYn (Zheng, Zhu & Yu 2012): `f_el = k_H dn^{3/2}`,
/// `f_diss = C_n eta_n sqrt(R* dn) v_rn`, with `eta_n` the material's viscosity (Pa s) and
/// `C_n` the paper's correction factor; only their product enters, so it is stored as one
/// value. Calibrated per material pair like [`KuwabaraKono`]; for one material pair the two
/// laws differ only in how the constant is named (`C_n eta_n = 2 A E*`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZhengZhuYu {
    /// `4/3 E*`, so that `k_H = k_factor sqrt(R*)`.
    pub k_factor: f64,
    /// `C_n eta_n` in Pa s.
    pub c_eta: f64,
}

impl NormalModel for ZhengZhuYu {
    const NAME: &'static str = "zzyn";

    #[inline(always)]
    fn force(&self, dn: f64, v_rn: f64, r_eff: f64, _m_eff: f64) -> f64 {
        let sqrt_r = r_eff.sqrt();
        let sqrt_dn = dn.sqrt();
        sqrt_r * sqrt_dn * (self.k_factor * dn + self.c_eta * v_rn)
    }

    fn elastic(&self, dn: f64, r_eff: f64) -> f64 {
        self.k_factor * r_eff.sqrt() * pow_1_5(dn)
    }

    fn damping(&self) -> f64 {
        self.c_eta
    }

    fn with_damping(self, c_eta: f64) -> Self {
        Self { c_eta, ..self }
    }

    fn damping_scale(&self, m_eff: f64, r_eff: f64, v: f64) -> f64 {
        // As KuwabaraKono with 3/2 A k_H = C_n eta_n sqrt(R*).
        let k_h = self.k_factor * r_eff.sqrt();
        let x0 = (m_eff * v * v / k_h).powf(0.4);
        m_eff * v / (r_eff.sqrt() * pow_1_5(x0))
    }

    fn elastic_contact_time(&self, m_eff: f64, r_eff: f64, v: f64) -> f64 {
        hertz_time(self.k_factor, m_eff, r_eff, v)
    }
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
            assert!((tsuji_beta_exact(e) - exact).abs() < 1e-5, "exact at {e}");
            assert!((tsuji_beta_paper(e) - paper).abs() < 1e-5, "paper at {e}");
        }
        // linear_dashpot_restitution: zeta = beta/2 = 0.59116 at e = 0.1, 0.21545 at 0.5.
        assert!((lsd_beta(0.1) / 2.0 - 0.59116).abs() < 1e-5);
        assert!((lsd_beta(0.5) / 2.0 - 0.21545).abs() < 1e-5);
        assert_eq!(lsd_beta(1.0), 0.0);
    }

    #[test]
    fn hertz_models_share_the_elastic_law() {
        let k_factor = 4.0 / 3.0 * 2.5e10;
        let (dn, r) = (1e-4_f64, 0.005_f64);
        let expected = k_factor * r.sqrt() * dn.powf(1.5);
        let t = TsujiTanakaIshida {
            k_factor,
            beta: 0.3,
        };
        let k = KuwabaraKono { k_factor, a: 1e-6 };
        let z = ZhengZhuYu {
            k_factor,
            c_eta: 1e3,
        };
        for f in [
            t.force(dn, 0.0, r, 1.0),
            k.force(dn, 0.0, r, 1.0),
            z.force(dn, 0.0, r, 1.0),
        ] {
            assert!((f / expected - 1.0).abs() < 1e-14);
        }
    }
}
