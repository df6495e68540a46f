//! The liner-loads observer: per-triangle loads of the chosen mesh walls over each window,
//! written as `liner/<wall>_<K>.csv` when window `K` ends (and, so far, at checkpoints and at
//! the run's end), and lent to the snapshots as the mesh walls' cell data.

use crate::base::saved::SavedState;
use crate::engine::error::RunError;
use crate::engine::sim::Simulation;
use crate::features::liner::{LinerLoads, LinerSpec};
use crate::features::observer::{Observer, StepInfo, in_window};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The loads, shared with the snapshots that draw them.
pub type SharedLoads = Arc<Mutex<LinerLoads>>;

pub struct Liner {
    dir: PathBuf,
    spec: LinerSpec,
    loads: SharedLoads,
    /// The window being summed (0, 1, ...).
    window: u64,
    /// The time step (the time of step `k` is `k dt`).
    dt: f64,
}

impl Liner {
    pub fn new(out: &Path, spec: LinerSpec, loads: SharedLoads, dt: f64) -> Self {
        Self {
            dir: out.join("liner"),
            spec,
            loads,
            window: 0,
            dt,
        }
    }

    /// Window `k`'s span `(start, end]`.
    fn span(&self, k: u64) -> (f64, f64) {
        match self.spec.every {
            Some(e) => {
                let start = self.spec.from + k as f64 * e;
                (start, (start + e).min(self.spec.to))
            }
            None => (self.spec.from, self.spec.to),
        }
    }

    /// Whether step `step` counts for the window being summed ([`in_window`]).
    fn counts(&self, step: u64) -> bool {
        in_window(step, self.dt, (self.span(self.window).0, self.spec.to))
    }

    fn write(&self, loads: &LinerLoads) -> Result<(), RunError> {
        let (from, to) = self.span(self.window);
        std::fs::create_dir_all(&self.dir).map_err(|e| RunError::io(&self.dir, e))?;
        for (k, f) in loads.facets.iter().enumerate() {
            let path = self.dir.join(format!("{}_{}.csv", f.name, self.window));
            crate::base::files::write_atomic(&path, loads.csv(k, from, to).as_bytes())
                .map_err(|e| RunError::io(&path, e))?;
        }
        Ok(())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, LinerLoads> {
        // A panic elsewhere cannot leave the sums half-updated in a way that matters here.
        self.loads.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// The layout of the liner loads' saved state: the sums, and the window being summed.
const LINER_STATE: u32 = 1;

impl Observer for Liner {
    fn name(&self) -> &'static str {
        "liner_loads"
    }

    fn needs_state(&self, step: u64) -> bool {
        self.counts(step)
    }

    fn begin(&mut self, _: &Simulation, resumed: Option<&SavedState>) -> Result<(), RunError> {
        let saved: Option<(crate::features::liner::LinerState, u64)> = match resumed {
            Some(s) => s.get(self.name(), LINER_STATE)?,
            None => None,
        };
        if let Some((state, window)) = saved {
            self.window = window;
            let restored = self.lock().restore(&state);
            restored.map_err(|e| RunError::io(&self.dir, std::io::Error::other(e)))?;
        }
        Ok(())
    }

    fn needs_contacts(&self, step: u64) -> bool {
        self.counts(step)
    }

    fn after_step(&mut self, sim: &Simulation, info: &StepInfo<'_>) -> Result<(), RunError> {
        if !self.counts(info.step) {
            return Ok(());
        }
        let end = self.span(self.window).1;
        let mut loads = self.loads.lock().unwrap_or_else(|e| e.into_inner());
        loads.add_step(sim, info.step);
        if (info.step as f64 + 0.5) * self.dt >= end {
            self.write(&loads)?;
            if end < self.spec.to {
                loads.reset();
                self.window += 1;
            }
        }
        Ok(())
    }

    fn save(&mut self, state: &mut SavedState) -> Result<(), RunError> {
        let loads = self.lock();
        if loads.steps > 0 {
            self.write(&loads)?;
        }
        state.put(self.name(), LINER_STATE, &(loads.state(), self.window))?;
        Ok(())
    }

    fn end(&mut self, _: &Simulation) -> Result<(), RunError> {
        let loads = self.lock();
        if loads.steps > 0 {
            self.write(&loads)?;
        }
        Ok(())
    }
}
