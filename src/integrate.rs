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

/// One particle's state as a sweep sees it.
struct Body<'a> {
    x: &'a mut Vec3,
    v: &'a mut Vec3,
    w: &'a mut Vec3,
    force: &'a mut Vec3,
    torque: &'a mut Vec3,
    inv_m: f64,
    inv_i: f64,
}

/// Applies `f` to every particle in one pass over the storage (each particle on its own, so
/// the result does not depend on `parallel`). One pass instead of one per quantity: at 10^5
/// particles and more the state comes from memory, and each pass costs a trip. `f` should
/// capture by value (`move`): what it borrows is read again for every particle.
fn sweep(p: &mut Particles, parallel: bool, f: impl Fn(Body<'_>) + Sync) {
    let run = |x: &mut [Vec3],
               v: &mut [Vec3],
               w: &mut [Vec3],
               (force, torque): (&mut [Vec3], &mut [Vec3]),
               (inv_m, inv_i): (&[f64], &[f64])| {
        // Equal lengths up front, so that the loop has no bounds checks.
        let n = x.len();
        let (v, w, force, torque) = (&mut v[..n], &mut w[..n], &mut force[..n], &mut torque[..n]);
        let (inv_m, inv_i) = (&inv_m[..n], &inv_i[..n]);
        for k in 0..n {
            f(Body {
                x: &mut x[k],
                v: &mut v[k],
                w: &mut w[k],
                force: &mut force[k],
                torque: &mut torque[k],
                inv_m: inv_m[k],
                inv_i: inv_i[k],
            });
        }
    };
    let Particles {
        position,
        velocity,
        angular_velocity,
        force,
        torque,
        inv_mass,
        inv_inertia,
        ..
    } = p;
    if parallel {
        position
            .par_chunks_mut(CHUNK)
            .zip(velocity.par_chunks_mut(CHUNK))
            .zip(angular_velocity.par_chunks_mut(CHUNK))
            .zip(
                force
                    .par_chunks_mut(CHUNK)
                    .zip(torque.par_chunks_mut(CHUNK)),
            )
            .zip(
                inv_mass
                    .par_chunks(CHUNK)
                    .zip(inv_inertia.par_chunks(CHUNK)),
            )
            .for_each(|((((x, v), w), loads), inverse)| run(x, v, w, loads, inverse));
    } else {
        run(
            position,
            velocity,
            angular_velocity,
            (force, torque),
            (inv_mass, inv_inertia),
        );
    }
}

/// Eqs. 14-15: `x += v dt`, then `v += a dt` (and `w += alpha dt`).
pub fn forward_euler(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool, parallel: bool) {
    sweep(p, parallel, move |b| {
        *b.x += *b.v * dt;
        *b.v += (*b.force * b.inv_m + gravity) * dt;
        if rotation {
            *b.w += *b.torque * (b.inv_i * dt);
        }
    });
}

/// `v += a dt`, then `x += v dt` (and `w += alpha dt`).
pub fn symplectic_euler(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool, parallel: bool) {
    sweep(p, parallel, move |b| {
        *b.v += (*b.force * b.inv_m + gravity) * dt;
        *b.x += *b.v * dt;
        if rotation {
            *b.w += *b.torque * (b.inv_i * dt);
        }
    });
}

/// Velocity Verlet's second half kick: `v += a dt/2` (and `w += alpha dt/2`).
pub fn half_kick(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool, parallel: bool) {
    let h = 0.5 * dt;
    sweep(p, parallel, move |b| {
        *b.v += (*b.force * b.inv_m + gravity) * h;
        if rotation {
            *b.w += *b.torque * (b.inv_i * h);
        }
    });
}

/// Velocity Verlet's first half kick and drift, `v += a dt/2` (and `w += alpha dt/2`), then
/// `x += v dt`; the forces and torques, used up, are zeroed for the next evaluation (as
/// [`Particles::clear_loads`]) in the same pass.
pub fn half_kick_drift_clear(
    p: &mut Particles,
    gravity: Vec3,
    dt: f64,
    rotation: bool,
    parallel: bool,
) {
    let h = 0.5 * dt;
    sweep(p, parallel, move |b| {
        *b.v += (*b.force * b.inv_m + gravity) * h;
        if rotation {
            *b.w += *b.torque * (b.inv_i * h);
        }
        *b.x += *b.v * dt;
        *b.force = Vec3::ZERO;
        *b.torque = Vec3::ZERO;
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

    #[test]
    fn threads_change_no_bit() {
        let g = Vec3::new(0.0, -9.81, 0.0);
        type Step = fn(&mut Particles, Vec3, f64, bool, bool);
        let steps: [Step; 4] = [
            forward_euler,
            symplectic_euler,
            half_kick,
            half_kick_drift_clear,
        ];
        for step in steps {
            let (mut serial, mut parallel) = (particles(5000), particles(5000));
            step(&mut serial, g, 1e-5, true, false);
            step(&mut parallel, g, 1e-5, true, true);
            assert_eq!(serial.position, parallel.position);
            assert_eq!(serial.velocity, parallel.velocity);
            assert_eq!(serial.angular_velocity, parallel.angular_velocity);
            assert_eq!(serial.force, parallel.force);
        }
    }

    /// Velocity Verlet's first half: `v' = v + (F/m + g) dt/2`, `x' = x + v' dt`,
    /// `w' = w + T/I dt/2`, and the loads zeroed; without rotation `w` stays.
    #[test]
    fn half_kick_drift_clear_is_the_first_half_of_velocity_verlet() {
        let g = Vec3::new(0.0, 0.0, -9.81);
        let dt = 1e-4;
        for rotation in [true, false] {
            let before = particles(3);
            let mut p = before.clone();
            half_kick_drift_clear(&mut p, g, dt, rotation, false);
            for i in 0..3 {
                let v = before.velocity[i] + (before.force[i] / before.mass[i] + g) * (0.5 * dt);
                let w =
                    before.angular_velocity[i] + before.torque[i] / before.inertia(i) * (0.5 * dt);
                let x = before.position[i] + v * dt;
                // One rounding per operation, and 1/m is rounded once more: a few ulps.
                assert!((p.velocity[i] - v).length() <= 1e-15 * v.length().max(1.0));
                assert!((p.position[i] - x).length() <= 1e-15 * x.length().max(1.0));
                let expected_w = if rotation {
                    w
                } else {
                    before.angular_velocity[i]
                };
                assert!(
                    (p.angular_velocity[i] - expected_w).length()
                        <= 1e-15 * expected_w.length().max(1.0)
                );
                assert_eq!(p.force[i], Vec3::ZERO);
                assert_eq!(p.torque[i], Vec3::ZERO);
            }
        }
    }
}
