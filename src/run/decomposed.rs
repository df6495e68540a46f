//! A run split across ranks (issue 26, docs/parallel.md): every rank steps its slab of the run
//! ([`Decomposed`]); rank 0 gathers the whole run into a mirror, a simulation of the scene, at
//! the steps its plug-ins read, calls them, and writes the checkpoints. The other ranks have no
//! plug-ins. The loop is the undivided run's (`run_loop` of `run/stepping.rs`) over this rank's
//! `Split`; every decision that changes what the ranks do next (contact records, a gather, a
//! stop, an error) is agreed by a collective call, so they all make the same calls in the same
//! order.

use super::plugins::Plugins;
use super::stepping::{Stepping, run_loop};
use super::{RunOptions, RunSummary, copy_case, summary};
use crate::base::saved::SavedState;
use crate::engine::error::RunError;
use crate::engine::parallel::{Communicator, DecompError, Decomposed};
use crate::engine::sim::Simulation;
use crate::features::observer::Observer;
use crate::io::output::cadence::CheckpointClock;
use crate::io::output::checkpoint::CheckpointDir;
use crate::io::scene::Scene;
use std::path::Path;

impl From<DecompError> for RunError {
    fn from(e: DecompError) -> Self {
        RunError::Ranks(e.to_string())
    }
}

/// This rank's part of the split run and, on rank 0, the mirror its plug-ins read.
struct Split<C: Communicator> {
    d: Decomposed<C>,
    mirror: Option<Simulation>,
}

impl<C: Communicator> Stepping for Split<C> {
    fn agree<const N: usize>(&self, flags: [bool; N]) -> [bool; N] {
        agree(self.d.communicator(), flags)
    }

    fn steps(&self) -> u64 {
        self.d.simulation().steps()
    }

    fn set_contact_records(&mut self, on: bool) {
        self.d.set_contact_records(on);
    }

    /// The modifiers that would act inside the step are refused before the run
    /// ([`Plugins::check_ranks`]).
    fn step(&mut self, _plugins: Option<&mut Plugins<'_>>) -> Result<(), RunError> {
        Ok(self.d.step()?)
    }

    fn max_overlap_ratio(&self) -> f64 {
        self.d.simulation().contact_stats().max_overlap_ratio
    }

    fn sync(&mut self, needed: bool, records: bool) -> Result<(), RunError> {
        if needed {
            mirror(&self.d, self.mirror.as_mut(), records)?;
        } else if let Some(m) = self.mirror.as_mut() {
            m.set_clock_from(self.d.simulation());
        }
        Ok(())
    }

    fn view(&mut self) -> Option<&mut Simulation> {
        self.mirror.as_mut()
    }

    fn checkpoint_state(
        &mut self,
    ) -> Result<Option<crate::engine::sim::SimulationState>, RunError> {
        let Some(m) = self.mirror.as_mut() else {
            self.d.checkpoint(None)?;
            return Ok(None);
        };
        let Some(state) = self.d.checkpoint(Some(m))? else {
            return Err(RunError::Ranks("rank 0 holds no checkpoint".into()));
        };
        m.check_health()?;
        Ok(Some(state))
    }
}

/// Runs `scene` split across the ranks of `comm` (the same call on every rank), writing into
/// `out` from rank 0; `observers` are rank 0's (the other ranks' are ignored). The outputs
/// are the same bits for any number of ranks, and a checkpoint written on N ranks resumes on
/// any number. A case that sorts nothing (`[neighbor] sort_interval = 0`, or fewer than 1024
/// particles by default) gives those of one undivided run; a larger one orders its particles
/// along a Morton curve at each rebuild (docs/parallel.md), so its bits differ from the
/// undivided run's, which sorts differently. A modifier that does not run across ranks
/// ([`crate::api::Ranks::Undivided`]: the factories and outlets, `[[factory]]`, `[[outlet]]`) is
/// refused, with its reason.
pub fn run_decomposed<C: Communicator>(
    scene: &Scene,
    out: &Path,
    options: &RunOptions<'_>,
    comm: C,
    observers: Vec<Box<dyn Observer + Send + '_>>,
) -> Result<RunSummary, RunError> {
    let plugins = Plugins {
        observers,
        modifiers: super::default_modifiers(scene, out),
    };
    plugins.check_ranks()?;
    let checkpoints = CheckpointDir::new(out);
    let (mut split, mut plugins, resumed) =
        prepare(scene, out, options, comm, plugins, &checkpoints)?;
    let outcome = run_loop(&mut split, scene, options, plugins.as_mut(), &checkpoints)?;
    let [failed] = agree(split.d.communicator(), [outcome.failure.is_some()]);
    mirror(&split.d, split.mirror.as_mut(), false)?;
    if let (Some(p), Some(m)) = (plugins.as_mut(), split.mirror.as_ref()) {
        p.end(m)?;
    }
    if let Some(e) = outcome.failure {
        return Err(e);
    }
    if failed {
        return Err(RunError::Ranks(
            "rank 0 stopped the run (its message says why)".into(),
        ));
    }
    let times = (outcome.first_step, outcome.wall_seconds);
    Ok(finished(
        &split,
        plugins.as_ref(),
        times,
        resumed,
        (outcome.stopped, &outcome.timer),
    ))
}

/// The summary of a split run that went from step `first_step` for `wall_seconds`.
fn finished<C: Communicator>(
    split: &Split<C>,
    plugins: Option<&Plugins<'_>>,
    (first_step, wall_seconds): (u64, f64),
    resumed: Option<ResumedHere>,
    stopped: (Option<std::path::PathBuf>, &CheckpointClock),
) -> RunSummary {
    let sim = split.d.simulation();
    let local = sim.particles().len();
    let particles = split.mirror.as_ref().map_or(local, |m| m.particles().len());
    let reports = plugins.map_or(Vec::new(), |p| p.reports());
    let resumed = resumed.map(|(path, skipped, _)| (path, skipped));
    let times = (first_step, wall_seconds);
    summary(sim, particles, times, resumed, stopped, reports)
}

/// What a split run starts with: every rank's part of the state it starts from with rank 0's
/// mirror, rank 0's plug-ins begun on it, and on rank 0 where a resume continued from.
type Prepared<'o, C> = (Split<C>, Option<Plugins<'o>>, Option<ResumedHere>);

/// Reads the state to start from, prepares the output folder (rank 0), splits the simulation
/// across the ranks and begins rank 0's plug-ins: a collective call.
fn prepare<'o, C: Communicator>(
    scene: &Scene,
    out: &Path,
    options: &RunOptions<'_>,
    comm: C,
    plugins: Plugins<'o>,
    checkpoints: &CheckpointDir,
) -> Result<Prepared<'o, C>, RunError> {
    let root = comm.rank() == 0;
    let mut sim = scene.simulation()?;
    sim.set_threads(options.threads)
        .map_err(|e| RunError::io(out, std::io::Error::other(e.to_string())))?;
    let (start, resumed) = starting_state(&comm, checkpoints, options)?;
    // Once there is a state to start from: a failed resume writes nothing.
    let prepared = match root {
        true => std::fs::create_dir_all(out)
            .map_err(|e| RunError::io(out, e))
            .and_then(|_| copy_case(scene, out)),
        false => Ok(()),
    };
    let [failed] = agree(&comm, [prepared.is_err()]);
    prepared?;
    if failed {
        return Err(RunError::Ranks(
            "rank 0 could not write into the output folder".into(),
        ));
    }
    if let Some(state) = start {
        sim.restore_state(state)?;
    }
    let d = Decomposed::new(sim, comm)?;
    let mirror_sim = if root {
        Some(scene.simulation()?)
    } else {
        None
    };
    let mut split = Split {
        d,
        mirror: mirror_sim,
    };
    mirror(&split.d, split.mirror.as_mut(), false)?;
    let mut plugins = root.then_some(plugins);
    if let (Some(p), Some(m)) = (plugins.as_mut(), split.mirror.as_ref()) {
        let saved = resumed.as_ref().map(|r| &r.2);
        if let Some(s) = saved {
            s.check_known(p.names())?;
        }
        p.begin(m, saved, saved)?;
    }
    Ok((split, plugins, resumed))
}

/// Each flag set on any rank, on every rank.
fn agree<const N: usize>(comm: &dyn Communicator, flags: [bool; N]) -> [bool; N] {
    let mut counts = flags.map(i64::from);
    comm.sum_i64(&mut counts);
    counts.map(|c| c > 0)
}

/// Where a resumed run continued from, why a newer checkpoint was skipped, and the
/// plug-ins' states there (rank 0's).
type ResumedHere = (
    std::path::PathBuf,
    Option<crate::io::output::checkpoint::CheckpointError>,
    SavedState,
);

/// The state to start from (`--resume`: the newest readable checkpoint; `start`: that file's),
/// read by rank 0 and sent to every rank, and, on rank 0, where the outputs stood.
fn starting_state(
    comm: &dyn Communicator,
    checkpoints: &CheckpointDir,
    options: &RunOptions<'_>,
) -> Result<
    (
        Option<crate::engine::sim::SimulationState>,
        Option<ResumedHere>,
    ),
    RunError,
> {
    if !(options.resume || options.start.is_some()) {
        return Ok((None, None));
    }
    let mut resumed = None;
    let mut bytes = Vec::new();
    let mut problem = None;
    if comm.rank() == 0 {
        let read = if options.resume {
            checkpoints.latest().map(|(path, c, skipped)| {
                let state = c.simulation.clone();
                resumed = Some((path, skipped, c.plugins));
                state
            })
        } else {
            let path = options.start.unwrap_or(Path::new(""));
            crate::io::output::checkpoint::read(path).map(|c| c.simulation)
        };
        match read {
            Ok(state) => bytes = postcard::to_stdvec(&state).unwrap_or_default(),
            Err(e) => problem = Some(e),
        }
    }
    let [failed] = agree(comm, [problem.is_some()]);
    if let Some(e) = problem {
        return Err(e.into());
    }
    if failed {
        return Err(RunError::Ranks(
            "rank 0 could not read the checkpoint".into(),
        ));
    }
    let all = comm.all_to_all(vec![bytes; comm.size()]);
    let state = postcard::from_bytes(&all[0])
        .map_err(|e| RunError::Ranks(format!("the checkpoint sent by rank 0: {e}")))?;
    Ok((Some(state), resumed))
}

/// Gathers the run into rank 0's mirror (a collective call).
fn mirror<C: Communicator>(
    d: &Decomposed<C>,
    mirror: Option<&mut Simulation>,
    records: bool,
) -> Result<(), RunError> {
    let gathered = d.gather(records)?;
    if let (Some(m), Some(g)) = (mirror, gathered) {
        m.mirror(g.particles, g.stats, d.simulation(), g.contacts);
    }
    Ok(())
}
