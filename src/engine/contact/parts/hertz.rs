//! Hertz's elastic normal law (Table 1; SPEC section 3): `f_el = k_H dn^{3/2}` with
//! `k_H = 4/3 E* sqrt(R*)`.

use crate::engine::contact::axes::{Build, Elastic, ElasticForce};
use crate::engine::contact::part::{Axis, Inputs, ModelError, Part, PartInfo};
use crate::engine::material::{effective_youngs_modulus, hertz_contact_time};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hertz {
    /// `4/3 E*`, so that `k_H = k_factor sqrt(R*)`.
    pub k_factor: f64,
}

impl Part for Hertz {
    const INFO: PartInfo = PartInfo::new(
        Axis::Elastic,
        "hertz",
        "Hertz spring f_el = 4/3 E* sqrt(R*) dn^1.5 (Table 1), from the materials' E and nu",
    );
}

impl Build for Hertz {
    fn build(inputs: &Inputs) -> Result<Self, ModelError> {
        let (a, b) = inputs.materials;
        Ok(Self {
            k_factor: 4.0 / 3.0 * effective_youngs_modulus(a, b),
        })
    }
}

impl Elastic for Hertz {
    #[inline(always)]
    fn force(&self, dn: f64, r_eff: f64) -> ElasticForce {
        let k_h = self.k_factor * r_eff.sqrt();
        let sqrt_dn = dn.sqrt();
        ElasticForce {
            force: k_h * dn * sqrt_dn,
            constant: k_h,
            tangent: 1.5 * k_h * sqrt_dn,
            secant: k_h * sqrt_dn,
        }
    }

    fn material_stiffness(&self) -> bool {
        true
    }

    /// SPEC section 6, with `E* = 3/4 k_factor`.
    fn contact_time(&self, m_eff: f64, r_eff: f64, v: f64) -> f64 {
        hertz_contact_time(m_eff, r_eff, 0.75 * self.k_factor, v)
    }

    /// `m* v^2 / 2 = 2/5 k_H dn^(5/2)`: `dn = (5 m* v^2 / (4 k_H))^(2/5)`.
    fn peak_overlap(&self, m_eff: f64, r_eff: f64, v: f64) -> f64 {
        (5.0 * m_eff * v * v / (4.0 * self.k_factor * r_eff.sqrt())).powf(0.4)
    }
}
