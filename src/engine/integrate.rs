//! Time integrators (Eqs. 14-15, SPEC section 6), translational and rotational.
//!
//! Accelerations are `a = F/m + g` and `alpha = T/I` (spheres: isotropic inertia, so Euler's
//! equation needs no gyroscopic term). Orientation is not integrated: no scene needs it yet.
//! Each particle is updated on its own, so running on several threads changes nothing.

use crate::Vec3;
use crate::engine::particles::Particles;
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

/// The arrays the integrators update and read, for a range of particles.
struct Chunk<'a> {
    x: &'a mut [Vec3],
    v: &'a mut [Vec3],
    w: &'a mut [Vec3],
    force: &'a [Vec3],
    torque: &'a [Vec3],
    inv_m: &'a [f64],
    inv_i: &'a [f64],
}

impl Chunk<'_> {
    /// Applies `f(x, v, force, inv_mass)` to every particle's translation.
    #[inline(always)]
    fn translate(&mut self, f: impl Fn(&mut Vec3, &mut Vec3, Vec3, f64)) {
        for k in 0..self.x.len() {
            f(&mut self.x[k], &mut self.v[k], self.force[k], self.inv_m[k]);
        }
    }

    /// `w += alpha dt`.
    #[inline(always)]
    fn spin(&mut self, dt: f64) {
        for k in 0..self.w.len() {
            self.w[k] += self.torque[k] * (self.inv_i[k] * dt);
        }
    }

    /// Velocity Verlet's half kick: `v += a dt/2` (and `w += alpha dt/2`).
    #[inline(always)]
    fn half_kick(&mut self, gravity: Vec3, dt: f64, rotation: bool) {
        let h = 0.5 * dt;
        self.translate(|_, v, f, inv_m| *v += (f * inv_m + gravity) * h);
        if rotation {
            self.spin(h);
        }
    }
}

/// Runs `f` on the whole arrays, or with `parallel` on chunks of at most `CHUNK` particles on
/// rayon's threads. Either way `f` makes its passes (simple loops that vectorise) one after the
/// other over each chunk, so a scheme's passes over a chunk find it in cache, and on threads a
/// sweep is one parallel region (with a region per pass, velocity Verlet's integration at
/// 2*10^4 beads was no faster on 2 threads than on one).
fn sweep(p: &mut Particles, parallel: bool, f: impl Fn(Chunk<'_>) + Sync) {
    let (x, v, w) = (&mut p.position, &mut p.velocity, &mut p.angular_velocity);
    let (force, torque) = (&p.force, &p.torque);
    let (inv_m, inv_i) = (&p.inv_mass, &p.inv_inertia);
    if parallel {
        // At most `CHUNK`, and small systems split evenly over the threads.
        let chunk = x
            .len()
            .div_ceil(rayon::current_num_threads())
            .next_multiple_of(8)
            .min(CHUNK);
        (
            x.par_chunks_mut(chunk),
            v.par_chunks_mut(chunk),
            w.par_chunks_mut(chunk),
            force.par_chunks(chunk),
            torque.par_chunks(chunk),
            inv_m.par_chunks(chunk),
            inv_i.par_chunks(chunk),
        )
            .into_par_iter()
            .for_each(|(x, v, w, force, torque, inv_m, inv_i)| {
                f(Chunk {
                    x,
                    v,
                    w,
                    force,
                    torque,
                    inv_m,
                    inv_i,
                })
            });
    } else {
        f(Chunk {
            x,
            v,
            w,
            force,
            torque,
            inv_m,
            inv_i,
        });
    }
}

/// Eqs. 14-15: `x += v dt`, then `v += a dt` (and `w += alpha dt`).
pub fn forward_euler(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool, parallel: bool) {
    sweep(p, parallel, |mut c| {
        c.translate(|x, v, f, inv_m| {
            *x += *v * dt;
            *v += (f * inv_m + gravity) * dt;
        });
        if rotation {
            c.spin(dt);
        }
    });
}

/// `v += a dt`, then `x += v dt` (and `w += alpha dt`).
pub fn symplectic_euler(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool, parallel: bool) {
    sweep(p, parallel, |mut c| {
        c.translate(|x, v, f, inv_m| {
            *v += (f * inv_m + gravity) * dt;
            *x += *v * dt;
        });
        if rotation {
            c.spin(dt);
        }
    });
}

/// Velocity Verlet's half kick, which ends a step.
pub fn half_kick(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool, parallel: bool) {
    sweep(p, parallel, |mut c| c.half_kick(gravity, dt, rotation));
}

/// Velocity Verlet's half kick and drift `x += v dt` with the kicked `v`, which begin a step.
pub fn kick_drift(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool, parallel: bool) {
    sweep(p, parallel, |mut c| {
        c.half_kick(gravity, dt, rotation);
        c.translate(|x, v, _, _| *x += *v * dt);
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::particles::ParticleInit;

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

    /// The parallel passes (chunks on rayon's threads) give the same bits as the serial ones,
    /// with chunks of `CHUNK` and a short last one, and with a small system split evenly.
    #[test]
    fn threads_change_no_bit() {
        let g = Vec3::new(0.0, -9.81, 0.0);
        type Step = fn(&mut Particles, Vec3, f64, bool, bool);
        let steps: [Step; 4] = [forward_euler, symplectic_euler, half_kick, kick_drift];
        for (step, n) in steps
            .into_iter()
            .flat_map(|s| [(s, 5 * CHUNK + 17), (s, 1201)])
        {
            let (mut serial, mut parallel) = (particles(n), particles(n));
            step(&mut serial, g, 1e-5, true, false);
            step(&mut parallel, g, 1e-5, true, true);
            assert_eq!(serial.position, parallel.position);
            assert_eq!(serial.velocity, parallel.velocity);
            assert_eq!(serial.angular_velocity, parallel.angular_velocity);
        }
    }
}
