//! Inflow and outflow: factories that insert spheres over a time window at a rate, and outlets
//! that remove the spheres reaching them, recording each one's residence time.
//!
//! Its modifier ([`modifier`]) calls [`Flow::apply`] after every step. Factories act every `interval` steps:
//! a factory that started at `t0` has by time `t` inserted as many spheres (or as much mass) as
//! `rate (t - t0)` asks, each placed at random in its region clear of every sphere and wall, so
//! that an inserted sphere never overlaps anything. When the region is too crowded to place what
//! is due, the rest waits for the next insertion and the shortfall is reported
//! ([`Flow::report`]). Outlets act every `interval` steps too: a sphere whose centre lies in an
//! outlet's region is removed, with its entry time (insertion, or 0 for the spheres of the
//! initial bed) and exit time kept for `residence.csv`. Ids are never reused; the state
//! (random generators, counts, records) travels in checkpoints, so a resumed run inserts and
//! removes the same spheres at the same steps.

pub mod kind;
pub mod modifier;

pub use kind::{KIND, of};

use crate::Vec3;
use crate::base::rng::Rng;
use crate::engine::error::RunError;
use crate::engine::insert::{Placer, Region, WallSides};
use crate::engine::material::sphere_mass;
use crate::engine::particles::ParticleInit;
use crate::engine::psd::SizeDistribution;
use crate::engine::sim::Simulation;
use std::collections::BTreeMap;
use std::path::Path;

/// How fast a factory inserts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rate {
    /// Spheres per second.
    Number(f64),
    /// Kilograms per second.
    Mass(f64),
}

/// A particle factory.
#[derive(Clone, Debug, PartialEq)]
pub struct Factory {
    pub name: String,
    pub material: u16,
    pub density: f64,
    pub tag: u32,
    pub radius: SizeDistribution,
    /// Where centres are placed (the whole sphere inside).
    pub region: Region,
    /// The particles' sides of the mesh walls in the region (a lifter bar's inside is not).
    pub sides: WallSides,
    pub rate: Rate,
    /// The insertion window, s.
    pub start: f64,
    pub end: f64,
    /// Initial velocity, m/s, and the half-width of a uniform spread added to each component.
    pub velocity: Vec3,
    pub velocity_spread: f64,
    /// Steps between insertions.
    pub every: u64,
    pub seed: u64,
}

/// An outlet: spheres whose centre enters `region` are removed.
#[derive(Clone, Debug, PartialEq)]
pub struct Outlet {
    pub name: String,
    pub region: Region,
    /// Steps between checks.
    pub every: u64,
}

/// A sphere that left through an outlet.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Exit {
    pub id: u64,
    pub tag: u32,
    pub material: u16,
    pub radius: f64,
    pub outlet: usize,
    pub entry: f64,
    pub exit: f64,
}

/// What a factory has done.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FactoryState {
    pub inserted: u64,
    pub inserted_mass: f64,
    rng: [u64; 4],
    /// The radius drawn for the next sphere (kept until it is placed, so that sizes follow
    /// the distribution however crowded the region is).
    next_radius: f64,
    /// The largest shortfall seen (spheres due but not placed) and when.
    pub worst_shortfall: u64,
    pub worst_shortfall_time: f64,
}

/// One row of `flow.csv`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Row {
    time: f64,
    inserted: Vec<u64>,
    mass: Vec<f64>,
    due: Vec<f64>,
    removed: Vec<u64>,
    in_system: usize,
}

/// Everything about the flow that changes as the run goes (what a checkpoint keeps).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlowState {
    pub factories: Vec<FactoryState>,
    pub removed: Vec<u64>,
    /// Entry time of every inserted sphere still in the system.
    entries: BTreeMap<u64, f64>,
    pub exits: Vec<Exit>,
    rows: Vec<Row>,
}

/// The factories and outlets of a scene with their state.
#[derive(Clone, Debug, PartialEq)]
pub struct Flow {
    pub factories: Vec<Factory>,
    pub outlets: Vec<Outlet>,
    pub state: FlowState,
}

/// Tries to place one sphere before the factory gives up until its next insertion.
const PLACEMENT_TRIES: usize = 200;

impl Flow {
    pub fn new(factories: Vec<Factory>, outlets: Vec<Outlet>) -> Self {
        let state = FlowState {
            factories: factories
                .iter()
                .map(|f| {
                    let mut rng = Rng::new(f.seed);
                    let next_radius = f.radius.draw(&mut rng);
                    FactoryState {
                        rng: rng.state(),
                        next_radius,
                        ..FactoryState::default()
                    }
                })
                .collect(),
            removed: vec![0; outlets.len()],
            ..FlowState::default()
        };
        Self {
            factories,
            outlets,
            state,
        }
    }


    /// Inserts and removes what is due after step `step` (time `sim.time()`); records a row
    /// of `flow.csv` when `record`.
    pub fn apply(&mut self, sim: &mut Simulation, step: u64, record: bool) -> Result<(), RunError> {
        let t = sim.time();
        for k in 0..self.factories.len() {
            if step.is_multiple_of(self.factories[k].every) {
                self.insert(k, sim, t)?;
            }
        }
        for k in 0..self.outlets.len() {
            if step.is_multiple_of(self.outlets[k].every) {
                self.remove(k, sim, t)?;
            }
        }
        if record {
            let row = Row {
                time: t,
                inserted: self.state.factories.iter().map(|f| f.inserted).collect(),
                mass: self
                    .state
                    .factories
                    .iter()
                    .map(|f| f.inserted_mass)
                    .collect(),
                due: self.factories.iter().map(|f| f.due(t)).collect(),
                removed: self.state.removed.clone(),
                in_system: sim.particles().len(),
            };
            self.state.rows.push(row);
        }
        Ok(())
    }

    /// Factory `k`'s insertion at time `t`.
    fn insert(&mut self, k: usize, sim: &mut Simulation, t: f64) -> Result<(), RunError> {
        let f = &self.factories[k];
        let due = f.due(t);
        let st = &mut self.state.factories[k];
        let behind = |st: &FactoryState| match f.rate {
            Rate::Number(_) => (st.inserted as f64) < due,
            Rate::Mass(_) => st.inserted_mass < due,
        };
        if !behind(st) {
            return Ok(());
        }
        let mut placer = Placer::new(
            &nearby(sim, &f.region, f.radius.max()),
            sim.walls(),
            &f.sides,
            f.radius.max(),
        );
        let mut rng = Rng::from_state(st.rng);
        let mut new = Vec::new();
        while behind(st) {
            let r = st.next_radius;
            let Some(x) = (0..PLACEMENT_TRIES)
                .filter_map(|_| f.region.sample(r, &mut rng))
                .find(|&x| placer.free(x, r))
            else {
                break;
            };
            let spread = f.velocity_spread;
            let jitter = Vec3::new(
                rng.range(-spread, spread),
                rng.range(-spread, spread),
                rng.range(-spread, spread),
            );
            let p = ParticleInit {
                position: x,
                velocity: f.velocity + jitter,
                angular_velocity: Vec3::ZERO,
                radius: r,
                material: f.material,
                tag: f.tag,
            };
            placer.place(p);
            new.push(p);
            st.inserted += 1;
            st.inserted_mass += sphere_mass(f.density, r);
            st.next_radius = f.radius.draw(&mut rng);
        }
        st.rng = rng.state();
        let short = match f.rate {
            Rate::Number(_) => (due - st.inserted as f64).ceil().max(0.0) as u64,
            Rate::Mass(_) => ((due - st.inserted_mass) / sphere_mass(f.density, f.radius.mean()))
                .ceil()
                .max(0.0) as u64,
        };
        if short > st.worst_shortfall {
            st.worst_shortfall = short;
            st.worst_shortfall_time = t;
        }
        let ids = sim.add_particles(&new).map_err(|e| RunError::Flow {
            what: format!("factory \"{}\"", f.name),
            detail: e.to_string(),
        })?;
        for id in ids {
            self.state.entries.insert(id, t);
        }
        Ok(())
    }

    /// Outlet `k`'s removal at time `t`.
    fn remove(&mut self, k: usize, sim: &mut Simulation, t: f64) -> Result<(), RunError> {
        let region = self.outlets[k].region;
        let p = sim.particles();
        let mut ids = Vec::new();
        for i in 0..p.len() {
            if region.contains(p.position[i]) {
                let id = p.id[i];
                ids.push(id);
                self.state.exits.push(Exit {
                    id,
                    tag: p.tag[i],
                    material: p.material[i],
                    radius: p.radius[i],
                    outlet: k,
                    entry: self.state.entries.remove(&id).unwrap_or(0.0),
                    exit: t,
                });
            }
        }
        if ids.is_empty() {
            return Ok(());
        }
        // Records in id order, whatever the storage order (sorting reorders the slots).
        let n = self.state.exits.len();
        self.state.exits[n - ids.len()..].sort_by_key(|e| e.id);
        self.state.removed[k] += ids.len() as u64;
        sim.remove_particles(&ids).map_err(|e| RunError::Flow {
            what: format!("outlet \"{}\"", self.outlets[k].name),
            detail: e.to_string(),
        })
    }

    /// A line per factory that fell behind its rate, naming when and by how much, and the fix.
    pub fn report(&self) -> Vec<String> {
        self.factories
            .iter()
            .zip(&self.state.factories)
            .filter(|(_, s)| s.worst_shortfall > 1)
            .map(|(f, s)| {
                format!(
                    "factory \"{}\" could not keep up with its rate: at t = {:.4} s it was {} spheres behind \
                     (it inserted {} in all). Its region was too crowded to place them clear of the \
                     others. Fix: enlarge the region, raise the inflow velocity, or lower the rate",
                    f.name, s.worst_shortfall_time, s.worst_shortfall, s.inserted
                )
            })
            .collect()
    }

    /// Writes `residence.csv` (one row per sphere that left) and `flow.csv` (a row per output
    /// step) into `out`.
    pub fn write(&self, out: &Path) -> std::io::Result<()> {
        use std::fmt::Write;
        let mut s =
            String::from("id,tag,material,radius,outlet,entry_time,exit_time,residence_time\n");
        for e in &self.state.exits {
            let _ = writeln!(
                s,
                "{},{},{},{:e},{},{:e},{:e},{:e}",
                e.id,
                e.tag,
                e.material,
                e.radius,
                self.outlets[e.outlet].name,
                e.entry,
                e.exit,
                e.exit - e.entry
            );
        }
        crate::base::files::write_atomic(&out.join("residence.csv"), s.as_bytes())?;
        let mut s = String::from("t");
        for f in &self.factories {
            let due = match f.rate {
                Rate::Number(_) => "due",
                Rate::Mass(_) => "due_kg",
            };
            let _ = write!(s, ",inserted_{0},mass_kg_{0},{due}_{0}", f.name);
        }
        for o in &self.outlets {
            let _ = write!(s, ",removed_{}", o.name);
        }
        s.push_str(",in_system\n");
        for r in &self.state.rows {
            let _ = write!(s, "{:e}", r.time);
            for ((n, m), d) in r.inserted.iter().zip(&r.mass).zip(&r.due) {
                let _ = write!(s, ",{n},{m:e},{d:e}");
            }
            for n in &r.removed {
                let _ = write!(s, ",{n}");
            }
            let _ = writeln!(s, ",{}", r.in_system);
        }
        crate::base::files::write_atomic(&out.join("flow.csv"), s.as_bytes())
    }
}

impl Factory {
    /// What is due by time `t`: spheres, or kilograms.
    pub fn due(&self, t: f64) -> f64 {
        let elapsed = (t.min(self.end) - self.start).max(0.0);
        match self.rate {
            Rate::Number(n) => n * elapsed,
            Rate::Mass(m) => m * elapsed,
        }
    }
}

/// The spheres near `region` (within two of the largest radii of its bounds), as starts for
/// the overlap test.
fn nearby(sim: &Simulation, region: &Region, r_new: f64) -> Vec<ParticleInit> {
    let p = sim.particles();
    let margin = r_new + p.max_radius();
    let (lo, hi) = region.bounds();
    let (lo, hi) = (lo - Vec3::splat(margin), hi + Vec3::splat(margin));
    (0..p.len())
        .filter(|&i| p.position[i].cmpge(lo).all() && p.position[i].cmple(hi).all())
        .map(|i| ParticleInit {
            position: p.position[i],
            velocity: p.velocity[i],
            angular_velocity: p.angular_velocity[i],
            radius: p.radius[i],
            material: p.material[i],
            tag: p.tag[i],
        })
        .collect()
}
