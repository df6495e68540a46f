//! Walls of the case file (`[[wall]]`): their shapes (planes, cylinders, discs, STL meshes), motions, and where the meshes sit against the particles.

use super::KeySeg;
use super::particles::*;
use super::problems::{Materials, Problems};
use super::schema::*;
use crate::Vec3;
use crate::kinematics::{Motion, Rotation};
use crate::particles::ParticleInit;
use crate::wall::{CylinderShell, Disc, MeshShape, Plane, Shape, Wall, stl};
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
            if case.walls[i].allow_unusual_scale {
                continue;
            }
            let across = m.info().size() / (2.0 * r_max);
            if across > 1e4 {
                pr.fix(
                    k!["wall", i, "scale"],
                    format!("the mesh is {across:.3e} particle diameters across ({:.4e} m): a unit mix-up?", m.info().size()),
                    "if the STL is in millimetres set scale = 0.001 (or allow_unusual_scale = true if it is right)",
                );
            } else if across < 0.5 {
                pr.fix(
                    k!["wall", i, "scale"],
                    format!("the mesh is {across:.3e} particle diameters across ({:.4e} m): a unit mix-up?", m.info().size()),
                    "if the STL is in metres but scaled, check scale (or allow_unusual_scale = true if it is right)",
                );
            } else if let Some((a, b)) = w.swept_bounds() {
                let gap = (a - hi).max(lo - b).max(Vec3::ZERO).length();
                if gap > m.info().size() + (hi - lo).length() {
                    pr.fix(
                        k!["wall", i, "translate"],
                        format!("the mesh lies {gap:.4e} m away from every particle (mesh {:?} .. {:?})", a.to_array(), b.to_array()),
                        "check translate, rotate and scale (or allow_unusual_scale = true if it is right)",
                    );
                }
            }
        }
    }
}

/// Keys each wall kind takes, for the message about a key that does not belong.
pub(super) fn wall_keys(kind: WallKind) -> &'static [&'static str] {
    match kind {
        WallKind::Plane => &["point", "normal"],
        WallKind::Cylinder => &["centre", "axis", "radius", "length"],
        WallKind::Disc => &["centre", "normal", "radius", "inner_radius"],
        WallKind::Mesh => &[
            "file",
            "scale",
            "rotate",
            "translate",
            "coplanar_degrees",
            "allow_unusual_scale",
        ],
    }
}

/// The keys of wall `i` of kind `w.kind`, for the messages of its shape's reader.
struct WallKeys {
    i: usize,
    kind_name: &'static str,
    allowed: &'static [&'static str],
}

impl WallKeys {
    /// A required vector.
    fn need(&self, pr: &mut Problems, v: Option<[f64; 3]>, key: &str) -> Option<[f64; 3]> {
        let (kind_name, allowed) = (self.kind_name, self.allowed);
        pr.required(
            k!["wall", self.i, key],
            v,
            &format!("{key} (a {kind_name} wall takes {allowed:?})"),
        )
    }

    /// A required point, finite.
    fn point(&self, pr: &mut Problems, v: Option<[f64; 3]>, key: &str) -> Option<Vec3> {
        self.need(pr, v, key)
            .and_then(|p| pr.finite_point(k!["wall", self.i, key], p))
    }

    /// A required direction, normalised.
    fn direction(&self, pr: &mut Problems, v: Option<[f64; 3]>, key: &str) -> Option<Vec3> {
        self.need(pr, v, key)
            .and_then(|n| pr.direction(k!["wall", self.i, key], n))
    }

    /// A required length, positive.
    fn length(&self, pr: &mut Problems, v: Option<f64>, key: &str) -> Option<f64> {
        let (kind_name, allowed) = (self.kind_name, self.allowed);
        let v = pr.required(
            k!["wall", self.i, key],
            v,
            &format!("{key} (a {kind_name} wall takes {allowed:?})"),
        )?;
        pr.positive(k!["wall", self.i, key], v, key).then_some(v)
    }
}

/// Whether wall `i` gives only keys of its kind (each other one is a problem).
fn only_its_keys(pr: &mut Problems, i: usize, w: &WallEntry, keys: &WallKeys) -> bool {
    let present: [(&str, bool); 13] = [
        ("point", w.point.is_some()),
        ("normal", w.normal.is_some()),
        ("centre", w.centre.is_some()),
        ("axis", w.axis.is_some()),
        ("radius", w.radius.is_some()),
        ("length", w.length.is_some()),
        ("inner_radius", w.inner_radius.is_some()),
        ("file", w.file.is_some()),
        ("scale", w.scale.is_some()),
        ("rotate", w.rotate.is_some()),
        ("translate", w.translate.is_some()),
        ("coplanar_degrees", w.coplanar_degrees.is_some()),
        ("allow_unusual_scale", w.allow_unusual_scale),
    ];
    let (kind_name, allowed) = (keys.kind_name, keys.allowed);
    let mut ok = true;
    for (key, is) in present {
        if is && !allowed.contains(&key) {
            pr.fix(
                k!["wall", i, key],
                format!("`{key}` is not a key of a {kind_name} wall"),
                format!("a {kind_name} takes {allowed:?}"),
            );
            ok = false;
        }
    }
    ok
}

/// The shape of wall `i`, its keys checked against its kind.
pub(super) fn wall_shape(
    pr: &mut Problems,
    i: usize,
    w: &WallEntry,
    case_file: &Path,
    warnings: &mut Vec<String>,
) -> Option<Shape> {
    let kind_name = match w.kind {
        WallKind::Plane => "plane",
        WallKind::Cylinder => "cylinder",
        WallKind::Disc => "disc",
        WallKind::Mesh => "mesh",
    };
    let keys = WallKeys {
        i,
        kind_name,
        allowed: wall_keys(w.kind),
    };
    let ok = only_its_keys(pr, i, w, &keys);
    let shape = match w.kind {
        WallKind::Plane => {
            let point = keys.point(pr, w.point, "point");
            let normal = keys.direction(pr, w.normal, "normal");
            Some(Shape::Plane(Plane {
                point: point?,
                normal: normal?,
            }))
        }
        WallKind::Cylinder => {
            let centre = keys.point(pr, w.centre, "centre");
            let axis = keys.direction(pr, w.axis, "axis");
            let radius = keys.length(pr, w.radius, "radius");
            let length = keys.length(pr, w.length, "length");
            Some(Shape::Cylinder(CylinderShell {
                centre: centre?,
                axis: axis?,
                radius: radius?,
                half_length: 0.5 * length?,
            }))
        }
        WallKind::Disc => disc_shape(pr, w, &keys).map(Shape::Disc),
        WallKind::Mesh => {
            mesh_shape(pr, i, w, case_file, warnings).map(|m| Shape::Mesh(Box::new(m)))
        }
    };
    if ok { shape } else { None }
}

/// A disc wall, full or a ring.
fn disc_shape(pr: &mut Problems, w: &WallEntry, keys: &WallKeys) -> Option<Disc> {
    let centre = keys.point(pr, w.centre, "centre");
    let normal = keys.direction(pr, w.normal, "normal");
    let radius = keys.length(pr, w.radius, "radius");
    let inner = w.inner_radius.unwrap_or(0.0);
    if let Some(r) = radius
        && !(inner >= 0.0 && inner < r)
    {
        pr.fix(
            k!["wall", keys.i, "inner_radius"],
            format!("inner_radius must lie in [0, radius), got {inner}"),
            "leave it out for a full disc",
        );
    }
    Some(Disc {
        centre: centre?,
        normal: normal?,
        radius: radius?,
        inner_radius: inner,
    })
}

/// Loads, transforms and checks a mesh wall's STL.
pub(super) fn mesh_shape(
    pr: &mut Problems,
    i: usize,
    w: &WallEntry,
    case_file: &Path,
    warnings: &mut Vec<String>,
) -> Option<MeshShape> {
    let name = pr.required(
        k!["wall", i, "file"],
        w.file.as_deref(),
        "file (the STL, relative to the case file)",
    )?;
    let path = case_file.parent().unwrap_or(Path::new(".")).join(name);
    let scale = w.scale.unwrap_or(1.0);
    if !pr.positive(k!["wall", i, "scale"], scale, "scale") {
        return None;
    }
    if w.coplanar_degrees.is_some() {
        pr.fix(
            k!["wall", i, "coplanar_degrees"],
            "coplanar_degrees is gone: at a concave crease a sphere's contacts with the two faces \
             now share its contact disc, at any crease angle (docs/physics.md, mesh walls)",
            "delete the key",
        );
        return None;
    }
    let rotation = match &w.rotate {
        Some(r) => {
            let axis = pr.direction(k!["wall", i, "rotate", "axis"], r.axis)?;
            if !r.degrees.is_finite() {
                pr.fix(
                    k!["wall", i, "rotate", "degrees"],
                    "degrees must be finite",
                    "degrees = 90",
                );
                return None;
            }
            crate::Quat::from_axis_angle(axis, r.degrees.to_radians())
        }
        None => crate::Quat::IDENTITY,
    };
    let translate = match w.translate {
        Some(t) => pr.finite_point(k!["wall", i, "translate"], t)?,
        None => Vec3::ZERO,
    };
    let raw = match stl::read(&path) {
        Ok(t) => t,
        Err(e) => {
            let fix = match &e {
                stl::StlError::Io { source, .. } => read_fix(source),
                _ => "export the mesh again as ASCII or binary STL",
            };
            pr.fix(k!["wall", i, "file"], e.to_string(), fix);
            return None;
        }
    };
    let placed: Vec<[Vec3; 3]> = raw
        .iter()
        .map(|t| t.map(|v| rotation * (v * scale) + translate))
        .collect();
    let mesh = match MeshShape::from_triangles(&placed) {
        Ok(m) => m,
        Err(e) => {
            pr.fix(
                k!["wall", i, "file"],
                format!("{}: {e}", path.display()),
                "check the export of the mesh",
            );
            return None;
        }
    };
    mesh_warnings(&w.name, &path, &mesh, warnings);
    Some(mesh)
}

/// What the user should fix in the mesh of wall `wall`, read from `path`, though it runs.
fn mesh_warnings(wall: &str, path: &Path, mesh: &MeshShape, warnings: &mut Vec<String>) {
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
             depend on winding, but the mesh's inside and outside are ambiguous. Fix: re-orient the \
             triangles consistently",
            info.inconsistent_edges
        ));
    }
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
        (None, Shape::Cylinder(_)) => axis,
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
