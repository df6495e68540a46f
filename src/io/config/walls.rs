//! Walls of the case file (`[[wall]]`): their shapes (planes, cylinders, discs, STL meshes), motions, and where the meshes sit against the particles.

use super::KeySeg;
use super::problems::{Materials, Problems};
use super::schema::*;
use crate::Vec3;
use crate::base::format::{point, sig};
use crate::base::section::Section;
use crate::engine::kinematics::{Motion, Rotation};
use crate::engine::particles::ParticleInit;
use crate::engine::wall::{Shape, ShapeInput, Wall};
use std::collections::HashMap;
use std::path::Path;

/// `[[wall]]`: shapes, materials and motions, with the wall index by name and the warnings
/// the shapes raise.
pub(super) fn build_walls<'a>(
    pr: &mut Problems,
    case: &'a CaseFile,
    file: &Path,
    materials: &Materials,
) -> (Vec<Wall>, HashMap<&'a str, usize>, Vec<String>) {
    let mut warnings = Vec::new();
    let mut walls = Vec::new();
    let mut wall_index: HashMap<&str, usize> = HashMap::new();
    for (i, w) in case.walls.iter().enumerate() {
        if wall_index.insert(w.name.as_str(), i).is_some() {
            pr.fix(
                k!["wall", i, "name"],
                format!("wall name \"{}\" is used twice", w.name),
                "give each [[wall]] its own name",
            );
        }
        let material = materials.lookup(pr, k!["wall", i, "material"], &w.material);
        if let (Some(shape), Some(material)) = (wall_shape(pr, i, w, file, &mut warnings), material)
        {
            let motion = wall_motion(pr, i, w, &shape);
            walls.push(Wall::new(w.name.clone(), shape, material, motion));
        }
    }
    for w in walls.iter_mut() {
        w.set_time(0.0);
    }

    (walls, wall_index, warnings)
}

/// Meshes against the particles: a unit mix-up or a misplaced mesh.
pub(super) fn mesh_placement(
    pr: &mut Problems,
    case: &CaseFile,
    walls: &[Wall],
    particles: &[ParticleInit],
) {
    if !particles.is_empty() {
        let r_max = particles.iter().map(|p| p.radius).fold(0.0, f64::max);
        let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
        for p in particles {
            lo = lo.min(p.position - Vec3::splat(p.radius));
            hi = hi.max(p.position + Vec3::splat(p.radius));
        }
        for (i, w) in walls.iter().enumerate() {
            let Shape::Mesh(m) = &w.shape else { continue };
            let allow = case.walls[i].shape.get("allow_unusual_scale");
            if allow.and_then(|v| v.as_bool()) == Some(true) {
                continue;
            }
            let across = m.info().size() / (2.0 * r_max);
            if across > 1e4 {
                pr.fix(
                    k!["wall", i, "scale"],
                    format!("the mesh is {} particle diameters across ({} m): a unit mix-up?", sig(across), sig(m.info().size())),
                    "if the STL is in millimetres set scale = 0.001 (or allow_unusual_scale = true if it is right)",
                );
            } else if across < 0.5 {
                pr.fix(
                    k!["wall", i, "scale"],
                    format!("the mesh is {} particle diameters across ({} m): a unit mix-up?", sig(across), sig(m.info().size())),
                    "if the STL is in metres but scaled, check scale (or allow_unusual_scale = true if it is right)",
                );
            } else if let Some((a, b)) = w.swept_bounds() {
                let gap = (a - hi).max(lo - b).max(Vec3::ZERO).length();
                if gap > m.info().size() + (hi - lo).length() {
                    pr.fix(
                        k!["wall", i, "translate"],
                        format!("the mesh lies {} m away from every particle (mesh {} .. {})", sig(gap), point(a), point(b)),
                        "check translate, rotate and scale (or allow_unusual_scale = true if it is right)",
                    );
                }
            }
        }
    }
}

/// The shape of wall `i`, read by its kind ([`crate::engine::wall::SHAPES`]) from its keys.
fn wall_shape(
    pr: &mut Problems,
    i: usize,
    w: &WallEntry,
    case_file: &Path,
    warnings: &mut Vec<String>,
) -> Option<Shape> {
    let Some(kind) = crate::engine::wall::shape_kind(&w.kind) else {
        let kinds: Vec<&str> = crate::engine::wall::SHAPES
            .iter()
            .map(|k| k.keys.name)
            .collect();
        pr.fix(
            k!["wall", i, "kind"],
            format!("unknown wall kind \"{}\"", w.kind),
            format!("use one of {kinds:?} (docs/case-file.md, [[wall]])"),
        );
        return None;
    };
    let title = format!("the {} wall \"{}\"", kind.keys.name, w.name);
    let base = k!["wall", i];
    let mut section = Section::part_of(&kind.keys, base, &w.shape, pr.text(), title);
    let shape = if section.failed() {
        None
    } else {
        let mut input = ShapeInput {
            wall: &w.name,
            case_file,
            warnings,
        };
        (kind.read)(&mut section, &mut input)
    };
    let (problems, notes) = section.finish();
    let ok = problems.is_empty();
    pr.list.extend(problems);
    pr.notes.extend(notes);
    shape.filter(|_| ok)
}

pub(super) fn wall_motion(pr: &mut Problems, i: usize, w: &WallEntry, shape: &Shape) -> Motion {
    let Some(r) = &w.rotation else {
        return Motion::Fixed;
    };
    if !r.rpm.is_finite() {
        pr.fix(
            k!["wall", i, "rotation", "rpm"],
            "rpm must be finite",
            "rpm = 20",
        );
    }
    if !(r.start >= 0.0 && r.start.is_finite()) {
        pr.fix(
            k!["wall", i, "rotation", "start"],
            format!("start must be >= 0, got {}", r.start),
            "start = 0 starts at once",
        );
    }
    if !(r.ramp >= 0.0 && r.ramp.is_finite()) {
        pr.fix(
            k!["wall", i, "rotation", "ramp"],
            format!("ramp must be >= 0, got {}", r.ramp),
            "ramp = 0 is a step to full speed",
        );
    }
    let (point, axis) = shape.natural_axis();
    let axis = match (r.axis, shape) {
        (Some(a), _) => pr
            .direction(k!["wall", i, "rotation", "axis"], a)
            .unwrap_or(axis),
        (None, s) if s.turns_about_natural_axis() => axis,
        (None, _) => {
            // A disc's or plane's normal says which side the particles are on, not which way
            // it turns: defaulting to it would turn a drum's two end caps in opposite senses.
            pr.fix(
                k!["wall", i, "rotation"],
                format!(
                    "a rotating {} needs rotation.axis (its normal only says which side the particles are on)",
                    shape.kind()
                ),
                "add axis = [...] to rotation, the same as the drum shell's axis",
            );
            axis
        }
    };
    let axis_point = match r.axis_point {
        Some(p) => pr
            .finite_point(k!["wall", i, "rotation", "axis_point"], p)
            .unwrap_or(point),
        None => point,
    };
    Motion::Rotating(Rotation {
        axis_point,
        axis,
        omega: r.rpm * std::f64::consts::TAU / 60.0,
        start: r.start,
        ramp: r.ramp,
    })
}

/// The openings of the mesh walls that a sphere of `particles` can pass through
/// ([`crate::engine::wall::holes`]), each as a warning naming the wall, where and how wide.
pub(super) fn hole_warnings(walls: &[Wall], particles: &[ParticleInit]) -> Vec<String> {
    let r_min = particles
        .iter()
        .map(|p| p.radius)
        .fold(f64::INFINITY, f64::min);
    if !r_min.is_finite() {
        return Vec::new();
    }
    crate::engine::wall::holes::holes(walls, r_min)
        .into_iter()
        .map(|h| {
            let names: Vec<String> = h
                .walls
                .iter()
                .map(|&w| format!("\"{}\"", walls[w].name))
                .collect();
            format!(
                "an opening {} m across at {} in the mesh {} {} ({} boundary edges that no other \
                 wall closes): spheres of radius {} m pass through it, and a run loses those that \
                 reach it (\"left the domain\"). If it is not meant (triangles missing from the \
                 STL), mend the mesh; an opening the particles should not reach needs no change",
                sig(h.across),
                point(h.at),
                if names.len() == 1 { "wall" } else { "walls" },
                names.join(", "),
                h.edges,
                sig(r_min),
            )
        })
        .collect()
}
