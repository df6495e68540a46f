//! `[impact_spectra]`: the collision-energy spectra observer ([`crate::features::spectra`]). It counts
//! the collisions that begin at each step of its window and writes `spectra/impacts.csv` and
//! `spectra/summary.csv` when the window ends (and, so far, at checkpoints and at the run's
//! end).

use crate::features::plugin::RunContext;
use crate::features::{Configured, Kind, Read};
use crate::base::section::{KeyType, Section, SectionInfo, SectionKey};
use crate::base::section::Fallback;
use crate::engine::error::RunError;
use crate::base::saved::SavedState;
use crate::features::observer::{Observer, StepInfo, in_window};
use crate::io::scene::Scene;
use crate::engine::sim::Simulation;
use crate::features::spectra::{Spectra, SpectraSpec};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The kind: `[impact_spectra]`.
pub const KIND: Kind = Kind {
    sections: &[SectionInfo {
        name: "impact_spectra",
        summary: "Collision-energy spectra ([`liners.md`](liners.md#collision-energy-spectra) \
                  defines them): `spectra/impacts.csv` and `spectra/summary.csv`.",
        keys: &[
            SectionKey::window_from("start of the counting"),
            SectionKey::window_to("end of the counting"),
            SectionKey {
                name: "bins_per_decade",
                kind: KeyType::Whole {
                    default: Fallback::Value(5.0),
                    min: 1,
                    max: 100,
                },
                unit: "-",
                doc: "logarithmic energy bins per decade",
            },
        ],
    }],
    many: false,
    read: Read::Scene(read),
    absent: None,
};

/// The spectra a scene asks for.
#[derive(Clone, Debug)]
struct Asked {
    spec: SpectraSpec,
    kinds: Vec<crate::features::spectra::WallKinds>,
    dt: f64,
}

fn read(section: &mut Section<'_>, scene: &Scene) -> Option<Arc<dyn Configured>> {
    let (from, to) = section.window()?;
    let bins = section.whole("bins_per_decade")?;
    Some(Arc::new(Asked {
        spec: SpectraSpec {
            from,
            to,
            bins_per_decade: u32::try_from(bins).ok()?,
        },
        kinds: crate::features::spectra::classify(&scene.walls, &scene.shell_walls),
        dt: scene.dt,
    }))
}

impl Configured for Asked {
    fn describe(&self) -> String {
        format!(
            "collision spectra: t in ({}, {}] s, {} bins per decade",
            self.spec.from, self.spec.to, self.spec.bins_per_decade
        )
    }

    fn in_window(&self, from: f64, to: f64) -> Option<Arc<dyn Configured>> {
        let mut s = self.clone();
        (s.spec.from, s.spec.to) = (from, to);
        Some(Arc::new(s))
    }

    fn observer(&self, run: &RunContext<'_>) -> Option<Box<dyn Observer + Send>> {
        let spectra = Spectra::new(self.kinds.clone(), self.spec.bins_per_decade, self.dt);
        Some(Box::new(ImpactSpectra::new(
            run.out,
            self.spec.clone(),
            spectra,
        )))
    }
}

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
        let (from, to) = (self.spec.from, self.spec.to);
        let files = [
            ("impacts.csv", self.spectra.csv(from, to)),
            ("summary.csv", self.spectra.summary()),
        ];
        Ok(crate::base::files::write_files(&self.dir, files)?)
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
        let saved: Option<crate::features::spectra::SpectraState> =
            SavedState::of(resumed, self.name(), SPECTRA_STATE)?;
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
