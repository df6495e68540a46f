//! Finnie's erosion by impact (Finnie 1960, Wear 3: 87-103, eqs. 11-12): a rigid particle of
//! mass `m` striking a ductile surface at speed `v` and angle `alpha` to it cuts out the volume
//!
//! `V = c m v^2 / (p psi K) (sin 2 alpha - (6 / K) sin^2 alpha)`   for `tan alpha <= K / 6`,
//! `V = c m v^2 / (p psi K) (K cos^2 alpha / 6)`                   for `tan alpha >= K / 6`,
//!
//! `p` the surface's plastic flow stress, `K` the ratio of the vertical to the horizontal force
//! on the particle's cutting face (about 2), `psi` the ratio of the depth of contact to the depth
//! of cut (about 2), and `c` the fraction of particles that cut as idealised (Finnie's later
//! papers; 1 here by default). It is counted once per collision, at the step the contact begins,
//! with `v` the velocity of the particle's contact point relative to the wall and
//! `sin alpha = v_n / |v|`. At normal incidence it is zero: Finnie's model is of ductile cutting.

use crate::engine::contact::part::{Key, ModelError, Range, Values};
use crate::features::wear::{WearContact, WearInfo, WearPart, required};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finnie {
    /// `c / (p psi K)`, 1/Pa.
    pub scale: f64,
    /// `K`.
    pub k: f64,
}

pub const FLOW_STRESS: Key = Key {
    example: "1e9",
    ..Key::derived(
        "flow_stress",
        "required with wear on the pair's wall",
        Range::Positive,
        "Pa",
        "plastic flow stress p of the worn wall in Finnie's V = c m v^2 f(alpha) / (p psi K)",
    )
};

pub const FORCE_RATIO: Key = Key::optional(
    "finnie_force_ratio",
    2.0,
    Range::Positive,
    "-",
    "Finnie's K: vertical over horizontal force on the cutting face",
);

pub const DEPTH_RATIO: Key = Key::optional(
    "finnie_depth_ratio",
    2.0,
    Range::Positive,
    "-",
    "Finnie's psi: depth of contact over depth of cut",
);

pub const CUTTING_FRACTION: Key = Key::optional(
    "cutting_fraction",
    1.0,
    Range::UnitInterval,
    "-",
    "fraction c of the impacts that cut as Finnie's model idealises",
);

impl WearPart for Finnie {
    const INFO: WearInfo = WearInfo {
        name: "finnie",
        summary: "Finnie impact erosion V = c m v^2 f(alpha) / (p psi K) at first contact",
        column: "wear_volume_finnie",
        pair_keys: &[FLOW_STRESS, FORCE_RATIO, DEPTH_RATIO, CUTTING_FRACTION],
    };

    fn build(pair: &Values) -> Result<Self, ModelError> {
        let p = required(pair, &FLOW_STRESS, "finnie")?;
        let (k, psi) = (
            pair.number(FORCE_RATIO.name),
            pair.number(DEPTH_RATIO.name),
        );
        let c = pair.number(CUTTING_FRACTION.name);
        Ok(Self {
            scale: c / (p * psi * k),
            k,
        })
    }

    fn volume(&self, c: &WearContact) -> f64 {
        let v_n = c.velocity.dot(c.normal);
        if !c.began || v_n <= 0.0 {
            return 0.0;
        }
        let v2 = c.velocity.length_squared();
        self.scale * c.mass * v2 * self.angle_factor(v_n / v2.sqrt())
    }
}

impl Finnie {
    /// `f(alpha)` for `sin alpha = s`: `sin 2a - (6/K) sin^2 a` up to `tan a = K/6`, then
    /// `K cos^2 a / 6` (the two meet there).
    pub fn angle_factor(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, 1.0);
        let cos = (1.0 - s * s).sqrt();
        if 6.0 * s <= self.k * cos {
            2.0 * s * cos - 6.0 / self.k * s * s
        } else {
            self.k * cos * cos / 6.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_angle_factor_is_finnies_and_continuous() {
        let f = Finnie { scale: 1.0, k: 2.0 };
        // K = 2: f = sin 2a - 3 sin^2 a up to tan a = 1/3, cos^2 a / 3 beyond.
        for deg in [5.0f64, 10.0, 15.0, 18.0, 25.0, 45.0, 80.0, 90.0] {
            let a = deg.to_radians();
            let expected = if a.tan() <= 1.0 / 3.0 {
                (2.0 * a).sin() - 3.0 * a.sin().powi(2)
            } else {
                a.cos().powi(2) / 3.0
            };
            assert!((f.angle_factor(a.sin()) - expected).abs() < 1e-15, "{deg} deg");
        }
        // Both branches give 0.3 at tan a = 1/3 (sin 2a = 0.6, sin^2 a = 0.1, cos^2 a = 0.9).
        let s = (0.1f64).sqrt();
        assert!((f.angle_factor(s) - 0.3).abs() < 1e-15);
        // The maximum of the first branch: d/da = 2 cos 2a - 3 sin 2a = 0, tan 2a = 2/3.
        let a_max = 0.5 * (2.0f64 / 3.0).atan();
        let peak = f.angle_factor(a_max.sin());
        for deg in 1..90 {
            assert!(f.angle_factor((deg as f64).to_radians().sin()) <= peak + 1e-15);
        }
    }
}
