//! Time integrators (Eqs. 14-15, SPEC section 6), translational and rotational.
//!
//! Accelerations are `a = F/m + g` and `alpha = T/I` (spheres: isotropic inertia, so Euler's
//! equation needs no gyroscopic term). Orientation is not integrated: no scene needs it yet.

use crate::Vec3;
use crate::particles::Particles;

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

/// Eqs. 14-15: `x += v dt`, then `v += a dt` (and `w += alpha dt`).
pub fn forward_euler(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool) {
    for i in 0..p.len() {
        p.position[i] += p.velocity[i] * dt;
        p.velocity[i] += (p.force[i] * p.inv_mass[i] + gravity) * dt;
    }
    if rotation {
        angular_kick(p, dt);
    }
}

/// `v += a dt`, then `x += v dt` (and `w += alpha dt`).
pub fn symplectic_euler(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool) {
    for i in 0..p.len() {
        p.velocity[i] += (p.force[i] * p.inv_mass[i] + gravity) * dt;
        p.position[i] += p.velocity[i] * dt;
    }
    if rotation {
        angular_kick(p, dt);
    }
}

/// Velocity Verlet half kick: `v += a dt/2` (and `w += alpha dt/2`).
pub fn half_kick(p: &mut Particles, gravity: Vec3, dt: f64, rotation: bool) {
    let h = 0.5 * dt;
    for i in 0..p.len() {
        p.velocity[i] += (p.force[i] * p.inv_mass[i] + gravity) * h;
    }
    if rotation {
        angular_kick(p, h);
    }
}

/// Velocity Verlet drift: `x += v dt`.
pub fn drift(p: &mut Particles, dt: f64) {
    for i in 0..p.len() {
        p.position[i] += p.velocity[i] * dt;
    }
}

fn angular_kick(p: &mut Particles, dt: f64) {
    for i in 0..p.len() {
        p.angular_velocity[i] += p.torque[i] * (p.inv_inertia[i] * dt);
    }
}
