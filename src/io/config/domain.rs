//! The space of the case file: its domain (given or derived from the walls), the factories' inlets in it, and the neighbour search's settings (`[neighbor]`).

use super::KeySeg;
use super::problems::Problems;
use super::schema::*;
use super::steps::*;
use crate::Vec3;
use crate::engine::neighbor::NeighborSettings;
use crate::engine::particles::ParticleInit;
use crate::engine::sim::Domain;
use crate::engine::wall::{Shape, Wall};

/// Every place a plug-in inserts in (a factory's region) lies inside the domain (a sphere
/// inserted outside would stop the run).
pub(super) fn inlets_in_domain(
    pr: &mut Problems,
    plugins: &[std::sync::Arc<dyn crate::features::Configured>],
    domain: Option<&Domain>,
) {
    let Some(d) = domain else { return };
    for (key, (lo, hi)) in plugins.iter().flat_map(|p| p.places()) {
        if !(d.contains(lo) && d.contains(hi)) {
            pr.fix(
                key,
                format!(
                    "the region reaches {:?} .. {:?}, outside the domain {:?} .. {:?}",
                    lo.to_array(),
                    hi.to_array(),
                    d.min.to_array(),
                    d.max.to_array()
                ),
                "move the inlet inside the walls, or widen [simulation] domain",
            );
        }
    }
}

/// The domain: given, or derived from the walls; every particle must start inside it.
pub(super) fn domain(
    pr: &mut Problems,
    sim: &SimulationSection,
    walls: &[Wall],
    particles: &[ParticleInit],
    group_of: &[usize],
) -> Option<Domain> {
    let domain = match &sim.domain {
        Some(d) => {
            let (min, max) = (Vec3::from_array(d.min), Vec3::from_array(d.max));
            if !(min.cmplt(max).all() && min.is_finite() && max.is_finite()) {
                pr.fix(
                    k!["simulation", "domain"],
                    "domain min must be below max on every axis",
                    "domain = { min = [x0, y0, z0], max = [x1, y1, z1] }",
                );
            }
            Some(Domain { min, max })
        }
        None => derived_domain(
            walls,
            particles.iter().map(|p| p.radius).fold(0.0, f64::max),
        ),
    };
    if let Some(d) = &domain
        && let Some((i, p)) = particles
            .iter()
            .enumerate()
            .find(|(_, p)| !d.contains(p.position))
    {
        pr.fix(
            k!["particles", group_of[i]],
            format!(
                "a sphere starts at {:?}, outside the domain {:?} .. {:?}",
                p.position.to_array(),
                d.min.to_array(),
                d.max.to_array()
            ),
            "move it inside the walls, or widen [simulation] domain",
        );
    }

    domain
}

/// A box around the space the walls can occupy, with a margin of a few radii, for an analytic
/// drum (a cylinder wall and no infinite plane). Whether meshes enclose the particles is not
/// guessed: with mesh walls `[simulation] domain` is given or there is none.
pub(super) fn derived_domain(walls: &[Wall], r_max: f64) -> Option<Domain> {
    let drum = walls.iter().any(|w| matches!(w.shape, Shape::Cylinder(_)));
    let open = walls
        .iter()
        .any(|w| matches!(w.shape, Shape::Plane(_) | Shape::Mesh(_)));
    if !drum || open {
        return None;
    }
    let mut lo = Vec3::splat(f64::INFINITY);
    let mut hi = Vec3::splat(f64::NEG_INFINITY);
    for w in walls {
        let (a, b) = w.swept_bounds()?;
        lo = lo.min(a);
        hi = hi.max(b);
    }
    let margin = Vec3::splat(4.0 * r_max + 1e-3 * (hi - lo).max_element());
    Some(Domain {
        min: lo - margin,
        max: hi + margin,
    })
}

/// `[neighbor]`: the skin (default from the impact speed) and the cell size.
pub(super) fn neighbor_settings(
    pr: &mut Problems,
    case: &CaseFile,
    radius_min: &[f64],
    impact_velocity: f64,
) -> NeighborSettings {
    let sim = &case.simulation;
    let skin = case.neighbor.skin.unwrap_or_else(|| {
        let r = radius_min
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            .min(1.0);
        default_skin(impact_velocity, sim.dt, r)
    });
    if !(skin >= 0.0 && skin.is_finite()) {
        pr.fix(
            k!["neighbor", "skin"],
            format!("skin must be >= 0, got {skin}"),
            "leave it out for the default (200 v dt at the impact speed, within 0.1-0.5 of the smallest radius)",
        );
    }
    if let Some(c) = case.neighbor.cell_size {
        pr.positive(k!["neighbor", "cell_size"], c, "cell_size");
    }
    NeighborSettings {
        skin,
        cell_size: case.neighbor.cell_size,
        sort_interval: case.neighbor.sort_interval,
    }
}
