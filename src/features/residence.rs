//! `[residence_time]`: the time each particle spends in each region of the case
//! ([`super::zones`]) over a window, summed over its visits, and its histogram per region and
//! material. `regions/residence.csv` holds the histograms, `regions/residence_particles.csv`
//! each particle's time in each region it entered (a particle removed by an outlet keeps its
//! rows), and `regions/residence.png` plots the histograms. A particle's record holds only
//! the regions it entered, so a grid of many cells costs memory for the cells each particle
//! crossed, not for every cell.

use super::zones::{self, Zones};
use super::{Configured, Kind, Read};
use crate::features::plugin::RunContext;
use crate::base::section::{KeyType, Section, SectionInfo, SectionKey};
use crate::base::section::Fallback;
use crate::engine::error::RunError;
use crate::base::saved::SavedState;
use crate::features::observer::{Observer, StepInfo, in_window};
use crate::io::scene::Scene;
use crate::engine::sim::Simulation;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

/// The kind: `[residence_time]`.
pub const KIND: Kind = Kind {
    sections: &[SectionInfo {
        name: "residence_time",
        summary: "The time each particle spends in each region over a window, summed over its \
                  visits (a step counts when the particle's centre is in the region at its end), \
                  as a histogram per region and material (`regions/residence.csv`, \
                  `regions/residence.png`), and each particle's time in each region it entered \
                  (`regions/residence_particles.csv`: `id, material, region, time`).",
        keys: &[
            SectionKey {
                name: "regions",
                kind: KeyType::Tables {
                    default: Fallback::Required,
                    what: zones::WHAT,
                },
                unit: "m, degrees",
                doc: "the regions (a particle is in one when its centre is)",
            },
            SectionKey::window_from("start of the window"),
            SectionKey::window_to("end of the window"),
            SectionKey {
                name: "bins",
                kind: KeyType::Whole {
                    default: Fallback::Value(20.0),
                    min: 1,
                    max: 10000,
                },
                unit: "-",
                doc: "bins of the histograms, equal, from 0 to the window's length",
            },
        ],
    }],
    many: false,
    read: Read::Scene(read),
    absent: None,
};

#[derive(Clone, Debug)]
struct Asked {
    zones: Zones,
    window: (f64, f64),
    bins: usize,
    dt: f64,
    materials: Vec<String>,
}

fn read(section: &mut Section<'_>, scene: &Scene) -> Option<Arc<dyn Configured>> {
    let zones = zones::read(section, "regions", scene.gravity);
    let bins = section.whole("bins");
    let window = section.window()?;
    Some(Arc::new(Asked {
        zones: zones?,
        window,
        bins: usize::try_from(bins?).ok()?,
        dt: scene.dt,
        materials: scene.materials.iter().map(|m| m.name.clone()).collect(),
    }))
}

impl Configured for Asked {
    fn describe(&self) -> String {
        format!(
            "residence time: {} region{}, t in ({}, {}] s, {} bins",
            self.zones.len(),
            if self.zones.len() == 1 { "" } else { "s" },
            self.window.0,
            self.window.1,
            self.bins
        )
    }

    fn observer(&self, run: &RunContext<'_>) -> Option<Box<dyn Observer + Send>> {
        Some(Box::new(Residence {
            asked: self.clone(),
            dir: run.out.join("regions"),
            particles: BTreeMap::new(),
        }))
    }
}

/// One particle's record: its material and its steps in each region it entered, by region.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Visits {
    material: u16,
    steps: BTreeMap<u32, u64>,
}

struct Residence {
    asked: Asked,
    dir: PathBuf,
    /// By particle id.
    particles: BTreeMap<u64, Visits>,
}

/// The layout of its saved state (2: each particle's regions sparse; 1 held every region).
const STATE: u32 = 2;

impl Residence {
    fn counts(&self, step: u64) -> bool {
        in_window(step, self.asked.dt, self.asked.window)
    }

    fn add_step(&mut self, sim: &Simulation) {
        let p = sim.particles();
        for k in 0..p.len() {
            self.asked.zones.each_holding(p.position[k], |z| {
                let visits = self.particles.entry(p.id[k]).or_insert_with(|| Visits {
                    material: p.material[k],
                    steps: BTreeMap::new(),
                });
                *visits.steps.entry(z as u32).or_insert(0) += 1;
            });
        }
    }

    /// Edge `b` of the histograms' bins, s.
    fn edge(&self, b: usize) -> f64 {
        let (from, to) = self.asked.window;
        b as f64 * (to - from) / self.asked.bins as f64
    }

    /// `(region, material) -> particles per bin` of the particles that entered the region.
    fn histograms(&self) -> BTreeMap<(usize, u16), Vec<u64>> {
        let (from, to) = self.asked.window;
        let bins = self.asked.bins;
        let mut h: BTreeMap<(usize, u16), Vec<u64>> = BTreeMap::new();
        for v in self.particles.values() {
            for (&z, &steps) in &v.steps {
                let time = steps as f64 * self.asked.dt;
                let bin = ((time * bins as f64 / (to - from)) as usize).min(bins - 1);
                h.entry((z as usize, v.material))
                    .or_insert_with(|| vec![0; bins])[bin] += 1;
            }
        }
        h
    }

    fn files(&self) -> [(&'static str, String); 2] {
        let h = self.histograms();
        let material = |m: u16| self.asked.materials[m as usize].as_str();
        let mut hist = String::from("region,material,from,to,particles\n");
        for ((z, m), counts) in &h {
            let name = &self.asked.zones[*z].name;
            for (b, n) in counts.iter().enumerate() {
                let (lo, hi) = (self.edge(b), self.edge(b + 1));
                hist.push_str(&format!("\"{name}\",{},{lo},{hi},{n}\n", material(*m)));
            }
        }
        let mut each = String::from("id,material,region,time\n");
        for (id, v) in &self.particles {
            for (&z, &s) in &v.steps {
                let name = &self.asked.zones[z as usize].name;
                let time = s as f64 * self.asked.dt;
                each.push_str(&format!("{id},{},\"{name}\",{time}\n", material(v.material)));
            }
        }
        [("residence.csv", hist), ("residence_particles.csv", each)]
    }

    fn write(&self) -> Result<(), RunError> {
        crate::base::files::write_files(&self.dir, self.files())?;
        if let Some(figure) = self.figure() {
            crate::base::plot::render(&figure, &self.dir)
                .map_err(|e| RunError::io(&self.dir, std::io::Error::other(e)))?;
        }
        Ok(())
    }

    /// The histograms as the fraction of each region's particles of a material per bin.
    fn figure(&self) -> Option<crate::base::plot::Figure> {
        use crate::base::plot::{Figure, Series, Style};
        let h = self.histograms();
        let mut f = Figure::new(
            "residence",
            "Residence time by region and material",
            "time in the region (s)",
            "fraction of the particles that entered",
        );
        for ((z, m), counts) in h.iter().take(12) {
            let total: u64 = counts.iter().sum();
            // A staircase: each bin's fraction across its width.
            let points = counts
                .iter()
                .enumerate()
                .flat_map(|(b, &n)| {
                    let f = n as f64 / total as f64;
                    [(self.edge(b), f), (self.edge(b + 1), f)]
                })
                .collect();
            let label = format!(
                "{}, {}",
                self.asked.zones[*z].name, self.asked.materials[*m as usize]
            );
            f = f.with(Series::new(label, points, Style::Line));
        }
        if h.len() > 12 {
            f = f.note(format!("the first 12 of {}; all in residence.csv", h.len()));
        }
        (!h.is_empty()).then_some(f)
    }
}

impl Observer for Residence {
    fn name(&self) -> &'static str {
        KIND.sections[0].name
    }

    fn begin(&mut self, _: &Simulation, resumed: Option<&SavedState>) -> Result<(), RunError> {
        if let Some(saved) = SavedState::of(resumed, self.name(), STATE)? {
            self.particles = saved;
        }
        Ok(())
    }

    fn needs_state(&self, step: u64) -> bool {
        self.counts(step)
    }

    fn after_step(&mut self, sim: &Simulation, info: &StepInfo<'_>) -> Result<(), RunError> {
        if self.counts(info.step) {
            self.add_step(sim);
        }
        Ok(())
    }

    /// Its times so far into the checkpoint, and into its CSV files for a look at a long run
    /// (the figure comes at the end).
    fn save(&mut self, state: &mut SavedState) -> Result<(), RunError> {
        state.put(self.name(), STATE, &self.particles)?;
        Ok(crate::base::files::write_files(&self.dir, self.files())?)
    }

    fn end(&mut self, _: &Simulation) -> Result<(), RunError> {
        self.write()
    }
}
