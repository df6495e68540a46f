//! `[[factory]]` and `[[outlet]]`: the scene's inflow and outflow ([`crate::features::flow`]).

use super::KeySeg;
use super::problems::{Materials, Problems};
use super::regions::fill_region;
use super::schema::{CaseFile, FactoryEntry, OutletEntry};
use super::sizes::size_distribution;
use crate::Vec3;
use crate::engine::insert::Region;
use crate::engine::particles::ParticleInit;
use crate::engine::wall::Wall;
use crate::features::flow::{Factory, Flow, Outlet, Rate};
use std::collections::HashMap;

/// Seconds between a factory's insertions unless `interval` says otherwise.
pub const DEFAULT_FACTORY_INTERVAL: f64 = 0.01;
/// Seconds between an outlet's checks unless `interval` says otherwise.
pub const DEFAULT_OUTLET_INTERVAL: f64 = 0.001;

/// What the factories and outlets need from the rest of the case.
pub(super) struct FlowContext<'a> {
    pub case: &'a CaseFile,
    pub materials: &'a Materials<'a>,
    pub walls: &'a [Wall],
    pub wall_index: &'a HashMap<&'a str, usize>,
}

/// The scene's factories and outlets.
pub(super) fn build_flow(pr: &mut Problems, cx: &FlowContext) -> Flow {
    let mut names = HashMap::new();
    let factories = cx
        .case
        .factories
        .iter()
        .enumerate()
        .filter_map(|(i, f)| {
            unique(pr, &mut names, k!["factory", i, "name"], &f.name);
            factory(pr, cx, i, f)
        })
        .collect();
    let mut names = HashMap::new();
    let outlets = cx
        .case
        .outlets
        .iter()
        .enumerate()
        .filter_map(|(i, o)| {
            unique(pr, &mut names, k!["outlet", i, "name"], &o.name);
            outlet(pr, cx, i, o)
        })
        .collect();
    Flow::new(factories, outlets)
}

fn unique(pr: &mut Problems, seen: &mut HashMap<String, ()>, key: Vec<KeySeg>, name: &str) {
    if seen.insert(name.to_string(), ()).is_some() || name.is_empty() {
        pr.fix(
            key,
            format!("the name \"{name}\" is empty or used twice"),
            "give each factory and each outlet its own name (it names the columns of flow.csv)",
        );
    }
}

/// Steps between actions for an `interval` in seconds (at least one).
fn every(pr: &mut Problems, key: Vec<KeySeg>, interval: Option<f64>, default: f64, dt: f64) -> u64 {
    let s = interval.unwrap_or(default);
    if !pr.positive(key, s, "interval") {
        return 1;
    }
    ((s / dt).round() as u64).max(1)
}

fn factory(pr: &mut Problems, cx: &FlowContext, i: usize, f: &FactoryEntry) -> Option<Factory> {
    let key = |name: &str| k!["factory", i, name];
    let sim = &cx.case.simulation;
    let material = cx.materials.lookup(pr, key("material"), &f.material)?;
    let m = &cx.materials.list[material as usize];
    let Some(density) = m.density.filter(|_| m.youngs_modulus.is_some()) else {
        pr.fix(
            key("material"),
            format!(
                "material \"{}\" needs a density and a youngs_modulus to make spheres of",
                m.name
            ),
            "add them to its [[material]]",
        );
        return None;
    };
    let radius = size_distribution(
        pr,
        k!["factory", i],
        f.radius,
        f.radius_range,
        f.radius_distribution.as_ref(),
    );
    let rate = match (f.rate, f.mass_rate) {
        (Some(n), None) => pr
            .positive(key("rate"), n, "rate")
            .then_some(Rate::Number(n)),
        (None, Some(m)) => pr
            .positive(key("mass_rate"), m, "mass_rate")
            .then_some(Rate::Mass(m)),
        _ => {
            pr.fix(
                k!["factory", i],
                "give exactly one of `rate` (spheres/s) and `mass_rate` (kg/s)",
                "rate = 100.0",
            );
            None
        }
    };
    let (start, end) = (f.start.unwrap_or(0.0), f.end.unwrap_or(sim.duration));
    if !(start >= 0.0 && end > start && end.is_finite()) {
        pr.fix(
            key("end"),
            format!("the window must have 0 <= start < end, got start = {start}, end = {end}"),
            "start and end are times in s; end defaults to [simulation] duration",
        );
    }
    let velocity = Vec3::from_array(f.velocity.unwrap_or([0.0; 3]));
    let spread = f.velocity_spread.unwrap_or(0.0);
    if !(velocity.is_finite() && spread >= 0.0 && spread.is_finite()) {
        pr.fix(
            key("velocity_spread"),
            "velocity must be finite and velocity_spread >= 0",
            "velocity = [vx, vy, vz] in m/s; velocity_spread is the half-width of a uniform spread per component",
        );
    }
    let every = every(
        pr,
        key("interval"),
        f.interval,
        DEFAULT_FACTORY_INTERVAL,
        sim.dt,
    );
    let radius = radius?;
    let region = fill_region(
        pr,
        k!["factory", i, "region"],
        &f.region,
        (cx.walls, cx.wall_index, cx.case),
        Some(radius.max()),
    )?;
    if region
        .sample(radius.max(), &mut crate::base::rng::Rng::new(0))
        .is_none()
    {
        pr.fix(
            key("region"),
            format!("the region cannot hold a sphere of radius {}", radius.max()),
            "enlarge the region",
        );
    }
    Some(Factory {
        name: f.name.clone(),
        material,
        density,
        tag: f.tag.unwrap_or(0),
        radius,
        region,
        rate: rate?,
        start,
        end,
        velocity,
        velocity_spread: spread,
        every,
        seed: f.seed.unwrap_or(sim.seed.wrapping_add(1000 + i as u64)),
    })
}

fn outlet(pr: &mut Problems, cx: &FlowContext, i: usize, o: &OutletEntry) -> Option<Outlet> {
    let every = every(
        pr,
        k!["outlet", i, "interval"],
        o.interval,
        DEFAULT_OUTLET_INTERVAL,
        cx.case.simulation.dt,
    );
    let region = fill_region(
        pr,
        k!["outlet", i, "region"],
        &o.region,
        (cx.walls, cx.wall_index, cx.case),
        None,
    )?;
    Some(Outlet {
        name: o.name.clone(),
        region,
        every,
    })
}

/// Stand-ins for the spheres the factories will make (the smallest and the largest of each,
/// at its region's centre), so that the contact pairs, time step and neighbour settings are
/// set up for them before they exist.
pub(super) fn stand_ins(flow: &Flow) -> Vec<ParticleInit> {
    flow.factories
        .iter()
        .flat_map(|f| {
            let centre = match f.region {
                Region::Box { min, max } => 0.5 * (min + max),
                Region::Cylinder { centre, .. } => centre,
            };
            [f.radius.min(), f.radius.max()].map(|radius| ParticleInit {
                position: centre,
                velocity: f.velocity,
                angular_velocity: Vec3::ZERO,
                radius,
                material: f.material,
                tag: f.tag,
            })
        })
        .collect()
}
