//! # tumble
//!
//! Soft-sphere discrete element method (DEM) for particulate flows in rotating drums and
//! tumbling mills, after Angeles, Velez & Celis (2024). The physics reference is
//! `docs/physics.md`; equation numbers (Eq. N) and tables refer to the paper.
//!
//! Data flows one way: case file ([`config`]) -> validated [`scene::Scene`] ->
//! [`sim::Simulation`] (particles, walls, neighbour list, a force kernel chosen once per scene)
//! -> plug-ins ([`run::Plugins`]: observers, which read the state, and modifiers, which change
//! it at named points of a step) -> outputs ([`output`]).
//!
//! [`api`] is the public API that the C ABI, the Python module and embedding programs use.

// The layers, each using only those above it in this list (checked by tests/structure.rs,
// which names the few exceptions and why).
pub mod base;
pub mod engine;
pub mod features;
pub mod io;
pub mod run;

pub mod api;

/// The vector type used throughout: glam's `DVec3` (the same type `parry3d-f64` uses).
pub type Vec3 = glam::DVec3;
/// Rotations.
pub type Quat = glam::DQuat;
