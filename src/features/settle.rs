//! `[settle]`: pour and settle before the drive starts. The walls' rotations wait until the
//! particles have fallen and come to rest: the mean kinetic energy per particle (translation
//! and spin) below `kinetic_energy`, and not before the fall time of the bed's height under
//! gravity, `sqrt(2 H / g)` (a fill placed at rest has no kinetic energy before it falls),
//! counted from the last time the number of particles changed (a factory pouring). At
//! `at_most` seconds the drive starts whatever the charge does, and the run says so. Each
//! rotation's `start` then counts from the moment the charge settled. `settle.csv` records
//! when, for the analyses (their window starts from the drive).

use super::{Configured, Kind, Read};
use crate::base::format::sig;
use crate::base::saved::SavedState;
use crate::base::section::{Fallback, KeyType, Range, Section, SectionInfo, SectionKey};
use crate::engine::error::RunError;
use crate::engine::sim::Simulation;
use crate::features::modifier::{Modifier, Points, Ranks};
use crate::features::observer::StepInfo;
use crate::features::plugin::RunContext;
use crate::io::scene::Scene;
use std::path::PathBuf;
use std::sync::Arc;

/// The kind: `[settle]`.
pub const KIND: Kind = Kind {
    sections: &[SectionInfo {
        name: "settle",
        summary: "Pour and settle before the drive: every wall's rotation waits until the \
                  particles' mean kinetic energy (translation and spin) falls below \
                  `kinetic_energy`, not before the fall time sqrt(2 H / g) of the bed's height \
                  H (after the last sphere a factory inserted, or an outlet removed) and at \
                  most until `at_most`; each rotation's `start` then counts from that moment. \
                  `settle.csv` says when; `tumble analyze` starts its window from the drive.",
        keys: &[
            SectionKey {
                name: "kinetic_energy",
                kind: KeyType::Number {
                    default: Fallback::Derived("m g d / 1000 of the mean sphere"),
                    range: Range::Positive,
                },
                unit: "J",
                doc: "the mean kinetic energy per particle below which the charge is at rest \
                      (the default: the energy that lifts the mean sphere by a thousandth of \
                      its diameter)",
            },
            SectionKey {
                name: "at_most",
                kind: KeyType::Number {
                    default: Fallback::Required,
                    range: Range::Positive,
                },
                unit: "s",
                doc: "when the drive starts if the charge has not settled by then",
            },
        ],
    }],
    many: false,
    read: Read::Scene(read),
    absent: None,
};

#[derive(Clone, Debug)]
struct Asked {
    bound: f64,
    /// Whether the bound is the default's.
    derived: bool,
    at_most: f64,
    fall: f64,
}

fn read(section: &mut Section<'_>, scene: &Scene) -> Option<Arc<dyn Configured>> {
    let at_most = section.number("at_most")?;
    let g = scene.gravity.length();
    let p = &scene.particles;
    let n = p.len().max(1) as f64;
    let mass = |q: &crate::engine::particles::ParticleInit| {
        let rho = scene.materials[q.material as usize].density.unwrap_or(0.0);
        crate::engine::material::sphere_mass(rho, q.radius)
    };
    let mean_mass = p.iter().map(mass).sum::<f64>() / n;
    let mean_diameter = p.iter().map(|q| 2.0 * q.radius).sum::<f64>() / n;
    let given = section.has("kinetic_energy");
    let bound = if given {
        section.number("kinetic_energy")?
    } else {
        mean_mass * g * mean_diameter / 1000.0
    };
    if bound.is_nan() || bound <= 0.0 {
        section.problem(
            &["kinetic_energy".into()],
            "the default bound is zero: no gravity or no particles at the start",
            "give kinetic_energy in J",
        );
    }
    let down = if g > 0.0 { scene.gravity / g } else { crate::Vec3::ZERO };
    let heights = p.iter().map(|q| -q.position.dot(down));
    let (lo, hi) = heights.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), h| (a.min(h), b.max(h)));
    let fall = if g > 0.0 && hi > lo { (2.0 * (hi - lo) / g).sqrt() } else { 0.0 };
    if fall >= at_most {
        section.problem(
            &["at_most".into()],
            format!(
                "at_most = {} s is within the bed's fall time {} s: the drive would start before it lands",
                sig(at_most),
                sig(fall)
            ),
            format!("raise at_most above {} s", sig(fall)),
        );
    }
    (!section.failed()).then(|| {
        Arc::new(Asked {
            bound,
            derived: !given,
            at_most,
            fall,
        }) as Arc<dyn Configured>
    })
}

impl Configured for Asked {
    fn describe(&self) -> String {
        format!(
            "settle: the drive waits until the mean kinetic energy per particle is below {} J{}, \
             not before the bed's fall time {} s and at most until {} s; each rotation's start \
             counts from then",
            sig(self.bound),
            if self.derived { " (m g d / 1000 of the mean sphere)" } else { "" },
            sig(self.fall),
            sig(self.at_most)
        )
    }

    fn modifier(&self, run: &RunContext<'_>) -> Option<Box<dyn Modifier + Send>> {
        Some(Box::new(Settle {
            asked: self.clone(),
            dir: run.out.to_path_buf(),
            state: State::default(),
            applied: false,
        }))
    }
}

#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct State {
    /// When the charge settled (or `at_most` passed), and its mean kinetic energy then.
    settled: Option<(f64, f64)>,
    /// The number of particles at the last step, and when it last changed, s.
    count: Option<usize>,
    changed: f64,
}

struct Settle {
    asked: Asked,
    /// The run's folder.
    dir: PathBuf,
    state: State,
    /// Whether this invocation's walls carry the delay yet.
    applied: bool,
}

const STATE: u32 = 2;

/// The particles' mean kinetic energy, translation and spin, J.
fn mean_kinetic_energy(sim: &Simulation) -> f64 {
    let p = sim.particles();
    if p.is_empty() {
        return 0.0;
    }
    p.kinetic_energy() / p.len() as f64
}

impl Settle {
    /// The drive's delay: until the charge settled, or `at_most` while it has not.
    fn delay(&self) -> f64 {
        self.state.settled.map_or(self.asked.at_most, |(t, _)| t)
    }

    fn write(&self) -> Result<(), RunError> {
        let Some((t, energy)) = self.state.settled else {
            return Ok(());
        };
        let text = format!(
            "settled_s,kinetic_energy_J,bound_J,settled_by_bound\n{t:e},{energy:e},{:e},{}\n",
            self.asked.bound,
            energy <= self.asked.bound
        );
        Ok(crate::base::files::write_files(&self.dir, [("settle.csv", text)])?)
    }
}

impl Modifier for Settle {
    fn name(&self) -> &'static str {
        "settle"
    }

    fn ranks(&self) -> Ranks {
        Ranks::Undivided {
            why: "the bed's kinetic energy is summed on one rank",
        }
    }

    fn points(&self) -> Points {
        Points {
            before_forces: true,
            after_forces: false,
            end_of_step: true,
        }
    }

    fn begin(&mut self, _sim: &Simulation, saved: Option<&SavedState>) -> Result<(), RunError> {
        if let Some(state) = SavedState::of(saved, self.name(), STATE)? {
            self.state = state;
        }
        Ok(())
    }

    fn before_forces(&mut self, sim: &mut Simulation) {
        if !self.applied {
            // The scene's walls turn from their own start: hold them until the charge settles
            // (the latest, at_most), or from when it did (a resumed run).
            sim.delay_drive(self.delay());
            self.applied = true;
        }
    }

    fn end_of_step(&mut self, sim: &mut Simulation, _info: &StepInfo<'_>) -> Result<(), RunError> {
        let t = sim.time();
        if self.state.settled.is_some() {
            return Ok(());
        }
        // A factory pouring (or an outlet taking) spheres: the bed settles a fall time after
        // the last of them.
        let count = sim.particles().len();
        if self.state.count != Some(count) {
            if self.state.count.is_some() {
                self.state.changed = t;
            }
            self.state.count = Some(count);
        }
        if t < self.state.changed + self.asked.fall {
            return Ok(());
        }
        let energy = mean_kinetic_energy(sim);
        if energy <= self.asked.bound || t >= self.asked.at_most {
            self.state.settled = Some((t, energy));
            // From the latest start to this moment's.
            sim.delay_drive(t - self.asked.at_most);
            self.write()?;
        }
        Ok(())
    }

    fn save(&mut self, state: &mut SavedState) -> Result<(), RunError> {
        state.put(self.name(), STATE, &self.state)?;
        Ok(())
    }

    fn end(&mut self, _sim: &Simulation) -> Result<(), RunError> {
        self.write()
    }

    fn report(&self) -> Vec<String> {
        vec![match self.state.settled {
            Some((t, e)) if e <= self.asked.bound => format!(
                "note: settle: the charge settled at t = {} s (mean kinetic energy {} J, bound {} J); \
                 the drive's rotations count their start from there",
                sig(t),
                sig(e),
                sig(self.asked.bound)
            ),
            Some((t, e)) => format!(
                "settle: the charge had not settled by at_most = {} s (mean kinetic energy {} J, \
                 bound {} J); the drive started anyway. Raise at_most or the bound",
                sig(t),
                sig(e),
                sig(self.asked.bound)
            ),
            None => format!(
                "settle: the run ended before the charge settled (bound {} J); the drive has not started",
                sig(self.asked.bound)
            ),
        }]
    }
}
