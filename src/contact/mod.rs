//! Contact mechanics: one generic force law (Eqs. 3-8) composed at compile time from a normal
//! model, a tangential model and a history correction.
//!
//! The composition is the LIGGGHTS `model ... tangential ... ` idea done with Rust generics:
//! [`contact_force`] is monomorphised for each `(N, T, H)` combination a scene can choose, so the
//! hot loop never branches on the model.

pub mod calibrate;
pub mod history;
pub mod kernel;
pub mod normal;
pub mod select;
pub mod tangential;

use crate::Vec3;
use history::HistoryModel;
use normal::NormalModel;
use tangential::{TangentialInput, TangentialModel};

/// The force laws of one material pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairModel<N, T> {
    pub normal: N,
    pub tangential: T,
    /// Sliding friction coefficient `mu` (Eq. 6).
    pub friction: f64,
}

/// Kinematics of one contact, as seen from body `i` (SPEC section 2).
#[derive(Clone, Copy, Debug)]
pub struct ContactKinematics {
    /// Unit normal from `i` towards `j` (or towards the wall).
    pub normal: Vec3,
    /// Overlap `dn > 0`.
    pub overlap: f64,
    /// Velocity of `i` relative to `j` at the contact point.
    pub relative_velocity: Vec3,
    pub r_eff: f64,
    pub m_eff: f64,
}

/// Forces acting on body `i` of a contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce {
    /// Total force on `i`, `F_n + F_t`; body `j` receives the opposite.
    pub force: Vec3,
    /// Tangential part `F_t` alone; the torques are `a_i n x F_t` on `i` and `a_j n x F_t` on
    /// `j` (SPEC section 4).
    pub tangential: Vec3,
    /// Normal force modulus `|F_n|` after clipping.
    pub normal_magnitude: f64,
}

/// The contact force on `i` for one step, updating the contact's tangential history.
///
/// - Eqs. 3-4: `F_n = -(f_el + f_diss) n`, clipped at zero when `clip_tensile`.
/// - Eq. 5: trial force `F_t0 = -k_t d_t - eta_t v_t` with `d_t` from the history model
///   (Eqs. 11-13).
/// - Eqs. 6-7: `F_t = F_t0` if `|F_t0| <= mu |F_n|`, else `mu |F_n| F_t0/|F_t0|`.
/// - Eq. 8 (Maw/Tsuji): when sliding, the spring is reset to carry the Coulomb force,
///   `d_t = -(F_t + eta_t v_t)/k_t`.
#[inline(always)]
pub fn contact_force<N: NormalModel, T: TangentialModel, H: HistoryModel>(
    pair: &PairModel<N, T>,
    c: &ContactKinematics,
    history: &mut H::State,
    dt: f64,
    clip_tensile: bool,
) -> ContactForce {
    let n = c.normal;
    let v_rn = c.relative_velocity.dot(n);
    let mut f_n = pair.normal.force(c.overlap, v_rn, c.r_eff, c.m_eff);
    if clip_tensile && f_n < 0.0 {
        f_n = 0.0;
    }
    let normal_force = -f_n * n;
    let f_n_abs = f_n.abs();
    if !T::ENABLED {
        return ContactForce {
            force: normal_force,
            tangential: Vec3::ZERO,
            normal_magnitude: f_n_abs,
        };
    }
    let v_t = c.relative_velocity - v_rn * n;
    let d_t = H::advance(history, n, v_t, dt);
    let (k_t, eta_t) = pair.tangential.coefficients(&TangentialInput {
        dn: c.overlap,
        f_n: f_n_abs,
        mu: pair.friction,
        r_eff: c.r_eff,
        m_eff: c.m_eff,
        displacement: d_t.length(),
    });
    let trial = -k_t * d_t - eta_t * v_t;
    let coulomb = pair.friction * f_n_abs;
    let trial_sq = trial.length_squared();
    let tangential = if trial_sq > coulomb * coulomb {
        let limited = trial * (coulomb / trial_sq.sqrt());
        let carried = if k_t > 0.0 {
            -(limited + eta_t * v_t) / k_t
        } else {
            Vec3::ZERO
        };
        H::store(history, carried);
        limited
    } else {
        H::store(history, d_t);
        trial
    };
    ContactForce {
        force: normal_force + tangential,
        tangential,
        normal_magnitude: f_n_abs,
    }
}

#[cfg(test)]
mod tests {
    use super::history::{NoHistory, VectorCorrection};
    use super::normal::LinearSpringDashpot;
    use super::tangential::{Frictionless, LinearTangential};
    use super::*;

    fn kin(overlap: f64, v: Vec3) -> ContactKinematics {
        ContactKinematics {
            normal: Vec3::X,
            overlap,
            relative_velocity: v,
            r_eff: 0.005,
            m_eff: 0.01,
        }
    }

    #[test]
    fn normal_force_pushes_i_away_from_j_and_clips() {
        let pair = PairModel {
            normal: LinearSpringDashpot {
                k_n: 1e5,
                beta: 0.5,
            },
            tangential: Frictionless,
            friction: 0.0,
        };
        let f =
            contact_force::<_, _, NoHistory>(&pair, &kin(1e-4, Vec3::ZERO), &mut (), 1e-6, true);
        assert_eq!(f.force, Vec3::new(-10.0, 0.0, 0.0));
        // Fast separation: the dashpot exceeds the spring, so the clipped force is zero.
        let f = contact_force::<_, _, NoHistory>(
            &pair,
            &kin(1e-4, Vec3::new(-100.0, 0.0, 0.0)),
            &mut (),
            1e-6,
            true,
        );
        assert_eq!(f.force, Vec3::ZERO);
        let f = contact_force::<_, _, NoHistory>(
            &pair,
            &kin(1e-4, Vec3::new(-100.0, 0.0, 0.0)),
            &mut (),
            1e-6,
            false,
        );
        assert!(f.force.x > 0.0, "unclipped force is attractive");
    }

    #[test]
    fn sliding_spring_carries_exactly_the_coulomb_force() {
        // Eq. 8: after a sliding step, -k_t d_t - eta_t v_t equals the limited force.
        let pair = PairModel {
            normal: LinearSpringDashpot {
                k_n: 1e5,
                beta: 0.0,
            },
            tangential: LinearTangential {
                k_t: 2e4,
                eta_t: 0.3,
            },
            friction: 0.3,
        };
        let mut d = Vec3::ZERO;
        let v = Vec3::new(0.0, 2.0, 1.0);
        for _ in 0..200 {
            let f =
                contact_force::<_, _, VectorCorrection>(&pair, &kin(1e-4, v), &mut d, 1e-5, true);
            assert!(f.tangential.length() <= 0.3 * 10.0 * (1.0 + 1e-12));
        }
        let f = contact_force::<_, _, VectorCorrection>(
            &pair,
            &kin(1e-4, Vec3::ZERO),
            &mut d,
            0.0,
            true,
        );
        let spring = -2e4 * d;
        assert!((spring - f.tangential).length() < 1e-9);
        // The spring alone carries mu |F_n| - eta_t |v| (the dashpot took the rest while sliding).
        let expected = 3.0 - 0.3 * v.length();
        assert!((f.tangential.length() - expected).abs() < 1e-9);
    }
}
