//! What changes the state as a run advances: modifiers (LAMMPS' fixes, MercuryDPM's
//! `actionsAfterTimeStep`). A factory, an outlet, breakage or the wear of grinding media is
//! one [`Modifier`]: it says at which points of a step it acts ([`Points`]), keeps its own
//! state in the checkpoint under its name, and says whether it runs across ranks
//! ([`Ranks`]). The run loop calls what is registered and names none of them.

use crate::base::saved::SavedState;
use crate::engine::error::RunError;
use crate::engine::particles::Particles;
use crate::engine::sim::Simulation;
use crate::features::observer::StepInfo;

/// The points of a step at which a modifier acts (LAMMPS' `setmask`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Points {
    /// Before each force evaluation ([`Modifier::before_forces`]).
    pub before_forces: bool,
    /// After each force evaluation, before the integrator uses the forces
    /// ([`Modifier::after_forces`]).
    pub after_forces: bool,
    /// After the step, once the observers have seen it ([`Modifier::end_of_step`]).
    pub end_of_step: bool,
}

impl Points {
    /// At the end of the step only.
    pub const END_OF_STEP: Points = Points {
        before_forces: false,
        after_forces: false,
        end_of_step: true,
    };

    /// Whether it acts inside the step (around the force evaluations).
    pub fn inside_step(&self) -> bool {
        self.before_forces || self.after_forces
    }
}

/// How a modifier runs on a simulation split across ranks (docs/parallel.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ranks {
    /// Only undivided: a run across ranks with it is refused, naming it and saying `why`.
    Undivided { why: &'static str },
}

/// Something that changes the simulation's state at named points of each step.
pub trait Modifier {
    /// Its name: the key of its state in a checkpoint ([`SavedState`]), unique in a run.
    fn name(&self) -> &'static str;

    /// How it runs across ranks.
    fn ranks(&self) -> Ranks;

    /// The points of the step it acts at (default: the end of the step).
    fn points(&self) -> Points {
        Points::END_OF_STEP
    }

    /// Steps between its [`Modifier::end_of_step`] calls (default: every step).
    fn every(&self) -> u64 {
        1
    }

    /// Whether it reads the contacts of step `step` ([`Simulation::pair_contacts`],
    /// [`Simulation::wall_contacts`]) at its end: the loop then has that step keep their
    /// records.
    fn needs_contacts(&self, _step: u64) -> bool {
        false
    }

    /// Before the first step of this invocation. `saved` holds the plug-ins' states of the
    /// checkpoint the run continues from, or starts from (a wear campaign's next interval):
    /// a modifier's state is the simulation's, so it goes on in both cases.
    fn begin(&mut self, sim: &Simulation, saved: Option<&SavedState>) -> Result<(), RunError>;

    /// Before each force evaluation of a step (velocity Verlet evaluates once a step, twice
    /// at a run's first step or after an edit).
    fn before_forces(&mut self, _sim: &mut Simulation) {}

    /// After each force evaluation, before the integrator uses the forces: it may add loads
    /// to `particles.force` and `particles.torque`.
    fn after_forces(&mut self, _particles: &mut Particles) {}

    /// After the step, once the observers have seen it, every [`Modifier::every`] steps: it
    /// may insert, remove or change particles.
    fn end_of_step(&mut self, _sim: &mut Simulation, _info: &StepInfo<'_>) -> Result<(), RunError> {
        Ok(())
    }

    /// Its part of a checkpoint, written into `state` under its name ([`SavedState::put`]).
    fn save(&mut self, _state: &mut SavedState) -> Result<(), RunError> {
        Ok(())
    }

    /// After each checkpoint: writes what it has so far to its files, for a look at a long
    /// run (a resume rewrites them from its state).
    fn checkpointed(&mut self) -> Result<(), RunError> {
        Ok(())
    }

    /// After the last step, or when the run stops, for whatever reason: what it holds must
    /// reach its files.
    fn end(&mut self, _sim: &Simulation) -> Result<(), RunError> {
        Ok(())
    }

    /// What the user should know of what it did (a factory that fell behind its rate), a
    /// line each, for the run's last report: a warning, or information when the line starts
    /// with `note: `.
    fn report(&self) -> Vec<String> {
        Vec::new()
    }
}
