//! The collision-energy spectra observer ([`crate::spectra`]): counts the collisions that
//! begin at each step of its window and writes `spectra/impacts.csv` and
//! `spectra/summary.csv` when the window ends (and, so far, at checkpoints and at the run's
//! end).

use super::observer::{Observer, StepInfo, in_window};
use crate::error::RunError;
use crate::output::checkpoint::SavedState;
use crate::sim::Simulation;
use crate::spectra::{Spectra, SpectraSpec};
use std::path::{Path, PathBuf};

pub struct ImpactSpectra {
    dir: PathBuf,
    spec: SpectraSpec,
    spectra: Spectra,
}

impl ImpactSpectra {
    pub fn new(out: &Path, spec: SpectraSpec, spectra: Spectra) -> Self {
        Self {
            dir: out.join("spectra"),
            spec,
            spectra,
        }
    }

    /// Whether step `step` counts ([`in_window`], the step length the spectra's).
    fn counts(&self, step: u64) -> bool {
        in_window(step, self.spectra.dt, (self.spec.from, self.spec.to))
    }

    fn write(&self) -> Result<(), RunError> {
        std::fs::create_dir_all(&self.dir).map_err(|e| RunError::io(&self.dir, e))?;
        let (from, to) = (self.spec.from, self.spec.to);
        let files = [
            ("impacts.csv", self.spectra.csv(from, to)),
            ("summary.csv", self.spectra.summary()),
        ];
        for (name, text) in files {
            let path = self.dir.join(name);
            crate::output::write_atomic(&path, text.as_bytes())
                .map_err(|e| RunError::io(&path, e))?;
        }
        Ok(())
    }
}

/// The layout of the spectra's saved state.
const SPECTRA_STATE: u32 = 1;

impl Observer for ImpactSpectra {
    fn name(&self) -> &'static str {
        "impact_spectra"
    }

    fn needs_state(&self, step: u64) -> bool {
        self.counts(step)
    }

    fn begin(&mut self, _: &Simulation, resumed: Option<&SavedState>) -> Result<(), RunError> {
        let saved: Option<crate::spectra::SpectraState> = match resumed {
            Some(s) => s.get(self.name(), SPECTRA_STATE)?,
            None => None,
        };
        if let Some(state) = saved {
            self.spectra.restore(&state);
        }
        Ok(())
    }

    /// The window's steps, and the step before its first: a contact that begins at the
    /// window's first step is told from one that goes on only if the flags of the step before
    /// went through a rebuild or a reordering with their pairs.
    fn needs_contacts(&self, step: u64) -> bool {
        self.counts(step) || self.counts(step + 1)
    }

    fn after_step(&mut self, sim: &Simulation, info: &StepInfo<'_>) -> Result<(), RunError> {
        if !self.counts(info.step) {
            return Ok(());
        }
        self.spectra.add_step(sim);
        if !self.counts(info.step + 1) {
            self.write()?;
        }
        Ok(())
    }

    fn save(&mut self, state: &mut SavedState) -> Result<(), RunError> {
        if self.spectra.steps > 0 {
            self.write()?;
        }
        state.put(self.name(), SPECTRA_STATE, &self.spectra.state())?;
        Ok(())
    }

    fn end(&mut self, _: &Simulation) -> Result<(), RunError> {
        if self.spectra.steps > 0 {
            self.write()?;
        }
        Ok(())
    }
}
