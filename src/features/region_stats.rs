//! `[region_statistics]`: for each region of the case (a box, a cylinder sector, the cells of
//! a grid: [`super::zones`]), the time series of the particle count, the mass by material,
//! the mean velocity and the mean coordination, as EDEM Analyst's selection bins give them.
//! `regions/statistics.csv` holds every sample (written at each checkpoint too);
//! `regions/count.png`, `regions/speed.png` and `regions/coordination.png` plot them.

use super::zones::{self, Zones};
use super::{Configured, Kind, Read};
use crate::features::plugin::RunContext;
use crate::Vec3;
use crate::base::section::{KeyType, Section, SectionInfo, SectionKey};
use crate::engine::contact::kernel::Partner;
use crate::base::section::{Fallback, Range};
use crate::engine::error::RunError;
use crate::base::saved::SavedState;
use crate::features::observer::{Observer, StepInfo, in_window};
use crate::io::scene::Scene;
use crate::engine::sim::Simulation;
use std::path::PathBuf;
use std::sync::Arc;

/// The kind: `[region_statistics]`.
pub const KIND: Kind = Kind {
    sections: &[SectionInfo {
        name: "region_statistics",
        summary: "Per region, the time series of the particle count, the mass by material, the \
                  mass-weighted mean velocity and the mean coordination (contacts with particles \
                  and walls per particle): `regions/statistics.csv`, and `regions/count.png`, \
                  `regions/speed.png`, `regions/coordination.png`.",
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
            SectionKey {
                name: "every",
                kind: KeyType::Number {
                    default: Fallback::Derived("the output interval, output_every x dt"),
                    range: Range::Positive,
                },
                unit: "s",
                doc: "time between samples (rounded to whole steps)",
            },
            SectionKey::window_from("first time sampled"),
            SectionKey::window_to("last time sampled"),
        ],
    }],
    many: false,
    read: Read::Scene(read),
    absent: None,
};

/// What the case asks for.
#[derive(Clone, Debug)]
struct Asked {
    zones: Zones,
    /// Steps between samples.
    stride: u64,
    window: (f64, f64),
    dt: f64,
    materials: Vec<String>,
}

fn read(section: &mut Section<'_>, scene: &Scene) -> Option<Arc<dyn Configured>> {
    let zones = zones::read(section, "regions", scene.gravity);
    let every = section
        .number("every")
        .unwrap_or(scene.output_every.max(1) as f64 * scene.dt);
    let window = section.window()?;
    Some(Arc::new(Asked {
        zones: zones?,
        stride: ((every / scene.dt).round() as u64).max(1),
        window,
        dt: scene.dt,
        materials: scene.materials.iter().map(|m| m.name.clone()).collect(),
    }))
}

impl Configured for Asked {
    fn describe(&self) -> String {
        format!(
            "region statistics: {} region{} every {} steps, t in ({}, {}] s",
            self.zones.len(),
            if self.zones.len() == 1 { "" } else { "s" },
            self.stride,
            self.window.0,
            self.window.1
        )
    }

    fn observer(&self, run: &RunContext<'_>) -> Option<Box<dyn Observer + Send>> {
        Some(Box::new(RegionStatistics {
            asked: self.clone(),
            dir: run.out.join("regions"),
            rows: Vec::new(),
        }))
    }
}

/// One region at one sample.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Row {
    time: f64,
    region: u32,
    count: u64,
    /// By material, kg.
    mass: Vec<f64>,
    /// Mass-weighted mean velocity (NaN without particles), m/s.
    velocity: [f64; 3],
    /// Contacts per particle (NaN without particles).
    coordination: f64,
}

struct RegionStatistics {
    asked: Asked,
    dir: PathBuf,
    rows: Vec<Row>,
}

/// The layout of its saved state.
const STATE: u32 = 1;

impl RegionStatistics {
    fn samples(&self, step: u64) -> bool {
        step.is_multiple_of(self.asked.stride) && in_window(step, self.asked.dt, self.asked.window)
    }

    /// Every region's row at this state.
    fn sample(&mut self, sim: &Simulation) {
        let p = sim.particles();
        let mut contacts = vec![0u32; p.len()];
        let counted = sim.contacts().map(|list| {
            for c in list {
                contacts[c.particle] += 1;
                if let Partner::Particle(j) = c.partner {
                    contacts[j] += 1;
                }
            }
        });
        let materials = self.asked.materials.len();
        let mut rows: Vec<Row> = (0..self.asked.zones.len())
            .map(|z| Row {
                time: sim.time(),
                region: z as u32,
                count: 0,
                mass: vec![0.0; materials],
                velocity: [f64::NAN; 3],
                coordination: f64::NAN,
            })
            .collect();
        // Per region, its momentum, mass and contacts, summed in particle order.
        let mut sums = vec![(Vec3::ZERO, 0.0, 0u64); rows.len()];
        for (k, &touches) in contacts.iter().enumerate() {
            self.asked.zones.each_holding(p.position[k], |z| {
                let (row, (momentum, total, touching)) = (&mut rows[z], &mut sums[z]);
                row.count += 1;
                row.mass[p.material[k] as usize] += p.mass[k];
                *momentum += p.mass[k] * p.velocity[k];
                *total += p.mass[k];
                *touching += u64::from(touches);
            });
        }
        for (row, (momentum, total, touching)) in rows.iter_mut().zip(sums) {
            if row.count > 0 {
                row.velocity = (momentum / total).to_array();
                if counted.is_some() {
                    row.coordination = touching as f64 / row.count as f64;
                }
            }
        }
        self.rows.extend(rows);
    }

    fn csv(&self) -> String {
        let mut s = String::from("time,region,count");
        for m in &self.asked.materials {
            s.push_str(&format!(",mass_{m}"));
        }
        s.push_str(",velocity_x,velocity_y,velocity_z,coordination\n");
        let num = |x: f64| {
            if x.is_nan() {
                String::new()
            } else {
                format!("{x}")
            }
        };
        for r in &self.rows {
            let name = &self.asked.zones[r.region as usize].name;
            s.push_str(&format!("{},\"{name}\",{}", r.time, r.count));
            for m in &r.mass {
                s.push_str(&format!(",{m}"));
            }
            for v in r.velocity {
                s.push_str(&format!(",{}", num(v)));
            }
            s.push_str(&format!(",{}\n", num(r.coordination)));
        }
        s
    }

    fn write(&self) -> Result<(), RunError> {
        crate::base::files::write_files(&self.dir, [("statistics.csv", self.csv())])?;
        for figure in self.figures() {
            crate::base::plot::render(&figure, &self.dir)
                .map_err(|e| RunError::io(&self.dir, std::io::Error::other(e)))?;
        }
        Ok(())
    }

    /// Count, speed and coordination against time, a line per region (the first
    /// [`PLOTTED`]).
    fn figures(&self) -> Vec<crate::base::plot::Figure> {
        use crate::base::plot::{Figure, Series, Style};
        let n = self.asked.zones.len();
        let shown = n.min(PLOTTED);
        let quantities: [Quantity; 3] = [
            ("count", "Particles in each region", "particles", |r| {
                r.count as f64
            }),
            (
                "speed",
                "Mean speed in each region",
                "|mean velocity| (m/s)",
                |r| Vec3::from_array(r.velocity).length(),
            ),
            (
                "coordination",
                "Mean coordination in each region",
                "contacts per particle",
                |r| r.coordination,
            ),
        ];
        let mut figures = Vec::new();
        for (name, title, y, value) in quantities {
            let mut f = Figure::new(name, title, "time (s)", y);
            for (z, zone) in self.asked.zones.iter().enumerate().take(shown) {
                let points: Vec<(f64, f64)> = self
                    .rows
                    .iter()
                    .filter(|r| r.region as usize == z)
                    .map(|r| (r.time, value(r)))
                    .filter(|p| p.1.is_finite())
                    .collect();
                f = f.with(Series::new(zone.name.clone(), points, Style::Line));
            }
            if shown < n {
                f = f.note(format!(
                    "the first {shown} of {n} regions; all in statistics.csv"
                ));
            }
            if f.series.iter().any(|s| !s.points.is_empty()) {
                figures.push(f);
            }
        }
        figures
    }
}

/// A figure's name, title, y label and value of a row.
type Quantity = (&'static str, &'static str, &'static str, fn(&Row) -> f64);

/// Regions drawn in the figures, at most.
const PLOTTED: usize = 10;

impl Observer for RegionStatistics {
    fn name(&self) -> &'static str {
        KIND.sections[0].name
    }

    fn begin(&mut self, _: &Simulation, resumed: Option<&SavedState>) -> Result<(), RunError> {
        if let Some(rows) = SavedState::of(resumed, self.name(), STATE)? {
            self.rows = rows;
        }
        Ok(())
    }

    fn needs_contacts(&self, step: u64) -> bool {
        self.samples(step)
    }

    fn needs_state(&self, step: u64) -> bool {
        self.samples(step)
    }

    fn after_step(&mut self, sim: &Simulation, info: &StepInfo<'_>) -> Result<(), RunError> {
        if self.samples(info.step) {
            self.sample(sim);
        }
        Ok(())
    }

    /// Its samples so far into the checkpoint, and into `statistics.csv` for a look at a
    /// long run (the figures come at the end).
    fn save(&mut self, state: &mut SavedState) -> Result<(), RunError> {
        state.put(self.name(), STATE, &self.rows)?;
        Ok(crate::base::files::write_files(&self.dir, [("statistics.csv", self.csv())])?)
    }

    fn end(&mut self, _: &Simulation) -> Result<(), RunError> {
        self.write()
    }
}
