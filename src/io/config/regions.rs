//! Regions of the case file (`region = { kind = ... }`): where a fill places its spheres, a
//! factory inserts and an outlet removes.

use super::KeySeg;
use super::problems::Problems;
use super::schema::{CaseFile, RegionEntry, RegionKind};
use crate::Vec3;
use crate::engine::insert::Region;
use crate::engine::wall::{Shape, Wall};
use std::collections::HashMap;

/// A region at the key path `base` (`particles[0].region`). `inlet` is the largest radius of
/// a factory, which may also use the thin inlet kinds (a disc, a rectangle): they are
/// thickened to one sphere so that centres lie in their plane. `None` for a fill.
pub(super) fn fill_region(
    pr: &mut Problems,
    base: Vec<KeySeg>,
    r: &RegionEntry,
    (walls, wall_index, case): (&[Wall], &HashMap<&str, usize>, &CaseFile),
    inlet: Option<f64>,
) -> Option<Region> {
    let key = |name: &str| super::child(&base, name);
    let thin = matches!(r.kind, RegionKind::Disc | RegionKind::Rectangle);
    let Some(r_max) = inlet.or((!thin).then_some(0.0)) else {
        pr.fix(
            key("kind"),
            "a disc or rectangle is an inlet for a [[factory]]; fills and outlets need a volume",
            "fill a \"box\", a \"cylinder\" or \"inside_wall\"",
        );
        return None;
    };
    match r.kind {
        RegionKind::Disc => {
            let centre = pr.required(key("centre"), r.centre, "centre")?;
            let normal = pr.required(key("normal"), r.normal, "normal")?;
            let normal = pr.direction(key("normal"), normal)?;
            let radius = pr.required(key("radius"), r.radius, "radius")?;
            if !pr.positive(key("radius"), radius, "radius") {
                return None;
            }
            Some(Region::Cylinder {
                centre: Vec3::from_array(centre),
                axis: normal,
                radius,
                half_length: r_max,
            })
        }
        RegionKind::Rectangle => rectangle(pr, &base, r, r_max),
        RegionKind::Box => {
            let min = pr.required(key("min"), r.min, "min (box corner)")?;
            let max = pr.required(key("max"), r.max, "max (box corner)")?;
            let (min, max) = (Vec3::from_array(min), Vec3::from_array(max));
            if !(min.cmplt(max).all() && min.is_finite() && max.is_finite()) {
                pr.fix(
                    key("max"),
                    "a box's max must exceed its min on every axis",
                    "region = { kind = \"box\", min = [...], max = [...] }",
                );
                return None;
            }
            Some(Region::Box { min, max })
        }
        RegionKind::Cylinder => {
            let centre = pr.required(key("centre"), r.centre, "centre")?;
            let axis = pr.required(key("axis"), r.axis, "axis")?;
            let axis = pr.direction(key("axis"), axis)?;
            let radius = pr.required(key("radius"), r.radius, "radius")?;
            let length = pr.required(key("length"), r.length, "length")?;
            if !(pr.positive(key("radius"), radius, "radius")
                && pr.positive(key("length"), length, "length"))
            {
                return None;
            }
            Some(Region::Cylinder {
                centre: Vec3::from_array(centre),
                axis,
                radius,
                half_length: 0.5 * length,
            })
        }
        RegionKind::InsideWall => inside_wall(pr, &base, r, (walls, wall_index, case)),
    }
}

/// An inlet rectangle, thickened by `r_max` across its plane.
fn rectangle(pr: &mut Problems, base: &[KeySeg], r: &RegionEntry, r_max: f64) -> Option<Region> {
    let key = |name: &str| super::child(base, name);
    let min = Vec3::from_array(pr.required(key("min"), r.min, "min (corner)")?);
    let max = Vec3::from_array(pr.required(key("max"), r.max, "max (corner)")?);
    let flat = (0..3).filter(|&a| min[a] == max[a]).count();
    let ordered = (0..3).all(|a| min[a] <= max[a]);
    if flat != 1 || !ordered || !(min.is_finite() && max.is_finite()) {
        pr.fix(
            key("max"),
            "a rectangle's min and max must agree on exactly one axis (its normal) and \
                 exceed each other on the two others",
            "region = { kind = \"rectangle\", min = [0, -0.05, -0.05], max = [0, 0.05, 0.05] }",
        );
        return None;
    }
    let thick = Vec3::from_array(std::array::from_fn(|a| {
        if min[a] == max[a] { r_max } else { 0.0 }
    }));
    Some(Region::Box {
        min: min - thick,
        max: max + thick,
    })
}

/// The interior of a cylinder wall.
fn inside_wall(
    pr: &mut Problems,
    base: &[KeySeg],
    r: &RegionEntry,
    (walls, wall_index, case): (&[Wall], &HashMap<&str, usize>, &CaseFile),
) -> Option<Region> {
    let key = |name: &str| super::child(base, name);
    let name = pr.required(
        key("wall"),
        r.wall.as_deref(),
        "wall (name of a cylinder wall)",
    )?;
    let Some(&w) = wall_index.get(name) else {
        let names: Vec<&str> = case.walls.iter().map(|w| w.name.as_str()).collect();
        pr.fix(
            key("wall"),
            format!("no wall is named \"{name}\""),
            format!("use one of {names:?}"),
        );
        return None;
    };
    match walls.get(w).map(|w| &w.shape) {
        Some(Shape::Cylinder(c)) => Some(Region::Cylinder {
            centre: c.centre,
            axis: c.axis,
            radius: c.radius,
            half_length: c.half_length,
        }),
        _ => {
            pr.fix(
                key("wall"),
                format!("wall \"{name}\" is not a cylinder"),
                "inside_wall fills the interior of a cylinder wall",
            );
            None
        }
    }
}
