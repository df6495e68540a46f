//! The public API: what the C ABI (`capi/`), the Python module (`python/`) and a Rust program
//! that embeds tumble build on. Everything here is re-exported from the module that holds it;
//! `tests/structure.rs` checks that the C ABI and the Python module name nothing else of the
//! library.
//!
//! A run goes case file -> [`Scene`] -> [`Simulation`] -> outputs:
//!
//! ```no_run
//! use tumble::api::{load, run};
//! let scene = load("cases/quickstart.toml".as_ref()).expect("a valid case");
//! let summary = run(&scene, "out".as_ref(), 2, |_| {}).expect("a finished run");
//! println!("{} steps", summary.steps);
//! ```
//!
//! A coupled code (CFD, SPH) steps the [`Simulation`] itself through [`Coupled`]: it reads the
//! particles, hands them [`ExternalLoads`] for the next step, inserts [`NewParticle`]s and
//! removes others, and may save and restore the whole state ([`SimulationState`],
//! [`Checkpoint`]); `docs/coupling.md` has the contract.

/// Vectors and rotations: glam's `DVec3` and `DQuat`.
pub use crate::{Quat, Vec3};

/// Case files: read, validated, into a scene; a rejected one lists every problem with its
/// line, key and fix.
pub use crate::io::config::{CaseError, CaseProblem, load, load_str};
pub use crate::io::scene::Scene;

/// The simulation and its state.
pub use crate::engine::material::sphere_volume;
pub use crate::engine::particles::Particles;
pub use crate::engine::sim::{Simulation, SimulationState};

/// Whole runs: to the end, with checkpoints, resumable; the run folder's preparation.
pub use crate::engine::error::RunError;
pub use crate::run::{Progress, RunOptions, RunSummary, folder, run, run_with};

/// Coupling with another code.
pub use crate::run::coupling::grid::Grid;
pub use crate::run::coupling::series::Series;
pub use crate::run::coupling::{Coupled, CouplingError, ExternalLoads, NewParticle};

/// Outputs a coupled code writes itself, and checkpoints.
pub use crate::base::saved::SavedState;
pub use crate::features::observe::Roles;
pub use crate::io::output::checkpoint::{self, Checkpoint};
pub use crate::io::output::contacts::ParticleContacts;
pub use crate::io::output::csv::write_particles;
pub use crate::io::output::vtk::write_vtp;

/// Runs split across ranks (MPI with the `mpi` feature).
pub use crate::engine::parallel::{Communicator, Decomposed};
#[cfg(feature = "mpi")]
pub use crate::engine::parallel::{MpiRanks, mpi::threads_allowed};

/// The summary of a finished run's folder.
pub use crate::run::analysis::summary::{AnalyzeOptions, analyze};
