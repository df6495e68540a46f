//! Bad meshes: each gets a clear error or a named warning, never a panic or silent garbage.
//! Every case is a small hand-made STL.

#[path = "../../tests/common/mod.rs"]
mod common;
use common::*;
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("mesh_errors")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// An ASCII STL of the given triangles.
fn ascii(triangles: &[[[f64; 3]; 3]]) -> String {
    let mut s = String::from("solid test\n");
    for t in triangles {
        s += "facet normal 0 0 0\nouter loop\n";
        for v in t {
            s += &format!("vertex {} {} {}\n", v[0], v[1], v[2]);
        }
        s += "endloop\nendfacet\n";
    }
    s + "endsolid test\n"
}

/// The unit square at z = 0 as two triangles (consistently wound, open).
fn square(size: f64) -> Vec<[[f64; 3]; 3]> {
    let h = 0.5 * size;
    vec![
        [[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0]],
        [[-h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]],
    ]
}

/// A case with a mesh floor from `file` (extra wall keys in `keys`) and a sphere of radius
/// 0.01 m above it.
fn case(file: &Path, keys: &str) -> String {
    format!(
        "[simulation]\ndt = 1e-5\nduration = 0.1\n\n[model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n{}{}{}\
         [[wall]]\nname = \"floor\"\nkind = \"mesh\"\nmaterial = \"wall\"\nfile = \"{}\"\n{keys}\n\n\
         [[particles]]\nmaterial = \"ball\"\nradius = 0.01\npositions = [[0, 0, 0.05]]\n",
        material("ball", 1e8, 0.3, 2500.0),
        material("wall", 1e9, 0.3, 1000.0),
        pair("ball", "wall", 0.3, 0.5),
        file.display()
    )
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn rejected_with(text: &str, fragments: &[&str]) {
    let m = rejection(text).to_string();
    for f in fragments {
        assert!(m.contains(f), "expected {f:?} in:\n{m}");
    }
}

fn warned_with(text: &str, fragment: &str) {
    let s = scene(text);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains(fragment) && w.contains("wall \"floor\"")),
        "expected a warning with {fragment:?}: {:?}",
        s.warnings
    );
}

#[test]
fn a_good_mesh_is_accepted_without_warnings() {
    let d = dir("good");
    let p = write(&d, "floor.stl", ascii(&square(1.0)).as_bytes());
    let s = scene(&case(&p, ""));
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let report = tumble_cli::report::check_report(&s);
    assert!(
        report.contains("2 triangles, 4 vertices") && report.contains("open (4 boundary edges)"),
        "{report}"
    );
}

#[test]
fn unreadable_empty_and_truncated_files_are_errors() {
    let d = dir("broken");
    rejected_with(
        &case(&d.join("missing.stl"), ""),
        &["`wall[0].file`", "cannot read", "missing.stl"],
    );
    let p = write(&d, "empty.stl", b"");
    rejected_with(&case(&p, ""), &["is empty"]);
    let full = ascii(&square(1.0));
    let p = write(&d, "cut.stl", &full.as_bytes()[..full.len() / 2]);
    rejected_with(&case(&p, ""), &["not a valid ASCII STL"]);
    // A binary STL declaring 5 triangles but holding 2.
    let mut binary = vec![0u8; 84 + 2 * 50];
    binary[80] = 5;
    let p = write(&d, "short.stl", &binary);
    rejected_with(
        &case(&p, ""),
        &["declares 5 triangles", "hold 2", "truncated"],
    );
    let p = write(&d, "none.stl", b"solid x\nendsolid x\n");
    rejected_with(&case(&p, ""), &["has no triangles"]);
}

#[test]
fn non_finite_coordinates_are_errors() {
    let d = dir("nan");
    let tmp = d.join("square.stl");
    let triangles: Vec<[tumble::Vec3; 3]> = square(1.0)
        .iter()
        .map(|t| t.map(tumble::Vec3::from_array))
        .collect();
    tumble::api::wall::stl::write(&tmp, &triangles).unwrap();
    let mut bytes = std::fs::read(&tmp).unwrap();
    // Second triangle, first vertex, y coordinate.
    let at = 84 + 50 + 12 + 4;
    bytes[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    let p = write(&d, "nan.stl", &bytes);
    rejected_with(&case(&p, ""), &["triangle 1 has a non-finite coordinate"]);
}

#[test]
fn repairs_and_topology_problems_are_named_warnings() {
    let d = dir("repairs");
    let mut t = square(1.0);
    t.push([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]]);
    let p = write(&d, "degenerate.stl", ascii(&t).as_bytes());
    warned_with(&case(&p, ""), "1 degenerate (zero-area) triangles removed");

    let mut t = square(1.0);
    t.push(t[0]);
    let p = write(&d, "duplicate.stl", ascii(&t).as_bytes());
    warned_with(&case(&p, ""), "1 duplicate triangles removed");

    // A third triangle on the diagonal makes it shared by three triangles.
    let mut t = square(1.0);
    t.push([[-0.5, -0.5, 0.0], [0.5, 0.5, 0.0], [0.0, 0.0, -0.5]]);
    let p = write(&d, "non-manifold.stl", ascii(&t).as_bytes());
    warned_with(&case(&p, ""), "non-manifold edges");

    let mut t = square(1.0);
    t[1] = [t[1][0], t[1][2], t[1][1]];
    let p = write(&d, "flipped.stl", ascii(&t).as_bytes());
    warned_with(&case(&p, ""), "opposite winding");

    // A second square beside the first, its shared side's vertices 0.1 micrometre off: an
    // unwelded seam, which the crease rule cannot see.
    let mut t = square(1.0);
    let off = 0.5 + 1e-7;
    t.push([[off, -0.5, 0.0], [1.5, -0.5, 0.0], [1.5, 0.5, 0.0]]);
    t.push([[off, -0.5, 0.0], [1.5, 0.5, 0.0], [off, 0.5, 0.0]]);
    let p = write(&d, "seam.stl", ascii(&t).as_bytes());
    warned_with(&case(&p, ""), "2 open edges lie on other open edges");

    let t = vec![[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]];
    let p = write(&d, "all-degenerate.stl", ascii(&t).as_bytes());
    rejected_with(&case(&p, ""), &["all 1 triangles are degenerate"]);
}

#[test]
fn unit_mix_ups_and_misplaced_meshes_are_errors() {
    let d = dir("units");
    // A 1 m floor exported in millimetres and loaded without a scale: 1000 m across.
    let p = write(&d, "mm.stl", ascii(&square(1000.0)).as_bytes());
    rejected_with(
        &case(&p, ""),
        &["`wall[0].scale`", "unit mix-up", "scale = 0.001"],
    );
    scene(&case(&p, "scale = 0.001"));
    // Turning, the millimetre mesh's rim would move at kilometres per second, which the time
    // step cannot follow: the unit mix-up is named alone, before the time step is checked
    // (the time step's errors came first, blaming dt for the units).
    let turning = case(&p, "rotation = { rpm = 60, axis = [0, 0, 1] }");
    rejected_with(&turning, &["`wall[0].scale`", "unit mix-up"]);
    let m = rejection(&turning).to_string();
    assert!(!m.contains("dt"), "{m}");
    // A floor 1000 times too small.
    let p = write(&d, "tiny.stl", ascii(&square(0.001)).as_bytes());
    rejected_with(&case(&p, ""), &["unit mix-up"]);
    scene(&case(&p, "allow_unusual_scale = true"));
    // Far away from the particles.
    let p = write(&d, "floor.stl", ascii(&square(1.0)).as_bytes());
    rejected_with(
        &case(&p, "translate = [0, 0, 50]"),
        &["`wall[0].translate`", "away from every particle"],
    );
    // Mesh keys on the wrong kind, and a bad scale.
    rejected_with(
        &case(&p, "scale = -1"),
        &["scale must be a number > 0, got -1"],
    );
    let plane = case(&p, "").replace(
        "kind = \"mesh\"",
        "kind = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 0, 1]",
    );
    rejected_with(&plane, &["unknown key `file` in the plane wall"]);
}
