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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::ParticleInit;

    /// `n` spheres of assorted sizes with assorted states and loads.
    fn particles(n: usize) -> Particles {
        let mut p = Particles::default();
        for i in 0..n {
            let s = i as f64;
            p.push(
                &ParticleInit {
                    position: Vec3::new(s.sin(), s.cos(), 0.01 * s),
                    velocity: Vec3::new((2.0 * s).cos(), 0.3, -(0.5 * s).sin()),
                    angular_velocity: Vec3::new(0.0, s.sqrt(), 1.0),
                    radius: 0.001 * (1.0 + (i % 7) as f64),
                    material: 0,
                    tag: 0,
                },
                2500.0,
            );
            p.force[i] = Vec3::new(s.cos(), -s.sin(), 0.1);
            p.torque[i] = Vec3::new(1e-6 * s, 0.0, -1e-6);
        }
        p
    }

    /// The parallel passes (chunks of `CHUNK` on rayon's threads) give the same bits as the
    /// serial ones, a short last chunk included.
    #[test]
    fn threads_change_no_bit() {
        let g = Vec3::new(0.0, -9.81, 0.0);
        type Step = fn(&mut Particles, Vec3, f64, bool, bool);
        let drift_only: Step = |p, _, dt, _, parallel| drift(p, dt, parallel);
        let steps: [Step; 4] = [forward_euler, symplectic_euler, half_kick, drift_only];
        for step in steps {
            let (mut serial, mut parallel) = (particles(5 * CHUNK + 17), particles(5 * CHUNK + 17));
            step(&mut serial, g, 1e-5, true, false);
            step(&mut parallel, g, 1e-5, true, true);
            assert_eq!(serial.position, parallel.position);
            assert_eq!(serial.velocity, parallel.velocity);
            assert_eq!(serial.angular_velocity, parallel.angular_velocity);
        }
    }
}
