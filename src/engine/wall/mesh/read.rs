//! `kind = "mesh"`: a wall read from an STL file, scaled, rotated and moved into place, with
//! the warnings its repairs raise.

use super::{MeshShape, ParticleSide};
use crate::base::case_errors::KeySeg;
use crate::base::section::{KeyType, Section, SectionInfo, SectionKey, three};
use crate::base::section::{Fallback, Range};
use crate::engine::wall::{Shape, ShapeInput, ShapeKind, stl};
use crate::{Quat, Vec3};
use std::path::Path;

/// `kind = "mesh"`.
pub const KIND: ShapeKind = ShapeKind {
    keys: SectionInfo {
        name: "mesh",
        summary: "A triangle mesh from an STL file (ASCII or binary): a liner with lifters, a \
                  whole drum. Scaled, then rotated, then translated.",
        keys: &[
            SectionKey {
                name: "file",
                kind: KeyType::Name {
                    default: Fallback::Required,
                },
                unit: "-",
                doc: "the STL file, relative to the case file's folder",
            },
            SectionKey {
                name: "scale",
                kind: KeyType::Number {
                    default: Fallback::Value(1.0),
                    range: Range::Positive,
                },
                unit: "-",
                doc: "factor from the file's units to metres, 0.001 for millimetres",
            },
            SectionKey {
                name: "rotate",
                kind: KeyType::Table {
                    default: Fallback::Derived("none"),
                    what: "`{ axis = [..], degrees = .. }`",
                },
                unit: "-",
                doc: "a rotation applied after scaling, counter-clockwise about `axis`",
            },
            SectionKey {
                name: "translate",
                kind: KeyType::Vector {
                    default: Fallback::Derived("none"),
                },
                unit: "m",
                doc: "a translation applied after rotating",
            },
            SectionKey {
                name: "allow_unusual_scale",
                kind: KeyType::Flag { default: false },
                unit: "-",
                doc: "accept a mesh more than 1e4 or less than 0.5 particle diameters across, \
                      or far from every particle (otherwise an error: a unit mix-up or a \
                      misplacement)",
            },
            SectionKey {
                name: "particle_side",
                kind: KeyType::Name {
                    default: Fallback::Derived("`\"auto\"`"),
                },
                unit: "-",
                doc: "the side of the surface the particles are on, where fills keep their \
                      spheres (never inside a lifter bar or behind a liner): `front`, the side \
                      the triangles' normals point to (vertices counter-clockwise seen from \
                      there); `back`; `both` for a surface with no inside (a baffle); `auto`, \
                      the side on which the greater part of each fill region lies, refused \
                      when a region lies more than a quarter on the other side",
            },
            SectionKey {
                name: "coplanar_degrees",
                kind: KeyType::Number {
                    default: Fallback::Derived("none"),
                    range: Range::NonNegative,
                },
                unit: "degree",
                doc: "removed: an error if given. A concave crease's contacts now share their \
                      contact disc at any crease angle",
            },
        ],
    },
    read,
};

fn key(name: &str) -> KeySeg {
    KeySeg::Key(name.into())
}

/// Loads, transforms and checks a mesh wall's STL.
fn read(s: &mut Section<'_>, input: &mut ShapeInput<'_>) -> Option<Shape> {
    if s.has("coplanar_degrees") {
        s.problem(
            &[key("coplanar_degrees")],
            "coplanar_degrees is gone: at a concave crease a sphere's contacts with the two faces \
             now share its contact disc, at any crease angle (docs/physics.md, mesh walls)",
            "delete the key",
        );
        return None;
    }
    let name = s.name("file")?;
    let path = input.case_file.parent().unwrap_or(Path::new(".")).join(name);
    let scale = s.number("scale")?;
    let rotation = rotation(s)?;
    let translate = if s.has("translate") {
        s.vector("translate")?
    } else {
        Vec3::ZERO
    };
    let raw = match stl::read(&path) {
        Ok(t) => t,
        Err(e) => {
            let fix = match &e {
                stl::StlError::Io { source, .. } => crate::base::case_errors::read_fix(source),
                _ => "export the mesh again as ASCII or binary STL",
            };
            s.problem(&[key("file")], e.to_string(), fix);
            return None;
        }
    };
    let placed: Vec<[Vec3; 3]> = raw
        .iter()
        .map(|t| t.map(|v| rotation * (v * scale) + translate))
        .collect();
    let mesh = match MeshShape::from_triangles(&placed) {
        Ok(mut m) => {
            m.particle_side = particle_side(s)?;
            m
        }
        Err(e) => {
            s.problem(
                &[key("file")],
                format!("{}: {e}", path.display()),
                "check the export of the mesh",
            );
            return None;
        }
    };
    warnings(input.wall, &path, &mesh, input.warnings);
    Some(Shape::Mesh(Box::new(mesh)))
}

/// `particle_side`, `auto` unless given.
fn particle_side(s: &mut Section<'_>) -> Option<ParticleSide> {
    let side = match s.name("particle_side") {
        None | Some("auto") => ParticleSide::Auto,
        Some("front") => ParticleSide::Front,
        Some("back") => ParticleSide::Back,
        Some("both") => ParticleSide::Both,
        Some(other) => {
            s.problem(
                &[key("particle_side")],
                format!("unknown particle_side \"{other}\""),
                "give \"auto\", \"front\" (the side the triangles' normals point to), \"back\" or \"both\"",
            );
            return None;
        }
    };
    Some(side)
}

/// `rotate = { axis, degrees }`, or none.
fn rotation(s: &mut Section<'_>) -> Option<Quat> {
    let Some(table) = s.table("rotate") else {
        return Some(Quat::IDENTITY);
    };
    let mut ok = true;
    for k in table.keys().filter(|k| !["axis", "degrees"].contains(&k.as_str())) {
        s.problem(
            &[key("rotate"), key(k)],
            format!("unknown key `{k}` in rotate"),
            "rotate takes `axis` and `degrees`",
        );
        ok = false;
    }
    let axis = match table.get("axis").map(three) {
        Some(Some(a)) if Vec3::from_array(a).length() > 0.0 => {
            Some(Vec3::from_array(a).normalize())
        }
        _ => {
            s.problem(
                &[key("rotate"), key("axis")],
                "rotate.axis must be three finite numbers of non-zero length",
                "axis = [0, 0, 1]",
            );
            None
        }
    };
    let degrees = match table.get("degrees") {
        Some(toml::Value::Float(x)) if x.is_finite() => Some(*x),
        Some(toml::Value::Integer(i)) => Some(*i as f64),
        _ => {
            s.problem(
                &[key("rotate"), key("degrees")],
                "rotate.degrees must be a finite number",
                "degrees = 90",
            );
            None
        }
    };
    if !ok {
        return None;
    }
    Some(Quat::from_axis_angle(axis?, degrees?.to_radians()))
}

/// What the user should fix in the mesh of wall `wall`, read from `path`, though it runs.
fn warnings(wall: &str, path: &Path, mesh: &MeshShape, warnings: &mut Vec<String>) {
    let info = mesh.info();
    let file = path.display();
    if info.removed_degenerate > 0 {
        warnings.push(format!(
            "wall \"{wall}\" ({file}): {} degenerate (zero-area) triangles removed. Fix: clean the mesh in the CAD export",
            info.removed_degenerate
        ));
    }
    if info.removed_duplicate > 0 {
        warnings.push(format!(
            "wall \"{wall}\" ({file}): {} duplicate triangles removed. Fix: export each surface once",
            info.removed_duplicate
        ));
    }
    if info.non_manifold_edges > 0 {
        warnings.push(format!(
            "wall \"{wall}\" ({file}): {} non-manifold edges (shared by more than two triangles). \
             Contacts stay one per physical contact, but the surface is probably not what was meant. \
             Fix: separate overlapping surfaces into their own walls",
            info.non_manifold_edges
        ));
    }
    if info.unwelded_edges > 0 {
        warnings.push(format!(
            "wall \"{wall}\" ({file}): {} open edges lie on other open edges, their vertices a hair \
             apart but not the same, so the triangles there share no edge: a sphere on such a seam \
             gets an independent contact from each side, where a welded crease shares one contact \
             disc (docs/physics.md, mesh walls). Fix: weld the mesh's vertices in the export",
            info.unwelded_edges
        ));
    }
    if info.inconsistent_edges > 0 {
        warnings.push(format!(
            "wall \"{wall}\" ({file}): {} edges between triangles of opposite winding. Contacts do not \
             depend on winding, but the mesh's inside and outside are ambiguous: a fill keeps its \
             spheres clear of the surface but cannot keep them out of its inside. Fix: re-orient the \
             triangles consistently",
            info.inconsistent_edges
        ));
    }
}
