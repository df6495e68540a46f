//! # tumble
//!
//! Soft-sphere discrete element method (DEM) for particulate flows in rotating drums and
//! tumbling mills, after Angeles, Velez & Celis (2024). The physics reference is
//! `docs/physics.md`; equation numbers (Eq. N) and tables refer to the paper.
//!
//! Data flows one way: case file -> validated [`api::Scene`] -> [`api::Simulation`]
//! (particles, walls, neighbour list, a force kernel chosen once per scene) -> plug-ins
//! ([`api::Plugins`]: observers, which read the state, and modifiers, which change it at named
//! points of a step) -> outputs ([`api::output`]).
//!
//! The code sits in five layers, each a folder of `src/` that uses only those before it:
//! `base` (exact sums, atomic writes, number formatting, random numbers, charts, case-file
//! key declarations, saved states), `engine` (particles, neighbours, integration, contact,
//! walls, the step, its split across ranks), `features` (the plug-ins: flow, liner loads,
//! wear, spectra, region statistics, ...), `io` (case files, the scene, writers) and `run`
//! (the run loop, analysis, coupling). All of them are internal (`pub(crate)`).
//!
//! [`api`] is the public API that the C ABI, the Python module and embedding programs use.

// The layers, each using only those above it in this list (checked by tests/structure.rs,
// which names the few exceptions and why).
pub(crate) mod base;
pub(crate) mod engine;
pub(crate) mod features;
pub(crate) mod io;
pub(crate) mod run;

pub mod api;

/// The vector type used throughout: glam's `DVec3` (the same type `parry3d-f64` uses).
pub type Vec3 = glam::DVec3;
/// Rotations.
pub type Quat = glam::DQuat;
