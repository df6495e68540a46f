//! Archard sliding wear (Archard 1953, J. Appl. Phys. 24: 981-988): the volume a surface
//! loses sliding a distance `ds` under a normal load `F_n` is `dV = k F_n ds / H`, with `k`
//! the dimensionless wear coefficient and `H` the hardness of the worn surface. Per contact
//! and step, `ds` is the slip of the particle's contact point over the wall: `|v_t| dt` less
//! what the tangential spring took up elastically, so that a sticking contact whose undamped
//! spring keeps oscillating wears nothing (with `|v_t| dt` it wore without end).

use crate::engine::contact::part::{Key, ModelError, Range, Values};
use crate::features::wear::{WearContact, WearInfo, WearPart, required};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Archard {
    /// `k / H`, 1/Pa.
    pub k_over_h: f64,
}

pub const COEFFICIENT: Key = Key {
    example: "1e-4",
    ..Key::derived(
        "archard_coefficient",
        "required with wear on the pair's wall",
        Range::NonNegative,
        "-",
        "Archard's dimensionless wear coefficient k of dV = k F_n ds / H",
    )
};

pub const HARDNESS: Key = Key {
    example: "2e9",
    ..Key::derived(
        "hardness",
        "required with wear on the pair's wall",
        Range::Positive,
        "Pa",
        "hardness H of the worn wall (Vickers, in Pa) in dV = k F_n ds / H",
    )
};

impl WearPart for Archard {
    const INFO: WearInfo = WearInfo {
        name: "archard",
        summary: "Archard sliding wear dV = k F_n ds / H over the slip ds",
        column: "wear_volume_archard",
        pair_keys: &[COEFFICIENT, HARDNESS],
    };

    fn build(pair: &Values) -> Result<Self, ModelError> {
        let k = required(pair, &COEFFICIENT, "archard")?;
        let h = required(pair, &HARDNESS, "archard")?;
        Ok(Self { k_over_h: k / h })
    }

    fn volume(&self, c: &WearContact) -> f64 {
        self.k_over_h * c.normal_force.max(0.0) * c.slip.length()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec3;

    #[test]
    fn the_volume_is_k_f_ds_over_h_and_needs_compression_and_slip() {
        let a = Archard { k_over_h: 1e-4 / 2e9 };
        let c = WearContact {
            normal_force: 3.0,
            normal: Vec3::NEG_Z,
            // Moving at 0.7 m/s: only the slip wears.
            velocity: Vec3::new(0.4, 0.0, 0.7),
            slip: Vec3::new(3e-6, 4e-6, 0.0),
            began: false,
            mass: 1.0,
            dt: 1e-5,
        };
        let expected = 1e-4 * 3.0 * 5e-6 / 2e9;
        assert!((a.volume(&c) - expected).abs() <= 1e-15 * expected);
        let pulling = WearContact {
            normal_force: -1.0,
            ..c
        };
        assert_eq!(a.volume(&pulling), 0.0);
    }
}
