//! The one run loop (issue 39, item 5): it steps a [`Stepping`] (the undivided simulation, or
//! this rank's part of a run split across ranks) and handles the plug-ins, the checkpoints
//! and the signals the same way for both. Every decision that changes what the ranks do next
//! (contact records, a gather, a checkpoint, a stop, a failure) goes through
//! [`Stepping::agree`], which an undivided run answers as given.

use super::RunOptions;
use super::plugins::Plugins;
use crate::engine::error::RunError;
use crate::engine::sim::{Simulation, SimulationState};
use crate::features::observe;
use crate::features::observer::StepInfo;
use crate::io::output::cadence::CheckpointClock;
use crate::io::output::checkpoint::CheckpointDir;
use crate::io::scene::Scene;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Instant;

/// What the run loop steps.
pub(crate) trait Stepping {
    /// Each flag set on any rank, on every rank (a collective call; undivided: `flags`).
    fn agree<const N: usize>(&self, flags: [bool; N]) -> [bool; N];

    /// The steps done so far.
    fn steps(&self) -> u64;

    /// Whether the evaluations to come keep their contacts' records.
    fn set_contact_records(&mut self, on: bool);

    /// One step, with `plugins`' modifiers that act inside it (this rank's plug-ins, if it
    /// has them).
    fn step(&mut self, plugins: Option<&mut Plugins<'_>>) -> Result<(), RunError>;

    /// The largest overlap over the smaller radius of this rank's last evaluation.
    fn max_overlap_ratio(&self) -> f64;

    /// Brings the simulation the plug-ins read up to date, fully when `needed` (a split run
    /// gathers it to rank 0, with the contacts when `records`: a collective call), else its
    /// clock only.
    fn sync(&mut self, needed: bool, records: bool) -> Result<(), RunError>;

    /// The simulation the plug-ins read, on the rank that has them.
    fn view(&mut self) -> Option<&mut Simulation>;

    /// The whole state for a checkpoint, checked for a blow-up first (a collective call;
    /// `Some` on the rank that writes it).
    fn checkpoint_state(&mut self) -> Result<Option<SimulationState>, RunError>;
}

/// How the loop ended.
pub(crate) struct Outcome {
    /// The step it started from.
    pub first_step: u64,
    pub wall_seconds: f64,
    /// The checkpoint written at a stop signal.
    pub stopped: Option<PathBuf>,
    /// What stopped the run on this rank, if anything did.
    pub failure: Option<RunError>,
    pub timer: CheckpointClock,
}

/// Runs `s` from where it stands to the scene's end (or a stop signal, or a failure), with
/// `plugins` on the rank that has them, writing checkpoints into `checkpoints`.
pub(crate) fn run_loop<S: Stepping>(
    s: &mut S,
    scene: &Scene,
    options: &RunOptions<'_>,
    mut plugins: Option<&mut Plugins<'_>>,
    checkpoints: &CheckpointDir,
) -> Result<Outcome, RunError> {
    let steps = scene.steps();
    let first_step = s.steps();
    let roles = scene.roles();
    let clock = Instant::now();
    let mut stopped = None;
    let mut failure: Option<RunError> = None;
    let mut timer = CheckpointClock::new(scene.checkpoint);
    // After each step, read where the plug-ins are (its checkpoint's due time, after the
    // observers saw it) or on any rank (a signal); agreed with the next step's needs, before
    // it (the state is still the step's), so that a split run makes one collective call for
    // both.
    let (mut stop_after, mut due_after) = (false, false);
    let mut done = first_step;
    loop {
        let step = done + 1;
        let more = step <= steps;
        let records = more && plugins.as_ref().is_some_and(|p| p.needs_contacts(step));
        let state = more && plugins.as_ref().is_some_and(|p| p.needs_state(step));
        let [records, state, stop, due, failed] =
            s.agree([records, state, stop_after, due_after, failure.is_some()]);
        if failed {
            break;
        }
        if done > first_step {
            let last = done == steps;
            let checkpoint = due || (options.final_checkpoint && last) || (stop && !last);
            if checkpoint {
                let began = options.cadence_seconds(clock.elapsed().as_secs_f64());
                match save(s, plugins.as_deref_mut(), checkpoints, done) {
                    Ok(path) => stopped = path.filter(|_| stop && !last),
                    Err(e) => failure = Some(e),
                }
                timer.wrote(
                    began,
                    options.cadence_seconds(clock.elapsed().as_secs_f64()),
                );
            }
            if stop || (checkpoint && failure.is_some()) {
                break; // on every rank at once: the flags were agreed
            }
        }
        if !more {
            break;
        }
        s.set_contact_records(records);
        s.step(plugins.as_deref_mut())?;
        let output = step.is_multiple_of(scene.output_every) || step == steps;
        let [overlap] = s.agree([s.max_overlap_ratio() > scene.max_overlap_ratio]);
        s.sync(
            records || state || output || overlap || step == steps,
            records,
        )?;
        if let (Some(p), Some(sim)) = (plugins.as_deref_mut(), s.view()) {
            let sample = output.then(|| observe::sample(sim, &roles));
            let info = StepInfo {
                step,
                steps,
                first_step,
                elapsed: clock.elapsed().as_secs_f64(),
                sample: sample.as_ref(),
            };
            if let Err(e) = p.after_step(sim, &info) {
                failure = Some(e);
            }
            let now = options.cadence_seconds(clock.elapsed().as_secs_f64());
            due_after = timer.due(step, now, step - first_step, steps - step);
        }
        stop_after = options.stop.is_some_and(|f| f.load(Ordering::Relaxed));
        done = step;
    }
    Ok(Outcome {
        first_step,
        wall_seconds: clock.elapsed().as_secs_f64(),
        stopped,
        failure,
        timer,
    })
}

/// Writes a checkpoint of step `step` (a collective call): the whole state and the plug-ins'
/// parts. Its path on the rank that writes it.
fn save<S: Stepping>(
    s: &mut S,
    plugins: Option<&mut Plugins<'_>>,
    checkpoints: &CheckpointDir,
    step: u64,
) -> Result<Option<PathBuf>, RunError> {
    // The collective part first, so that a problem on the writing rank cannot leave the
    // others waiting in it.
    let state = s.checkpoint_state()?;
    let (Some(p), Some(state)) = (plugins, state) else {
        return Ok(None);
    };
    let path = checkpoints.save(step, &p.checkpoint(state)?)?;
    p.checkpointed()?;
    Ok(Some(path))
}

/// The undivided simulation.
pub(crate) struct Whole<'a>(pub &'a mut Simulation);

impl Stepping for Whole<'_> {
    fn agree<const N: usize>(&self, flags: [bool; N]) -> [bool; N] {
        flags
    }

    fn steps(&self) -> u64 {
        self.0.steps()
    }

    fn set_contact_records(&mut self, on: bool) {
        self.0.set_contact_records(on);
    }

    fn step(&mut self, plugins: Option<&mut Plugins<'_>>) -> Result<(), RunError> {
        match plugins {
            Some(p) => p.step(self.0),
            None => self.0.step(),
        }
        Ok(())
    }

    fn max_overlap_ratio(&self) -> f64 {
        self.0.contact_stats().max_overlap_ratio
    }

    fn sync(&mut self, _needed: bool, _records: bool) -> Result<(), RunError> {
        Ok(())
    }

    fn view(&mut self) -> Option<&mut Simulation> {
        Some(self.0)
    }

    fn checkpoint_state(&mut self) -> Result<Option<SimulationState>, RunError> {
        self.0.check_health()?;
        Ok(Some(self.0.save_state()))
    }
}
