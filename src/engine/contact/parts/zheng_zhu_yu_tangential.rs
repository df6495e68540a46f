//! The Zheng-Zhu-Yu tangential law (Table 2, ZZYt; Zheng, Zhu & Yu 2012): the LTHt micro-slip
//! spring, and `eta_t' = C_t eta_t / (2 G d_tmax) * 1.5 mu |F_n| sqrt(1 - s/d_tmax)`.
//!
//! The paper prints the last factor under a square root, which is not dimensionally
//! consistent. Without the root, `eta_t' = (C_t eta_t / 2G) * dF/ds`: a relaxation time
//! (viscosity `eta_t` in Pa s over modulus) times the tangent stiffness of the micro-slip
//! spring, which is the Kelvin-Voigt reading that ZZYn's normal damping has too
//! (`C_n eta_n sqrt(R* dn)` is `eta_n/E*` times the Hertz tangent stiffness, up to a constant).
//! `G` is the mean shear modulus of the two materials (the paper's `G_i`, for a pair).

use crate::engine::contact::axes::{Build, History, Impact, Tangential};
use crate::engine::contact::coulomb::{micro_slip, slip_constants, slip_displacement_factor, table_two};
use crate::engine::contact::part::{
    Axis, FRICTION, Inputs, ModelError, Part, PartInfo, tangential_damping,
};
use crate::engine::contact::{Contact, Loads, NormalForce};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZhengZhuYuTangential {
    /// [`slip_displacement_factor`] of the pair's Poisson ratio.
    pub slip_factor: f64,
    /// `C_t eta_t / (2 G)` in s.
    pub relaxation_time: f64,
    /// Friction coefficient `mu`.
    pub mu: f64,
}

impl Part for ZhengZhuYuTangential {
    const INFO: PartInfo = PartInfo {
        pair_keys: &[
            FRICTION,
            tangential_damping("Pa s", "C_t eta_t: tangential viscosity times the paper's correction factor"),
        ],
        ..PartInfo::new(
            Axis::Tangential,
            "zzyt",
            "micro-slip spring of LTHt, damping (C_t eta_t / 2G) dF/ds, Coulomb limit (Table 2 ZZYt)",
        )
    };
}

impl Build for ZhengZhuYuTangential {
    fn build(inputs: &Inputs) -> Result<Self, ModelError> {
        let (a, b) = inputs.materials;
        let (nu, g) = slip_constants(a, b);
        Ok(Self {
            slip_factor: slip_displacement_factor(nu),
            relaxation_time: inputs.pair.number("tangential_damping") / (2.0 * g),
            mu: inputs.pair.number(FRICTION.name),
        })
    }
}

impl Tangential for ZhengZhuYuTangential {
    fn inert(&self) -> bool {
        self.mu == 0.0
    }

    /// The micro-slip spring at zero displacement (Mindlin's initial stiffness) and its
    /// dashpot, under the elastic force of the reference impact.
    fn stiffness(&self, at: &Impact) -> (f64, f64) {
        let f_n = at.elastic.force;
        match micro_slip(at.overlap, f_n, self.mu, 0.0, self.slip_factor) {
            Some(m) => (m.k_t, self.relaxation_time * 1.5 * self.mu * f_n / m.d_max),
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
                    let tangent_stiffness = 1.5 * self.mu * f_n * m.sqrt_1mx / m.d_max;
                    (m.k_t, self.relaxation_time * tangent_stiffness)
                }
                None => (0.0, 0.0),
            }
        })
    }
}
