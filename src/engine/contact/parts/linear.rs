//! The linear spring of LSD (Table 1, Cundall & Strack): `f_el = k_n dn`, with `k_n` given in
//! the case file.

use crate::engine::contact::axes::{Build, Elastic, ElasticForce};
use crate::engine::contact::part::{Axis, Inputs, Key, ModelError, Part, PartInfo, Range};
use crate::engine::material::linear_contact_time;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearSpring {
    /// `k_n` in N/m.
    pub k_n: f64,
}

/// `[model] normal_stiffness`.
pub const NORMAL_STIFFNESS: Key = Key::required(
    "normal_stiffness",
    Range::Positive,
    "N/m",
    "spring stiffness k_n of the linear normal law",
    "1.0e5",
);

impl Part for LinearSpring {
    const INFO: PartInfo = PartInfo {
        model_keys: &[NORMAL_STIFFNESS],
        ..PartInfo::new(
            Axis::Elastic,
            "linear",
            "linear spring f_el = k_n dn (Table 1, LSD), k_n from the case file",
        )
    };
}

impl Build for LinearSpring {
    fn build(inputs: &Inputs) -> Result<Self, ModelError> {
        Ok(Self {
            k_n: inputs.model.number(NORMAL_STIFFNESS.name),
        })
    }
}

impl Elastic for LinearSpring {
    #[inline(always)]
    fn force(&self, dn: f64, _r_eff: f64) -> ElasticForce {
        ElasticForce {
            force: self.k_n * dn,
            constant: self.k_n,
            tangent: self.k_n,
            secant: self.k_n,
        }
    }

    fn material_stiffness(&self) -> bool {
        false
    }

    fn contact_time(&self, m_eff: f64, _r_eff: f64, _v: f64) -> f64 {
        linear_contact_time(m_eff, self.k_n)
    }

    /// `m* v^2 / 2 = k_n dn^2 / 2`.
    fn peak_overlap(&self, m_eff: f64, _r_eff: f64, v: f64) -> f64 {
        v * (m_eff / self.k_n).sqrt()
    }
}
