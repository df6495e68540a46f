//! The run loop of a run split across ranks (issue 26, docs/parallel.md): every rank steps
//! its slab of the run ([`Decomposed`]); rank 0 gathers the whole run into a mirror, a
//! simulation of the scene, at the steps its observers read, calls them, and writes the
//! checkpoints. The other ranks have no observers. Every decision that changes what the ranks
//! do next (contact records, a gather, a stop, an error) is agreed by a collective call, so
//! they all make the same calls in the same order.

use super::observer::{Observer, StepInfo};
use super::plugins::Plugins;
use super::{RunOptions, RunSummary, copy_case, summary};
use crate::error::RunError;
use crate::observe;
use crate::output::cadence::CheckpointClock;
use crate::output::checkpoint::{CheckpointDir, SavedState};
use crate::parallel::{Communicator, DecompError, Decomposed};
use crate::scene::Scene;
use crate::sim::Simulation;
use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::Instant;

impl From<DecompError> for RunError {
    fn from(e: DecompError) -> Self {
        RunError::Ranks(e.to_string())
    }
}

/// Rank 0's side: the plug-ins and the mirror they read.
struct Root<'o> {
    plugins: Plugins<'o>,
    mirror: Simulation,
}

/// Runs `scene` split across the ranks of `comm` (the same call on every rank), writing into
/// `out` from rank 0; `observers` are rank 0's (the other ranks' are ignored). The outputs
/// are the same bits for any number of ranks, and a checkpoint written on N ranks resumes on
/// any number. A case that sorts nothing (`[neighbor] sort_interval = 0`, or fewer than 1024
/// particles by default) gives those of one undivided run; a larger one orders its particles
/// along a Morton curve at each rebuild (docs/parallel.md), so its bits differ from the
/// undivided run's, which sorts differently. A modifier that does not run across ranks
/// ([`super::Ranks::Undivided`]: the factories and outlets, `[[factory]]`, `[[outlet]]`) is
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
    let (mut d, mut root, resumed) = prepare(scene, out, options, comm, plugins, &checkpoints)?;
    let steps = scene.steps();
    let first_step = d.simulation().steps();
    let roles = scene.roles();
    let clock = Instant::now();
    let mut stopped = None;
    let mut failure: Option<RunError> = None;
    let mut timer = CheckpointClock::new(scene.checkpoint);
    for step in first_step + 1..=steps {
        // Decided on rank 0 (the observers' needs, its clock's checkpoints) or on any rank (a
        // signal), agreed by all.
        let stop = options.stop.is_some_and(|s| s.load(Ordering::Relaxed));
        let now = options.cadence_seconds(clock.elapsed().as_secs_f64());
        let due = root.is_some() && timer.due(step, now, step - first_step, steps - step);
        let records = root
            .as_ref()
            .is_some_and(|r| r.plugins.needs_contacts(step));
        let state = root.as_ref().is_some_and(|r| r.plugins.needs_state(step));
        let [records, state, stop, due, failed] = agree(
            d.communicator(),
            [records, state, stop, due, failure.is_some()],
        );
        if failed {
            break;
        }
        d.set_contact_records(records);
        d.step()?;
        let output = step % scene.output_every == 0 || step == steps;
        let checkpoint = due || (options.final_checkpoint && step == steps) || stop;
        let overlap = d.simulation().contact_stats().max_overlap_ratio > scene.max_overlap_ratio;
        let [overlap] = agree(d.communicator(), [overlap]);
        if records || state || output || checkpoint || overlap || step == steps {
            mirror(&d, root.as_mut(), records)?;
        } else if let Some(r) = root.as_mut() {
            r.mirror.set_clock_from(d.simulation());
        }
        if let Some(r) = root.as_mut() {
            let info_sample = output.then(|| observe::sample(&r.mirror, &roles));
            let info = StepInfo {
                step,
                steps,
                first_step,
                elapsed: clock.elapsed().as_secs_f64(),
                sample: info_sample.as_ref(),
            };
            if let Err(e) = r.plugins.after_step(&mut r.mirror, &info) {
                failure = Some(e);
            }
        }
        if checkpoint && failure.is_none() {
            let began = options.cadence_seconds(clock.elapsed().as_secs_f64());
            match save(&d, root.as_mut(), &checkpoints, step) {
                Ok(path) => stopped = path.filter(|_| stop),
                Err(e) => failure = Some(e),
            }
            timer.wrote(
                began,
                options.cadence_seconds(clock.elapsed().as_secs_f64()),
            );
        }
        if stop {
            break; // on every rank at once: the flag was agreed
        }
    }
    let [failed] = agree(d.communicator(), [failure.is_some()]);
    let wall_seconds = clock.elapsed().as_secs_f64();
    mirror(&d, root.as_mut(), false)?;
    if let Some(r) = root.as_mut() {
        r.plugins.end(&r.mirror)?;
    }
    if let Some(e) = failure {
        return Err(e);
    }
    if failed {
        return Err(RunError::Ranks(
            "rank 0 stopped the run (its message says why)".into(),
        ));
    }
    let times = (first_step, wall_seconds);
    Ok(finished(
        &d,
        root.as_ref(),
        times,
        resumed,
        (stopped, &timer),
    ))
}

/// The summary of a split run that went from step `first_step` for `wall_seconds`.
fn finished<C: Communicator>(
    d: &Decomposed<C>,
    root: Option<&Root<'_>>,
    (first_step, wall_seconds): (u64, f64),
    resumed: Option<ResumedHere>,
    stopped: (Option<std::path::PathBuf>, &CheckpointClock),
) -> RunSummary {
    let sim = d.simulation();
    let local = sim.particles().len();
    let particles = root.map_or(local, |r| r.mirror.particles().len());
    let reports = root.map_or(Vec::new(), |r| r.plugins.reports());
    let resumed = resumed.map(|(path, skipped, _)| (path, skipped));
    let times = (first_step, wall_seconds);
    summary(sim, particles, times, resumed, stopped, reports)
}

/// What a split run starts with: every rank's part of the state it starts from, rank 0's
/// plug-ins begun on the mirror, and on rank 0 where a resume continued from.
type Prepared<'o, C> = (Decomposed<C>, Option<Root<'o>>, Option<ResumedHere>);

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
    let mut root = match root {
        true => Some(Root {
            plugins,
            mirror: scene.simulation()?,
        }),
        false => None,
    };
    mirror(&d, root.as_mut(), false)?;
    if let Some(r) = root.as_mut() {
        let saved = resumed.as_ref().map(|r| &r.2);
        if let Some(s) = saved {
            s.check_known(r.plugins.names())?;
        }
        r.plugins.begin(&r.mirror, saved, saved)?;
    }
    Ok((d, root, resumed))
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
    Option<crate::output::checkpoint::CheckpointError>,
    SavedState,
);

/// The state to start from (`--resume`: the newest readable checkpoint; `start`: that file's),
/// read by rank 0 and sent to every rank, and, on rank 0, where the outputs stood.
fn starting_state(
    comm: &dyn Communicator,
    checkpoints: &CheckpointDir,
    options: &RunOptions<'_>,
) -> Result<(Option<crate::sim::SimulationState>, Option<ResumedHere>), RunError> {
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
            crate::output::checkpoint::read(path).map(|c| c.simulation)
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
    root: Option<&mut Root<'_>>,
    records: bool,
) -> Result<(), RunError> {
    let gathered = d.gather(records)?;
    if let (Some(r), Some(g)) = (root, gathered) {
        r.mirror
            .mirror(g.particles, g.stats, d.simulation(), g.contacts);
    }
    Ok(())
}

/// Writes a checkpoint from rank 0 (a collective call): the whole run's state and the
/// observers' parts. Returns its path on rank 0.
fn save<C: Communicator>(
    d: &Decomposed<C>,
    root: Option<&mut Root<'_>>,
    checkpoints: &CheckpointDir,
    step: u64,
) -> Result<Option<std::path::PathBuf>, RunError> {
    // The collective gather first, so that a problem on rank 0 cannot leave the others
    // waiting in it; it installs the whole run into the mirror.
    let Some(r) = root else {
        d.checkpoint(None)?;
        return Ok(None);
    };
    let Some(simulation) = d.checkpoint(Some(&mut r.mirror))? else {
        return Err(RunError::Ranks("rank 0 holds no checkpoint".into()));
    };
    r.mirror.check_health()?;
    let checkpoint = r.plugins.checkpoint(simulation)?;
    let path = checkpoints.save(step, &checkpoint)?;
    r.plugins.checkpointed()?;
    Ok(Some(path))
}
