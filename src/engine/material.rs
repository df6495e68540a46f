//! Materials, per-pair property tables and the effective values of SPEC section 2.
//!
//! Everything here is computed once per scene; the force kernel only reads the tables.

use std::f64::consts::PI;

/// A bulk material. Walls may use a rigid material (`E -> inf`), particles may not.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Young's modulus `E` in Pa; `None` for a rigid material.
    pub youngs_modulus: Option<f64>,
    /// Poisson's ratio `nu`.
    pub poisson: f64,
    /// Density `rho` in kg/m^3 (walls do not need one).
    pub density: Option<f64>,
}

impl Material {
    /// Shear modulus `G = E / (2 (1 + nu))`, infinite when rigid.
    pub fn shear_modulus(&self) -> f64 {
        match self.youngs_modulus {
            Some(e) => e / (2.0 * (1.0 + self.poisson)),
            None => f64::INFINITY,
        }
    }

    /// This body's term `(1 - nu^2) / E` of `1/E*` (zero when rigid).
    fn compliance_normal(&self) -> f64 {
        self.youngs_modulus
            .map_or(0.0, |e| (1.0 - self.poisson * self.poisson) / e)
    }

    /// This body's term `2 (2 - nu)(1 + nu) / E` of `1/G*` (zero when rigid).
    fn compliance_shear(&self) -> f64 {
        self.youngs_modulus.map_or(0.0, |e| {
            2.0 * (2.0 - self.poisson) * (1.0 + self.poisson) / e
        })
    }
}

/// SPEC section 2: `1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j`.
pub fn effective_youngs_modulus(a: &Material, b: &Material) -> f64 {
    1.0 / (a.compliance_normal() + b.compliance_normal())
}

/// SPEC section 2: `1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j`.
pub fn effective_shear_modulus(a: &Material, b: &Material) -> f64 {
    1.0 / (a.compliance_shear() + b.compliance_shear())
}

/// SPEC section 2: `R* = (1/R_i + 1/R_j)^-1` (a wall is `R_j -> inf`, so `R* = R_i`).
#[inline(always)]
pub fn effective_radius(ri: f64, rj: f64) -> f64 {
    ri * rj / (ri + rj)
}

/// SPEC section 2: `m* = (1/m_i + 1/m_j)^-1`.
#[inline(always)]
pub fn effective_mass(mi: f64, mj: f64) -> f64 {
    mi * mj / (mi + mj)
}

/// Volume of a sphere, `4/3 pi R^3`.
pub fn sphere_volume(radius: f64) -> f64 {
    4.0 / 3.0 * PI * radius.powi(3)
}

/// Mass of a sphere, `m = rho 4/3 pi R^3` (SPEC section 1).
pub fn sphere_mass(density: f64, radius: f64) -> f64 {
    density * 4.0 / 3.0 * PI * radius.powi(3)
}

/// Moment of inertia of a solid sphere, `I = 2/5 m R^2` (SPEC section 1).
pub fn sphere_inertia(mass: f64, radius: f64) -> f64 {
    0.4 * mass * radius * radius
}

/// SPEC section 6: Rayleigh time step `t_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766)`.
pub fn rayleigh_time(radius: f64, material: &Material) -> f64 {
    let rho = material.density.unwrap_or(f64::NAN);
    PI * radius * (rho / material.shear_modulus()).sqrt() / (0.1631 * material.poisson + 0.8766)
}

/// Coefficient of the Hertz contact time, `2 (2/5) B(2/5, 1/2) / (15/16)^(2/5)`
/// (`../shared/reference/chung_ooi.toml`, `hertz_tc_coefficient`).
pub const HERTZ_CONTACT_TIME_COEFFICIENT: f64 = 2.868266;

/// SPEC section 6: duration of an elastic Hertz impact at approach speed `v`,
/// `t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5)`.
pub fn hertz_contact_time(m_eff: f64, r_eff: f64, e_eff: f64, v: f64) -> f64 {
    HERTZ_CONTACT_TIME_COEFFICIENT * (m_eff * m_eff / (r_eff * e_eff * e_eff * v)).powf(0.2)
}

/// Duration of an undamped linear spring contact, `pi sqrt(m*/k)`.
pub fn linear_contact_time(m_eff: f64, k: f64) -> f64 {
    PI * (m_eff / k).sqrt()
}

/// A symmetric `n x m` table indexed by material ids (particle materials x all materials).
#[derive(Clone, Debug, PartialEq)]
pub struct PairTable<T> {
    n: usize,
    entries: Vec<T>,
}

impl<T: Clone> PairTable<T> {
    /// A table of `n x n` entries filled with `fill`.
    pub fn new(n: usize, fill: T) -> Self {
        Self {
            n,
            entries: vec![fill; n * n],
        }
    }

    /// Sets the entry of `(a, b)` and `(b, a)`.
    pub fn set(&mut self, a: usize, b: usize, value: T) {
        self.entries[a * self.n + b] = value.clone();
        self.entries[b * self.n + a] = value;
    }

    /// The entry of `(a, b)`.
    #[inline(always)]
    pub fn get(&self, a: usize, b: usize) -> &T {
        &self.entries[a * self.n + b]
    }

    /// Number of materials.
    pub fn size(&self) -> usize {
        self.n
    }

    /// Builds a table of the same shape by mapping each entry with its indices.
    pub fn map<U: Clone>(&self, mut f: impl FnMut(usize, usize, &T) -> U) -> PairTable<U> {
        let mut entries = Vec::with_capacity(self.entries.len());
        for a in 0..self.n {
            for b in 0..self.n {
                entries.push(f(a, b, &self.entries[a * self.n + b]));
            }
        }
        PairTable { n: self.n, entries }
    }

    /// Like [`PairTable::map`], stopping at the first error.
    pub fn try_map<U: Clone, E>(
        &self,
        mut f: impl FnMut(usize, usize, &T) -> Result<U, E>,
    ) -> Result<PairTable<U>, E> {
        let mut entries = Vec::with_capacity(self.entries.len());
        for a in 0..self.n {
            for b in 0..self.n {
                entries.push(f(a, b, &self.entries[a * self.n + b])?);
            }
        }
        Ok(PairTable { n: self.n, entries })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn glass() -> Material {
        // Chung & Ooi test 1 glass (../shared/reference/chung_ooi.toml)
        Material {
            name: "glass".into(),
            youngs_modulus: Some(4.8e10),
            poisson: 0.2,
            density: Some(2800.0),
        }
    }

    #[test]
    fn chung_ooi_effective_values() {
        // reference: chung_ooi_t1_glass expected E_star = 2.5e10, mass = 0.0117286,
        // rayleigh_dt = 1.29284e-5, contact_time = 4.03395e-5 at 20 m/s relative speed.
        let g = glass();
        let e_star = effective_youngs_modulus(&g, &g);
        assert!((e_star / 2.5e10 - 1.0).abs() < 1e-12);
        let m = sphere_mass(2800.0, 0.01);
        assert!((m / 0.0117286 - 1.0).abs() < 1e-5);
        assert!((rayleigh_time(0.01, &g) / 1.29284e-5 - 1.0).abs() < 1e-5);
        let tc = hertz_contact_time(m / 2.0, 0.005, e_star, 20.0);
        assert!((tc / 4.03395e-5 - 1.0).abs() < 1e-5);
    }

    #[test]
    fn rigid_wall_limits() {
        // reference README: a rigid plane has E* = E/(1-nu^2), G* = G/(2-nu).
        let g = glass();
        let rigid = Material {
            name: "rigid".into(),
            youngs_modulus: None,
            poisson: 0.3,
            density: None,
        };
        let e_star = effective_youngs_modulus(&g, &rigid);
        assert!((e_star - 4.8e10 / (1.0 - 0.04)).abs() < 1e-3);
        let g_star = effective_shear_modulus(&g, &rigid);
        assert!((g_star - g.shear_modulus() / (2.0 - 0.2)).abs() < 1e-3);
    }
}
