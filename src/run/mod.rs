//! Running a scene to completion with its outputs: the job behind `tumble run`. The loop
//! steps the simulation and calls its plug-ins ([`Plugins`]): the [`Observer`]s, which read
//! the state (the outputs of every run are observers too, [`outputs`]), and the
//! [`Modifier`]s, which change it at named points of the step (factories and outlets,
//! [`flow`]). It names none of them.

pub mod analysis;
pub mod campaign;
pub mod coupling;
pub mod decomposed;
pub mod folder;
pub mod outputs;
pub mod plugins;
mod stepping;

pub use plugins::Plugins;

use crate::base::saved::SavedState;
use crate::engine::error::RunError;
use crate::features::modifier::Modifier;
use crate::features::observe::Sample;
use crate::features::observer::Lent;
use crate::features::observer::Observer;
use crate::features::plugin::RunContext;
use crate::io::output::cadence::CheckpointClock;
use crate::io::output::checkpoint::CheckpointDir;
use crate::io::scene::Scene;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Where a run stands, reported after every sample.
#[derive(Clone, Debug)]
pub struct Progress<'a> {
    pub step: u64,
    pub steps: u64,
    /// The step this invocation started from (0, or a resumed checkpoint's).
    pub first_step: u64,
    pub time: f64,
    pub duration: f64,
    /// Wall-clock seconds since this invocation started.
    pub elapsed: f64,
    pub sample: &'a Sample,
}

impl Progress<'_> {
    /// Steps per wall-clock second so far.
    pub fn steps_per_second(&self) -> f64 {
        (self.step - self.first_step) as f64 / self.elapsed.max(1e-9)
    }

    /// Estimated wall-clock seconds to the end.
    pub fn eta(&self) -> f64 {
        (self.steps - self.step) as f64 / self.steps_per_second().max(1e-9)
    }
}

/// What a finished (or stopped) run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// Steps taken by this invocation.
    pub steps: u64,
    pub particles: usize,
    pub wall_seconds: f64,
    pub neighbor_builds: u64,
    pub model: String,
    /// Where the run continued from (`--resume`), if it did.
    pub resumed_from: Option<PathBuf>,
    /// Why a newer checkpoint than `resumed_from` could not be used (damaged), if one was
    /// skipped.
    pub skipped_checkpoint: Option<String>,
    /// The checkpoint written when the run was stopped early (see [`RunOptions::stop`]).
    pub stopped: Option<PathBuf>,
    /// What the modifiers report ([`Modifier::report`]: a factory that fell behind its rate).
    pub flow: Vec<String>,
    /// Checkpoints this invocation wrote.
    pub checkpoints_written: u64,
    /// Wall-clock seconds it spent writing them (within `wall_seconds`).
    pub checkpoint_seconds: f64,
}

impl RunSummary {
    /// Particle-steps per wall-clock second.
    pub fn particle_steps_per_second(&self) -> f64 {
        self.steps as f64 * self.particles as f64 / self.wall_seconds.max(1e-9)
    }
}

/// How to run.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions<'a> {
    /// Threads (0 or 1: the calling thread). The results do not depend on it.
    pub threads: usize,
    /// Continue from the newest readable checkpoint in `OUT/checkpoints` instead of starting.
    pub resume: bool,
    /// When this becomes true (a signal handler sets it), the run stops at the end of the
    /// current step, writes a checkpoint and flushes every output.
    pub stop: Option<&'a AtomicBool>,
    /// Start from this checkpoint file's simulation and flow state (a run continued in a new
    /// folder, with its outputs fresh: the next interval of a wear campaign) instead of the
    /// scene's initial state. The scene's settings must match the state's, as for a resume;
    /// its walls' geometry may differ. Ignored with `resume`.
    pub start: Option<&'a Path>,
    /// Write a checkpoint at the last step too (a wear campaign's intervals continue from it).
    pub final_checkpoint: bool,
    /// The clock the checkpoint cadence reads (default: the wall clock). Only when
    /// checkpoints are written depends on it; a test plays a long run on a clock of its own.
    pub clock: Option<Clock<'a>>,
}

/// Seconds since the run began, as a [`RunOptions::clock`] tells them.
#[derive(Clone, Copy)]
pub struct Clock<'a>(pub &'a (dyn Fn() -> f64 + Sync));

impl std::fmt::Debug for Clock<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Clock(..)")
    }
}

impl RunOptions<'_> {
    /// Seconds since the run began on the cadence's clock, given `elapsed` wall-clock ones.
    pub(crate) fn cadence_seconds(&self, elapsed: f64) -> f64 {
        self.clock.map_or(elapsed, |c| (c.0)())
    }
}

/// Runs `scene` for its whole duration on `threads` threads (the results do not depend on
/// it), writing into `out`; see [`run_with`].
pub fn run(
    scene: &Scene,
    out: &Path,
    threads: usize,
    on_progress: impl FnMut(&Progress<'_>) + Send,
) -> Result<RunSummary, RunError> {
    let options = RunOptions {
        threads,
        ..RunOptions::default()
    };
    run_with(scene, out, &options, on_progress)
}

/// Watches a system without work input (no moving wall) for energy it cannot have: its
/// kinetic plus gravitational potential energy may only fall below the start's plus the
/// elastic energy stored in the starting overlaps ([`EnergyWatch::count_stored`]), give or
/// take the elastic energy of the contacts (not counted). A rise of more than
/// [`EnergyWatch::TOLERANCE`] of what the particles could release (their kinetic energy plus
/// the potential energy of their centroid above their lowest point, at the start, and at least
/// one radius of fall) is an integrator or time-step blow-up.
pub(crate) struct EnergyWatch {
    start: f64,
    scale: f64,
}

impl EnergyWatch {
    /// Share of the releasable energy that counts as growth.
    const TOLERANCE: f64 = 0.1;

    /// `None` when a wall moves (the drive does work).
    fn new(sim: &crate::engine::sim::Simulation) -> Option<Self> {
        let fixed = sim
            .walls()
            .iter()
            .all(|w| matches!(w.motion, crate::engine::kinematics::Motion::Fixed));
        let p = sim.particles();
        if !fixed || p.is_empty() {
            return None;
        }
        let g = sim.gravity();
        let m = p.total_mass();
        let height = |x: crate::Vec3| -g.normalize_or_zero().dot(x);
        let lowest = p
            .position
            .iter()
            .map(|&x| height(x))
            .fold(f64::INFINITY, f64::min);
        let fall = (height(p.centroid()) - lowest).max(p.max_radius());
        let start = Self::energy(sim);
        Some(Self {
            start,
            scale: p.kinetic_energy() + m * g.length() * fall,
        })
    }

    /// Adds to the start's energy, and to what the particles could release, the elastic
    /// energy stored in the contacts of the first step (a case that allows starting overlaps
    /// releases it as motion), estimated as the sum of
    /// `|F . n| dn` over the contacts: at least the stored energy `int_0^dn f(s) ds` of an
    /// elastic law whose force grows with the overlap (Hertz stores `F dn / 2.5`, a linear
    /// spring `F dn / 2`). Zero when nothing overlaps; nothing is added when the step kept no
    /// contacts.
    fn count_stored(&mut self, sim: &crate::engine::sim::Simulation) {
        use crate::engine::contact::kernel::Partner;
        let Some(contacts) = sim.contacts() else {
            return;
        };
        let x = &sim.particles().position;
        let r = &sim.particles().radius;
        let stored: f64 = contacts
            .iter()
            .map(|c| {
                let i = c.particle;
                let (to, overlap) = match c.partner {
                    Partner::Particle(j) => (x[j] - x[i], r[i] + r[j] - (x[j] - x[i]).length()),
                    Partner::Wall { point, .. } => (point - x[i], r[i] - (point - x[i]).length()),
                };
                c.force.dot(to.normalize_or_zero()).abs() * overlap.max(0.0)
            })
            .sum();
        self.start += stored;
        self.scale += stored;
    }

    fn energy(sim: &crate::engine::sim::Simulation) -> f64 {
        let p = sim.particles();
        p.kinetic_energy() - p.total_mass() * sim.gravity().dot(p.centroid())
    }

    fn check(&self, sim: &crate::engine::sim::Simulation) -> Result<(), RunError> {
        let growth = Self::energy(sim) - self.start;
        if growth > Self::TOLERANCE * self.scale {
            return Err(RunError::EnergyGrowth {
                growth,
                percent: 100.0 * growth / self.scale,
                scale: self.scale,
                step: sim.steps(),
                time: sim.time(),
            });
        }
        Ok(())
    }
}

/// Runs `scene` to its end, writing into `out`: `timeseries.csv` (+ `timeseries_columns.csv`),
/// `final.csv`, `case.toml` (a copy of the input) with `case_path.txt` (where it was), when
/// `vtk_every > 0` `vtk/particles_*.vtp` with `particles.pvd`, and when `[output]
/// checkpoint_every > 0` `checkpoints/step-*.tck` (the last two).
///
/// A resumed run (`options.resume`) continues bit for bit as if it had not stopped: the state
/// comes from the newest readable checkpoint, `timeseries.csv` is cut back to the rows written
/// by then and appended to, and the snapshot series goes on from the same index.
///
/// If the run stops on a blow-up, `final.csv` still receives the last state, for diagnosis,
/// and the checkpoints written before stay.
pub fn run_with(
    scene: &Scene,
    out: &Path,
    options: &RunOptions<'_>,
    on_progress: impl FnMut(&Progress<'_>) + Send,
) -> Result<RunSummary, RunError> {
    run_observed(
        scene,
        out,
        options,
        default_observers(scene, out, on_progress),
    )
}

/// The observers of every run, in the order the loop calls them: the overlap guard, the
/// timeseries, the health and energy watch (after the row, so that it shows), the progress
/// report, the plug-ins' observers (`crate::features`: the liner loads, the collision-energy
/// spectra, ...), the VTK snapshots (when `vtk_every > 0`, with the cell data the plug-ins
/// lend drawn on the mesh walls), the contact network (when `contact_network_every > 0`) and
/// `final.csv`.
pub fn default_observers<'a>(
    scene: &Scene,
    out: &Path,
    on_progress: impl FnMut(&Progress<'_>) + Send + 'a,
) -> Vec<Box<dyn Observer + Send + 'a>> {
    default_observers_sharing(scene, out, on_progress).0
}

/// The observers of a run, in the order the loop calls them.
pub type ObserverList<'a> = Vec<Box<dyn Observer + Send + 'a>>;

/// [`default_observers`], and what their plug-ins lend ([`Observer::lends`]), for a caller
/// that reads it in memory after the run (a wear campaign's interval, its liner loads).
pub fn default_observers_sharing<'a>(
    scene: &Scene,
    out: &Path,
    on_progress: impl FnMut(&Progress<'_>) + Send + 'a,
) -> (ObserverList<'a>, Vec<Arc<dyn Lent>>) {
    let mut list: ObserverList<'a> = vec![
        Box::new(outputs::OverlapGuard::new(scene.max_overlap_ratio)),
        Box::new(outputs::Timeseries::new(out)),
        Box::new(outputs::Watch::new(!scene.plugins.iter().any(|p| p.open()))),
        Box::new(outputs::ProgressReport::new(scene.duration, on_progress)),
    ];
    let plugged: Vec<_> = scene
        .plugins
        .iter()
        .filter_map(|p| p.observer(&run_context(scene, out)))
        .collect();
    let lent: Vec<Arc<dyn Lent>> = plugged.iter().filter_map(|o| o.lends()).collect();
    list.extend(plugged);
    if scene.vtk_every > 0 {
        list.push(Box::new(outputs::Snapshots::new(
            out,
            scene.vtk_every,
            lent.clone(),
        )));
    }
    if scene.contact_network_every > 0 {
        let every = scene.vtk_every * scene.contact_network_every;
        list.push(Box::new(outputs::ContactNetwork::new(out, every)));
    }
    let materials = scene.materials.iter().map(|m| m.name.clone()).collect();
    list.push(Box::new(outputs::FinalState::new(out, materials)));
    (list, lent)
}

/// The modifiers of every run, in the order the loop calls them: the plug-ins' (the
/// factories and outlets with `[[factory]]` or `[[outlet]]`, the media wear, ...).
pub fn default_modifiers<'a>(scene: &Scene, out: &Path) -> Vec<Box<dyn Modifier + Send + 'a>> {
    let run = run_context(scene, out);
    scene
        .plugins
        .iter()
        .filter_map(|p| p.modifier(&run))
        .collect()
}

/// What the plug-ins' observers and modifiers of a run of `scene` into `out` are made for.
fn run_context<'a>(scene: &'a Scene, out: &'a Path) -> RunContext<'a> {
    RunContext {
        out,
        walls: &scene.walls,
    }
}

/// [`run_with`] with these observers (for instance [`default_observers`] and the caller's
/// own) and the scene's [`default_modifiers`]: each gets every step, its part of each
/// checkpoint, and the end of the run however it ends.
pub fn run_observed(
    scene: &Scene,
    out: &Path,
    options: &RunOptions<'_>,
    observers: Vec<Box<dyn Observer + Send + '_>>,
) -> Result<RunSummary, RunError> {
    let plugins = Plugins {
        observers,
        modifiers: default_modifiers(scene, out),
    };
    run_plugged(scene, out, options, plugins)
}

/// Where a run starts: the plug-ins' saved states (of the checkpoint it resumes or starts
/// from), and for a resume where it continued from.
struct Start {
    saved: Option<SavedState>,
    resumed: Option<Resumed>,
}

/// Restores `sim` from the newest readable checkpoint (`options.resume`) or from
/// `options.start`'s, if asked.
fn starting_point(
    sim: &mut crate::engine::sim::Simulation,
    checkpoints: &CheckpointDir,
    options: &RunOptions<'_>,
) -> Result<Start, RunError> {
    if options.resume {
        let (path, checkpoint, skipped) = checkpoints.latest()?;
        sim.restore_state(checkpoint.simulation)?;
        return Ok(Start {
            saved: Some(checkpoint.plugins),
            resumed: Some((path, skipped)),
        });
    }
    let mut saved = None;
    if let Some(path) = options.start {
        let checkpoint = crate::io::output::checkpoint::read(path)?;
        sim.restore_state(checkpoint.simulation)?;
        saved = Some(checkpoint.plugins);
    }
    Ok(Start {
        saved,
        resumed: None,
    })
}

/// [`run_with`] with these plug-ins.
pub fn run_plugged(
    scene: &Scene,
    out: &Path,
    options: &RunOptions<'_>,
    mut plugins: Plugins<'_>,
) -> Result<RunSummary, RunError> {
    let mut sim = scene.simulation()?;
    sim.set_threads(options.threads)
        .map_err(|e| RunError::io(out, std::io::Error::other(e.to_string())))?;
    let checkpoints = CheckpointDir::new(out);
    let start = starting_point(&mut sim, &checkpoints, options)?;
    if let Some(saved) = &start.saved {
        saved.check_known(plugins.names())?;
    }
    // Once there is a state to start from: a failed resume writes nothing.
    std::fs::create_dir_all(out).map_err(|e| RunError::io(out, e))?;
    copy_case(scene, out)?;
    let resumed = start.resumed.as_ref().and(start.saved.as_ref());
    plugins.begin(&sim, start.saved.as_ref(), resumed)?;
    let outcome = sim.with_threads(|sim| {
        let mut whole = stepping::Whole(sim);
        stepping::run_loop(&mut whole, scene, options, Some(&mut plugins), &checkpoints)
    });
    plugins.end(&sim)?;
    let outcome = outcome?;
    if let Some(e) = outcome.failure {
        return Err(e);
    }
    let particles = sim.particles().len();
    let times = (outcome.first_step, outcome.wall_seconds);
    Ok(summary(
        &sim,
        particles,
        times,
        start.resumed,
        (outcome.stopped, &outcome.timer),
        plugins.reports(),
    ))
}

/// Where a resumed run continued from, and why a newer checkpoint was skipped, if one was.
pub(crate) type Resumed = (
    std::path::PathBuf,
    Option<crate::io::output::checkpoint::CheckpointError>,
);

/// The summary of an invocation that ran `sim` (of `particles` in all) from step
/// `first_step` for `wall_seconds`.
pub(crate) fn summary(
    sim: &crate::engine::sim::Simulation,
    particles: usize,
    (first_step, wall_seconds): (u64, f64),
    resumed: Option<Resumed>,
    (stopped, timer): (Option<std::path::PathBuf>, &CheckpointClock),
    flow: Vec<String>,
) -> RunSummary {
    RunSummary {
        steps: sim.steps() - first_step,
        particles,
        wall_seconds,
        neighbor_builds: sim.neighbor_builds(),
        model: sim.model_description(),
        skipped_checkpoint: resumed
            .as_ref()
            .and_then(|r| r.1.as_ref().map(|e| e.to_string())),
        resumed_from: resumed.map(|r| r.0),
        stopped,
        flow,
        checkpoints_written: timer.written,
        checkpoint_seconds: timer.seconds,
    }
}

/// `case.toml`, the text the scene was built from (for a scene made from edited text, the
/// edited text), and `case_path.txt`, where its case file is (so that `tumble analyze` can
/// resolve the paths it names).
fn copy_case(scene: &Scene, out: &Path) -> Result<(), RunError> {
    crate::base::files::write_atomic(&out.join("case.toml"), scene.source_text.as_bytes())
        .map_err(|e| RunError::io(out.join("case.toml"), e))?;
    if let Ok(path) = std::fs::canonicalize(&scene.source) {
        let line = format!("{}\n", path.display());
        crate::base::files::write_atomic(&out.join("case_path.txt"), line.as_bytes())
            .map_err(|e| RunError::io(out.join("case_path.txt"), e))?;
    }
    Ok(())
}
