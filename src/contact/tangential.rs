//! Tangential force models of the paper's Table 2 (Eq. 5, SPEC section 4).
//!
//! A model gives the elastic coefficient `k_t` and the dissipative coefficient `eta_t` of the
//! trial force `F_t0 = -k_t d_t - eta_t v_t`; the Coulomb limit and the Maw/Tsuji rescaling
//! (Eqs. 6-8) are common to all and live in [`crate::contact::contact_force`].

/// What a tangential model may depend on, for one contact and one step.
#[derive(Clone, Copy, Debug)]
pub struct TangentialInput {
    /// Normal overlap `dn > 0`.
    pub dn: f64,
    /// Normal force modulus `|F_n|` (after clipping).
    pub f_n: f64,
    /// Friction coefficient `mu` of the pair.
    pub mu: f64,
    pub r_eff: f64,
    pub m_eff: f64,
    /// `|d_t|`, the modulus of the tangential displacement after this step's history update.
    pub displacement: f64,
}

/// A tangential contact law.
pub trait TangentialModel: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// Name used in case files and reports.
    const NAME: &'static str;
    /// `false` only for [`Frictionless`]: the kernel then compiles out every tangential
    /// computation, the torques, and the rotational integration.
    const ENABLED: bool = true;

    /// `(k_t, eta_t)` of Eq. 5 for this contact state.
    fn coefficients(&self, c: &TangentialInput) -> (f64, f64);
}

/// No tangential force at all: a scene in which every friction coefficient is zero.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Frictionless;

impl TangentialModel for Frictionless {
    const NAME: &'static str = "frictionless";
    const ENABLED: bool = false;

    fn coefficients(&self, _c: &TangentialInput) -> (f64, f64) {
        (0.0, 0.0)
    }
}

/// Table 2, LSD: constant `k_t` (N/m) and constant `eta_t` (kg/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearTangential {
    pub k_t: f64,
    pub eta_t: f64,
}

impl TangentialModel for LinearTangential {
    const NAME: &'static str = "lsd";

    #[inline(always)]
    fn coefficients(&self, _c: &TangentialInput) -> (f64, f64) {
        (self.k_t, self.eta_t)
    }
}

/// Table 2, DDt (Di Renzo & Di Maio 2004): `k_t = 16/3 G* sqrt(R* dn)`, constant `eta_t`
/// (kg/s; the paper uses 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiRenzoDiMaio {
    /// `16/3 G*`.
    pub g_factor: f64,
    pub eta_t: f64,
}

impl TangentialModel for DiRenzoDiMaio {
    const NAME: &'static str = "ddt";

    #[inline(always)]
    fn coefficients(&self, c: &TangentialInput) -> (f64, f64) {
        (self.g_factor * (c.r_eff * c.dn).sqrt(), self.eta_t)
    }
}

/// `d_tmax = mu dn (2 - nu) / (2 (1 - nu))` (Mindlin & Deresiewicz; `d_r,max` in Table 2) is
/// `mu dn` times this factor.
pub fn slip_displacement_factor(nu: f64) -> f64 {
    (2.0 - nu) / (2.0 * (1.0 - nu))
}

/// The micro-slip spring shared by LTHt and ZZYt, for `x = s/d_tmax` in `[0, 1]`:
/// `[1 - (1 - x)^{3/2}] / x`, written as `(3 - 3x + x^2) / (1 + (1 - x)^{3/2})` so that it is
/// exact at `x -> 0` (limit 3/2) without cancellation.
#[inline(always)]
fn micro_slip_secant(x: f64, sqrt_1mx: f64) -> f64 {
    (3.0 - 3.0 * x + x * x) / (1.0 + (1.0 - x) * sqrt_1mx)
}

/// `(k_t, sqrt(1 - s/d_tmax), d_tmax)` of the micro-slip models, or `None` when there is no
/// slip range (`mu dn = 0`).
#[inline(always)]
fn micro_slip(c: &TangentialInput, factor: f64) -> Option<(f64, f64, f64)> {
    let d_max = c.mu * c.dn * factor;
    if d_max <= 0.0 {
        return None;
    }
    let x = (c.displacement / d_max).min(1.0);
    let sqrt_1mx = (1.0 - x).sqrt();
    // Table 2: k_t = mu |F_n| [1 - (1 - s/d_tmax)^{3/2}] / s, s = min(|d_t|, d_tmax).
    let k_t = c.mu * c.f_n * micro_slip_secant(x, sqrt_1mx) / d_max;
    Some((k_t, sqrt_1mx, d_max))
}

/// Table 2, LTHt (Langston, Tuzun & Heyes 1994/95):
/// `k_t = mu |F_n| [1 - (1 - s/d_tmax)^{3/2}] / s`,
/// `eta_t' = eta_t (6 m* mu |F_n| sqrt(1 - s/d_tmax) / d_tmax)^{1/2}` with `eta_t`
/// dimensionless.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LangstonTuzunHeyes {
    /// [`slip_displacement_factor`] of the pair's Poisson ratio.
    pub slip_factor: f64,
    /// Dimensionless damping `eta_t`.
    pub eta_t: f64,
}

impl TangentialModel for LangstonTuzunHeyes {
    const NAME: &'static str = "ltht";

    #[inline(always)]
    fn coefficients(&self, c: &TangentialInput) -> (f64, f64) {
        match micro_slip(c, self.slip_factor) {
            Some((k_t, sqrt_1mx, d_max)) => {
                let eta = self.eta_t * (6.0 * c.m_eff * c.mu * c.f_n * sqrt_1mx / d_max).sqrt();
                (k_t, eta)
            }
            None => (0.0, 0.0),
        }
    }
}

/// Table 2, ZZYt (Zheng, Zhu & Yu 2012): the LTHt spring, and
/// `eta_t' = C_t eta_t / (2 G d_tmax) * 1.5 mu |F_n| sqrt(1 - s/d_tmax)`.
///
/// The paper prints the last factor under a square root, which is not dimensionally
/// consistent. Without the root, `eta_t' = (C_t eta_t / 2G) * dF/ds`: a relaxation time
/// (viscosity `eta_t` in Pa s over modulus) times the tangent stiffness of the micro-slip
/// spring, which is the Kelvin-Voigt reading that ZZYn's normal damping has too
/// (`C_n eta_n sqrt(R* dn)` is `eta_n/E*` times the Hertz tangent stiffness, up to a constant).
/// `G` is the mean shear modulus of the two materials (the paper's `G_i`, for a pair).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZhengZhuYuTangential {
    /// [`slip_displacement_factor`] of the pair's Poisson ratio.
    pub slip_factor: f64,
    /// `C_t eta_t / (2 G)` in s.
    pub relaxation_time: f64,
}

impl TangentialModel for ZhengZhuYuTangential {
    const NAME: &'static str = "zzyt";

    #[inline(always)]
    fn coefficients(&self, c: &TangentialInput) -> (f64, f64) {
        match micro_slip(c, self.slip_factor) {
            Some((k_t, sqrt_1mx, d_max)) => {
                let tangent_stiffness = 1.5 * c.mu * c.f_n * sqrt_1mx / d_max;
                (k_t, self.relaxation_time * tangent_stiffness)
            }
            None => (0.0, 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(displacement: f64) -> TangentialInput {
        TangentialInput {
            dn: 1e-4,
            f_n: 100.0,
            mu: 0.3,
            r_eff: 0.005,
            m_eff: 0.01,
            displacement,
        }
    }

    #[test]
    fn micro_slip_force_reaches_coulomb_at_d_tmax() {
        // Table 2: the elastic force k_t s = mu f_n [1 - (1 - s/d_max)^1.5] equals the
        // Coulomb force at s = d_max and has slope 1.5 mu f_n / d_max at s = 0.
        let m = LangstonTuzunHeyes {
            slip_factor: slip_displacement_factor(0.25),
            eta_t: 0.0,
        };
        let c = input(0.0);
        let d_max = c.mu * c.dn * m.slip_factor;
        let (k0, _) = m.coefficients(&c);
        assert!((k0 - 1.5 * c.mu * c.f_n / d_max).abs() < 1e-9 * k0);
        let (k1, _) = m.coefficients(&input(d_max));
        assert!((k1 * d_max - c.mu * c.f_n).abs() < 1e-9 * c.f_n);
        for s in [0.1, 0.5, 0.9] {
            let (k, _) = m.coefficients(&input(s * d_max));
            let exact = c.mu * c.f_n * (1.0 - (1.0 - s).powf(1.5));
            assert!((k * s * d_max - exact).abs() < 1e-12 * c.f_n);
        }
    }
}
