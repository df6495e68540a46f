//! Time integrators (Eqs. 14-15, SPEC section 6), translational and rotational.
//!
//! Accelerations are `a = F/m + g` and `alpha = T/I` (spheres: isotropic inertia, so Euler's
//! equation needs no gyroscopic term). Orientation is not integrated: no scene needs it yet.
//! Each particle is updated on its own, so running on several threads changes nothing.

use crate::Vec3;
use crate::particles::Particles;
use rayon::prelude::*;

/// The time-stepping scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Eqs. 14-15, the paper's: `x += v dt; v += a dt` with the old `v`. First order; adds
    /// energy to an undamped contact.
    ForwardEuler,
    /// `v += a dt; x += v dt`. First order, symplectic.
    SymplecticEuler,
    /// Kick-drift-kick velocity Verlet. Second order for conservative forces; velocity
    /// dependent forces see the half-step velocity, which is the velocity that moved the
    /// positions, so the tangential history increment `v_t dt` is consistent with them.
    VelocityVerlet,
}

impl Integrator {
    /// Whether forces are evaluated after the drift (so they are current at the end of a step).
    pub fn evaluates_after_drift(self) -> bool {
        matches!(self, Integrator::VelocityVerlet)
    }
}

/// Particles per parallel work unit.
const CHUNK: usize = 1024;

/// Applies `f(x, v, force, inv_mass)` to every particle's translation.
fn each_translation(
    p: &mut Particles,
    parallel: bool,
    f: impl Fn(&mut Vec3, &mut Vec3, Vec3, f64) + Sync,
) {
    let (x, v, force, inv_m) = (&mut p.position, &mut p.velocity, &p.force, &p.inv_mass);
    if parallel {
        x.par_chunks_mut(CHUNK)
            .zip(v.par_chunks_mut(CHUNK))
            .zip(force.par_chunks(CHUNK).zip(inv_m.par_chunks(CHUNK)))
            .for_each(|((x, v), (force, inv_m))| {
                for k in 0..x.len() {
                    f(&mut x[k], &mut v[k], force[k], inv_m[k]);
                }
            });
    } else {
        for i in 0..x.len() {
            f(&mut x[i], &mut v[i], force[i], inv_m[i]);
        }
    }
}

fn angular_kick(p: &mut Particles, dt: f64, parallel: bool) {
    let (w, torque, inv_i) = (&mut p.angular_velocity, &p.torque, &p.inv_inertia);
    let kick = |w: &mut [Vec3], torque: &[Vec3], inv_i: &[f64]| {
        for k in 0..w.len() {
            w[k] += torque[k] * (inv_i[k] * dt);
        }
    };
    if parallel {
        w.par_chunks_mut(CHUNK)
            .zip(torque.par_chunks(CHUNK).zip(inv_i.par_chunks(CHUNK)))
            .for_each(|(w, (t, i))| kick(w, t, i));
    } else {
        kick(w, torque, inv_i);
    }
}

/// Eqs. 14-15: `x += v dt`, then `v += a dt` (and `w += alpha dt`).
pub fn forward_euler(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool, parallel: bool) {
    each_translation(p, parallel, |x, v, f, inv_m| {
        *x += *v * dt;
        *v += (f * inv_m + gravity) * dt;
    });
    if rotation {
        angular_kick(p, dt, parallel);
    }
}

/// `v += a dt`, then `x += v dt` (and `w += alpha dt`).
pub fn symplectic_euler(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool, parallel: bool) {
    each_translation(p, parallel, |x, v, f, inv_m| {
        *v += (f * inv_m + gravity) * dt;
        *x += *v * dt;
    });
    if rotation {
        angular_kick(p, dt, parallel);
    }
}

/// Velocity Verlet half kick: `v += a dt/2` (and `w += alpha dt/2`).
pub fn half_kick(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool, parallel: bool) {
    let h = 0.5 * dt;
    each_translation(p, parallel, |_, v, f, inv_m| {
        *v += (f * inv_m + gravity) * h;
    });
    if rotation {
        angular_kick(p, h, parallel);
    }
}

/// Velocity Verlet drift: `x += v dt`.
pub fn drift(p: &mut Particles, dt: f64, parallel: bool) {
    each_translation(p, parallel, |x, v, _, _| {
        *x += *v * dt;
    });
}
