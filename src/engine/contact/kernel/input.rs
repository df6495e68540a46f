//! What a force evaluation takes and returns.

use crate::engine::neighbor::NeighborList;
use crate::engine::particles::Particles;
use crate::engine::wall::{Wall, WallLoad};

/// What a kernel is told besides its laws.
#[derive(Clone, Debug, PartialEq)]
pub struct KernelSetup {
    /// Whether any pair that can meet produces torques (rotation is integrated).
    pub rotation: bool,
    /// `normal + tangential + history ...`, for reports and checkpoints.
    pub description: String,
}

/// Counts of one force evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactStats {
    /// Particle-particle contacts (`dn > 0`).
    pub particle_particle: usize,
    /// Particle-wall contacts.
    pub particle_wall: usize,
    /// Largest overlap over the radius of the smaller body.
    pub max_overlap_ratio: f64,
}

impl ContactStats {
    pub fn total(&self) -> usize {
        self.particle_particle + self.particle_wall
    }
}

/// Wall-clock time of the two halves of a force evaluation, when timing is on.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ForceTimes {
    /// Particle-particle forces (both passes).
    pub pair: std::time::Duration,
    /// Particle-wall forces.
    pub wall: std::time::Duration,
}

/// Everything a force evaluation reads and writes.
pub struct ForceInput<'a> {
    /// Spheres; `force` and `torque` are accumulated into (the caller zeroes them).
    pub particles: &'a mut Particles,
    pub neighbors: &'a NeighborList,
    /// Walls at their pose for this evaluation.
    pub walls: &'a [Wall],
    /// One per wall, accumulated into (the caller zeroes them).
    pub wall_loads: &'a mut [WallLoad],
    pub dt: f64,
    /// Run the chunks on rayon's threads (the results are the same either way).
    pub parallel: bool,
    /// When timing, where the particle-particle and particle-wall times are added.
    pub times: Option<&'a mut ForceTimes>,
}

/// Counts add, the largest overlap is the largest: exact in any order.
pub(super) fn combine(a: ContactStats, b: ContactStats) -> ContactStats {
    ContactStats {
        particle_particle: a.particle_particle + b.particle_particle,
        particle_wall: a.particle_wall + b.particle_wall,
        max_overlap_ratio: a.max_overlap_ratio.max(b.max_overlap_ratio),
    }
}
