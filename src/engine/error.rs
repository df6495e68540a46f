//! Error types. Bad input is a [`crate::io::config::CaseError`]; a failure while running is a
//! [`RunError`]. Both name what went wrong, where, and how to fix it.

use crate::base::saved::StateError;
use std::path::PathBuf;

/// A run that had to stop.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{what} could not insert or remove spheres: {detail}")]
    Flow { what: String, detail: String },
    #[error(
        "particle {id} has a non-finite position or velocity at step {step} (t = {time:.6} s). \
         Likely cause: the time step is too large for the stiffness, so contacts gain energy \
         until they explode. Fix: lower [simulation] dt (see `tumble check` for the stable \
         limits) or lower youngs_modulus"
    )]
    NonFinite { id: u64, step: u64, time: f64 },
    #[error(
        "particle {id} left the domain at step {step} (t = {time:.6} s), at {position:?} m with \
         velocity {velocity:?} m/s. Likely cause: a gap in the walls, a particle inserted \
         outside them, or a blow-up (time step too large). Fix: check the walls enclose the \
         particles (`tumble check`), or lower [simulation] dt"
    )]
    Escaped {
        id: u64,
        step: u64,
        time: f64,
        position: [f64; 3],
        velocity: [f64; 3],
    },
    #[error(
        "an overlap reached {ratio:.3} of the particle radius (limit {limit}) at step {step} \
         (t = {time:.6} s), {between}. Likely cause: the stiffness is too low for the impact \
         speeds, or the time step is too large (or, against a mesh, a particle pushed through a \
         gap between triangles). Fix: raise youngs_modulus or lower [simulation] dt"
    )]
    Overlap {
        ratio: f64,
        /// Which contact: "between particles 12 and 40" or "between particle 7 and wall shell".
        between: String,
        limit: f64,
        step: u64,
        time: f64,
    },
    #[error(
        "the particles' kinetic plus potential energy grew by {g} J ({percent:.0}% of \
         the {e} J they could ever release) by step {step} (t = {t} s), with no \
         moving wall or external load to supply it. Likely cause: the integrator gains energy \
         at this time step (forward Euler does at every contact) or dt is too large for the \
         stiffness. Fix: lower [simulation] dt or use integrator = \"velocity_verlet\"; the \
         last checkpoint before this one stays",
        g = crate::base::format::sig(*.growth),
        e = crate::base::format::sig(*.scale),
        t = crate::base::format::sig(*.time)
    )]
    EnergyGrowth {
        growth: f64,
        percent: f64,
        scale: f64,
        step: u64,
        time: f64,
    },
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error(transparent)]
    Resume(#[from] StateMismatch),
    #[error(transparent)]
    State(#[from] StateError),
    #[error("cannot build the force laws: {0}")]
    Model(#[from] crate::engine::contact::select::BuildError),
    #[error("the wear campaign cannot go on: {0}")]
    Campaign(String),
    #[error("the run across ranks cannot go on: {0}")]
    Ranks(String),
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// A particle that cannot be added to, or removed from, a running simulation.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EditError {
    #[error(
        "material {material} is not a particle material of this scene, so its contact laws with the \
         other materials were never set up. Fix: add a material that the case's [[particles]] \
         already use ({known:?})"
    )]
    UnknownMaterial { material: u16, known: Vec<u16> },
    #[error(
        "the new particle's {what} is not valid ({value:e}). Fix: a finite position and velocity \
         and a radius > 0"
    )]
    Invalid { what: &'static str, value: f64 },
    #[error(
        "the new particle at {position:?} m lies outside the domain. Fix: insert inside \
         [simulation] domain"
    )]
    OutsideDomain { position: [f64; 3] },
    #[error("no particle has id {id}. Fix: remove only ids that `particle_state` lists")]
    UnknownId { id: u64 },
    /// On several ranks: another rank refused, or the ranks could not exchange the edit.
    #[error("{0}")]
    Ranks(String),
}

impl From<crate::base::files::FileError> for RunError {
    fn from(e: crate::base::files::FileError) -> Self {
        RunError::io(e.path, e.source)
    }
}

impl RunError {
    /// Wraps an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        RunError::Io {
            path: path.into(),
            source,
        }
    }

    /// Whether this is an error only reading a checkpoint to continue from raises (none
    /// readable, damaged, of another version or another case): the run did not start.
    pub fn is_from_reading_a_checkpoint(&self) -> bool {
        match self {
            RunError::Checkpoint(CheckpointError::Io { action, .. }) => *action == "read",
            RunError::Checkpoint(_) | RunError::Resume(_) | RunError::State(_) => true,
            _ => false,
        }
    }
}

/// A checkpoint that does not belong to the simulation it is restored into.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StateMismatch {
    #[error(
        "the checkpoint was written with {what} = {saved}, the case now has {now}. Fix: resume \
         with the case file the run started with (only [simulation] duration and the output \
         settings may change)"
    )]
    Setting {
        what: &'static str,
        saved: String,
        now: String,
    },
    /// The contact memory is not in the layout this tumble keeps for the case's model: the
    /// checkpoint comes from another version of tumble.
    #[error(
        "the checkpoint's contact memory (the tangential and rolling histories) cannot be read \
         for the model {model}: {detail}. It was written by another version of tumble, which \
         keeps this model's contact state in another layout. Fix: finish the run with the \
         tumble that wrote it, or start it again from the case file"
    )]
    ContactState { model: String, detail: String },
}

/// Why a checkpoint could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("cannot {action} checkpoint {path}: {source}")]
    Io {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path} is not a tumble checkpoint (it does not start with TUMBLECK)")]
    NotACheckpoint { path: PathBuf },
    #[error(
        "{path} is a checkpoint of format version {found}; this tumble reads version \
         {reads}. Fix: resume it with the tumble version that wrote it"
    )]
    Version {
        path: PathBuf,
        found: u32,
        /// The version this tumble reads.
        reads: u32,
    },
    #[error(
        "{path} is damaged ({reason}). Fix: resume from the previous checkpoint (delete this \
         one; tumble keeps the last two)"
    )]
    Corrupt { path: PathBuf, reason: String },
    #[error(
        "no checkpoint in {dir}: the run there stopped before it wrote one, or ran with \
         [output] checkpoint_every = 0. Fix: start the run again instead of resuming it"
    )]
    None { dir: PathBuf },
}
