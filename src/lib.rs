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

pub mod analysis;
pub mod api;
pub mod config;
pub mod contact;
pub mod coupling;
pub mod error;
pub mod features;
pub mod flow;
pub mod geometry;
pub mod insert;
pub mod integrate;
pub mod kinematics;
pub mod liner;
pub mod material;
pub mod neighbor;
pub mod observe;
pub mod output;
pub mod parallel;
pub mod particles;
pub mod plot;
pub mod psd;
pub mod rng;
pub mod run;
pub mod scene;
pub mod sim;
pub mod spectra;
pub mod wall;
pub mod wear;

/// The vector type used throughout: glam's `DVec3` (the same type `parry3d-f64` uses).
pub type Vec3 = glam::DVec3;
/// Rotations.
pub type Quat = glam::DQuat;
