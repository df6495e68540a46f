//! The plug-ins of one run, called as one: observers and modifiers in their order, their
//! states in and out of checkpoints, their needs (contact records, gathers) and their ends.
//! The run loops ([`super::run_plugged`], [`super::decomposed`]) call these and nothing of a
//! plug-in's own.

use crate::base::saved::SavedState;
use crate::engine::error::RunError;
use crate::engine::sim::{Simulation, SimulationState};
use crate::features::modifier::{Modifier, Ranks};
use crate::features::observer::{Observer, StepInfo};
use crate::io::output::checkpoint::Checkpoint;
use std::sync::Mutex;

/// A run's observers and modifiers. At each step the observers see it first (in order), then
/// the modifiers that act at its end change it (in order), as the run loop has always done.
#[derive(Default)]
pub struct Plugins<'a> {
    pub observers: Vec<Box<dyn Observer + Send + 'a>>,
    pub modifiers: Vec<Box<dyn Modifier + Send + 'a>>,
}

impl<'a> Plugins<'a> {
    /// Every plug-in's name, observers first.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        let observers = self.observers.iter().map(|o| o.name());
        observers.chain(self.modifiers.iter().map(|m| m.name()))
    }

    /// Refuses modifiers that do not run across ranks, naming the first and why.
    pub fn check_ranks(&self) -> Result<(), RunError> {
        // Every kind of modifier so far runs undivided only: the first refuses.
        match self.modifiers.iter().map(|m| (m.name(), m.ranks())).next() {
            Some((name, Ranks::Undivided { why })) => Err(RunError::Ranks(format!(
                "{why} (modifier `{name}`). Fix: run it on one rank"
            ))),
            None => Ok(()),
        }
    }

    /// Before the first step: the modifiers get `saved` (the state the run resumes or starts
    /// from), the observers `resumed` (only when the run resumes: their outputs go on).
    pub fn begin(
        &mut self,
        sim: &Simulation,
        saved: Option<&SavedState>,
        resumed: Option<&SavedState>,
    ) -> Result<(), RunError> {
        for o in self.observers.iter_mut() {
            o.begin(sim, resumed)?;
        }
        for m in self.modifiers.iter_mut() {
            m.begin(sim, saved)?;
        }
        Ok(())
    }

    /// Whether an observer or a modifier reads the contacts of step `step`.
    pub fn needs_contacts(&self, step: u64) -> bool {
        self.observers.iter().any(|o| o.needs_contacts(step))
            || self.modifiers.iter().any(|m| m.needs_contacts(step))
    }

    /// Whether an observer reads the particles after step `step` (a split run gathers them).
    pub fn needs_state(&self, step: u64) -> bool {
        self.observers.iter().any(|o| o.needs_state(step))
    }

    /// One step of `sim`, with the modifiers that act inside it called around each force
    /// evaluation; without them, the plain step (a run without such a modifier pays nothing).
    pub fn step(&mut self, sim: &mut Simulation) {
        if !self.modifiers.iter().any(|m| m.points().inside_step()) {
            sim.step();
            return;
        }
        // Both hooks reach the modifiers; the step calls them one at a time.
        let modifiers = Mutex::new(&mut self.modifiers);
        let lock = || modifiers.lock().unwrap_or_else(|e| e.into_inner());
        sim.step_with_halo(
            |sim| {
                for m in lock().iter_mut().filter(|m| m.points().before_forces) {
                    m.before_forces(sim);
                }
            },
            |particles| {
                for m in lock().iter_mut().filter(|m| m.points().after_forces) {
                    m.after_forces(particles);
                }
            },
        );
    }

    /// After a step: every observer, then every modifier due at the step's end.
    pub fn after_step(
        &mut self,
        sim: &mut Simulation,
        info: &StepInfo<'_>,
    ) -> Result<(), RunError> {
        for o in self.observers.iter_mut() {
            o.after_step(sim, info)?;
        }
        self.end_of_step(sim, info)
    }

    /// The modifiers due at the end of step `info.step`.
    fn end_of_step(&mut self, sim: &mut Simulation, info: &StepInfo<'_>) -> Result<(), RunError> {
        for m in self.modifiers.iter_mut() {
            if m.points().end_of_step && info.step.is_multiple_of(m.every().max(1)) {
                m.end_of_step(sim, info)?;
            }
        }
        Ok(())
    }

    /// The checkpoint of `simulation` with every plug-in's state.
    pub fn checkpoint(&mut self, simulation: SimulationState) -> Result<Checkpoint, RunError> {
        let mut plugins = SavedState::default();
        for o in self.observers.iter_mut() {
            o.save(&mut plugins)?;
        }
        for m in self.modifiers.iter_mut() {
            m.save(&mut plugins)?;
            plugins.mark_state(m.name());
        }
        Ok(Checkpoint {
            simulation,
            plugins,
        })
    }

    /// After a checkpoint was written: the modifiers write their files so far.
    pub fn checkpointed(&mut self) -> Result<(), RunError> {
        self.modifiers.iter_mut().try_for_each(|m| m.checkpointed())
    }

    /// The run's end, however it ends: the modifiers, then the observers.
    pub fn end(&mut self, sim: &Simulation) -> Result<(), RunError> {
        for m in self.modifiers.iter_mut() {
            m.end(sim)?;
        }
        for o in self.observers.iter_mut() {
            o.end(sim)?;
        }
        Ok(())
    }

    /// What the modifiers report, in order.
    pub fn reports(&self) -> Vec<String> {
        self.modifiers.iter().flat_map(|m| m.report()).collect()
    }
}
