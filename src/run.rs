//! Running a scene to completion with its outputs: the job behind `tumble run`.

use crate::error::RunError;
use crate::observe::{self, Sample};
use crate::output::csv::{TimeseriesWriter, write_particles};
use crate::output::vtk::SnapshotSeries;
use crate::scene::Scene;
use std::path::Path;
use std::time::Instant;

/// Where a run stands, reported after every sample.
#[derive(Clone, Debug)]
pub struct Progress<'a> {
    pub step: u64,
    pub steps: u64,
    pub time: f64,
    pub duration: f64,
    /// Wall-clock seconds since the start.
    pub elapsed: f64,
    pub sample: &'a Sample,
}

impl Progress<'_> {
    /// Steps per wall-clock second so far.
    pub fn steps_per_second(&self) -> f64 {
        self.step as f64 / self.elapsed.max(1e-9)
    }

    /// Estimated wall-clock seconds to the end.
    pub fn eta(&self) -> f64 {
        (self.steps - self.step) as f64 / self.steps_per_second().max(1e-9)
    }
}

/// What a finished run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    pub steps: u64,
    pub particles: usize,
    pub wall_seconds: f64,
    pub neighbor_builds: u64,
    pub model: String,
}

impl RunSummary {
    /// Particle-steps per wall-clock second.
    pub fn particle_steps_per_second(&self) -> f64 {
        self.steps as f64 * self.particles as f64 / self.wall_seconds.max(1e-9)
    }
}

/// Runs `scene` for its whole duration on `threads` threads (the results do not depend on
/// it), writing into `out`:
/// `timeseries.csv` (+ `timeseries_columns.csv`), `final.csv`, `case.toml` (a copy of the
/// input) with `case_path.txt` (where it was), and, when `vtk_every > 0`, `vtk/particles_*.vtp` with `particles.pvd`.
///
/// If the run stops on a blow-up, `final.csv` still receives the last state, for diagnosis.
pub fn run(
    scene: &Scene,
    out: &Path,
    threads: usize,
    mut on_progress: impl FnMut(&Progress<'_>) + Send,
) -> Result<RunSummary, RunError> {
    std::fs::create_dir_all(out).map_err(|e| RunError::io(out, e))?;
    if let Ok(text) = std::fs::read(&scene.source) {
        crate::output::write_atomic(&out.join("case.toml"), &text)
            .map_err(|e| RunError::io(out.join("case.toml"), e))?;
        // Where the case file was, so that `tumble analyze` can resolve the paths it names.
        if let Ok(path) = std::fs::canonicalize(&scene.source) {
            let line = format!("{}\n", path.display());
            crate::output::write_atomic(&out.join("case_path.txt"), line.as_bytes())
                .map_err(|e| RunError::io(out.join("case_path.txt"), e))?;
        }
    }
    let mut sim = scene.simulation()?;
    sim.set_threads(threads)
        .map_err(|e| RunError::io(out, std::io::Error::other(e.to_string())))?;
    let mut series =
        TimeseriesWriter::create(out, sim.walls()).map_err(|e| RunError::io(out, e))?;
    let mut snapshots = if scene.vtk_every > 0 {
        let mut s = SnapshotSeries::create(out).map_err(|e| RunError::io(out, e))?;
        s.write(sim.particles(), sim.walls(), 0.0)
            .map_err(|e| RunError::io(out.join("vtk"), e))?;
        Some(s)
    } else {
        None
    };
    let steps = scene.steps();
    let roles = scene.roles();
    let start = Instant::now();
    let final_path = out.join("final.csv");
    let result = sim.with_threads(|sim| -> Result<(), RunError> {
        for step in 1..=steps {
            sim.step();
            if sim.contact_stats().max_overlap_ratio > scene.max_overlap_ratio {
                sim.check_health()?;
            }
            if step % scene.output_every == 0 || step == steps {
                let sample = observe::sample(sim, &roles);
                series
                    .write(&sample)
                    .map_err(|e| RunError::io(series.path(), e))?;
                sim.check_health()?;
                on_progress(&Progress {
                    step,
                    steps,
                    time: sim.time(),
                    duration: scene.duration,
                    elapsed: start.elapsed().as_secs_f64(),
                    sample: &sample,
                });
            }
            if let Some(s) = snapshots.as_mut()
                && step % scene.vtk_every == 0
            {
                s.write(sim.particles(), sim.walls(), sim.time())
                    .map_err(|e| RunError::io(out.join("vtk"), e))?;
            }
        }
        Ok(())
    });
    let wall_seconds = start.elapsed().as_secs_f64();
    write_particles(&final_path, sim.particles()).map_err(|e| RunError::io(&final_path, e))?;
    result?;
    Ok(RunSummary {
        steps,
        particles: sim.particles().len(),
        wall_seconds,
        neighbor_builds: sim.neighbor_builds(),
        model: sim.model_description(),
    })
}
