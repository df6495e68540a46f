//! Fills that know the inside of mesh walls (issue 40, item 1): the shipped lifter drum's
//! meshes filled over their whole radius, lifters included, place no sphere inside a lifter
//! bar or behind the shell, and `check` says how much of the region lies behind the walls.

use std::path::Path;
use tumble::api::Vec3;

/// The lifter drum of `cases/lifter-drum.toml` (geometry/README.md): inner radius 0.1205 m,
/// eight 12 x 12 mm bars, the first centred on +x.
const RADIUS: f64 = 0.1205;
const LIFTER: f64 = 0.012;

fn case_path() -> &'static Path {
    Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cases/lifter-drum.toml"
    ))
}

/// The lifter drum case with its fill region widened to the shell's radius and `count`
/// spheres of radius `r`.
fn widened(count: u32, r: f64) -> String {
    std::fs::read_to_string(case_path())
        .unwrap()
        .replace("dt = 1e-6", "dt = 5e-7")
        .replace("count = 1200", &format!("count = {count}"))
        .replace("radius = 0.00507", &format!("radius = {r}"))
        .replace("radius = 0.1085", &format!("radius = {RADIUS}"))
}

/// Distance from the point `(x, y)` to lifter bar `k`'s cross-section, the rectangle from
/// the shell inwards `LIFTER` deep and `LIFTER` wide about the angle `k pi / 4` (its base
/// reaches out to the shell's arc, which lies within 0.15 mm of the chord), 0 inside.
fn lifter_distance(x: f64, y: f64, k: usize) -> f64 {
    let a = k as f64 * std::f64::consts::FRAC_PI_4;
    let (u, v) = (x * a.cos() + y * a.sin(), -x * a.sin() + y * a.cos());
    let du = ((RADIUS - LIFTER) - u).max(u - RADIUS).max(0.0);
    let dv = (v.abs() - 0.5 * LIFTER).max(0.0);
    du.hypot(dv)
}

#[test]
fn a_fill_over_the_lifters_places_no_sphere_inside_a_bar_or_behind_the_shell() {
    // Spheres of 3 mm radius fit wholly inside a 12 x 12 mm bar.
    let r = 0.003;
    let scene = tumble::api::load_str(&widened(2500, r), case_path()).unwrap();
    assert_eq!(scene.particles.len(), 2500);
    // The facets lie inside the circle by at most their sagitta, 1.84e-5 m (geometry/README.md).
    let sagitta = 1.84e-5;
    for p in &scene.particles {
        let Vec3 { x, y, .. } = p.position;
        assert!(
            x.hypot(y) + r <= RADIUS + 1e-12,
            "{} is behind the shell",
            p.position
        );
        for k in 0..8 {
            assert!(
                lifter_distance(x, y, k) >= r - sagitta,
                "{} touches or lies inside lifter {k}",
                p.position
            );
        }
    }
    // The bars' share of the region: 8 x 12 x 12 mm^2 of pi R^2 (2.53%), and the slivers
    // between the facets and the circle (0.010%), sampled to about 0.2%.
    let note = scene
        .notes
        .iter()
        .find(|n| n.contains("behind wall \"shell\""))
        .unwrap_or_else(|| panic!("no note of the shell in {:?}", scene.notes));
    assert!(
        note.starts_with("particles[0]: 2.5% of the region lies behind wall \"shell\""),
        "{note}"
    );
    // The end caps are flush with the region's ends: nothing lies behind them.
    assert!(!scene.notes.iter().any(|n| n.contains("wall \"front\"")));
}

/// The lifter drum's case with its fill region reaching 6 cm beyond the shell (to radius
/// 0.18 m), 55% of it behind the shell.
fn reaching_out() -> String {
    widened(500, 0.003)
        .replace("radius = 0.1205, length", "radius = 0.18, length")
        .replace(
            "domain = { min = [-0.15, -0.15, -0.05], max = [0.15, 0.15, 0.05] }",
            "domain = { min = [-0.2, -0.2, -0.05], max = [0.2, 0.2, 0.05] }",
        )
}

#[test]
fn a_region_mostly_behind_a_mesh_is_refused_unless_the_side_is_given() {
    let Err(e) = tumble::api::load_str(&reaching_out(), case_path()) else {
        panic!("a region 55% behind the shell was accepted");
    };
    let text = e.to_string();
    assert!(
        text.contains("particles[0].region") && text.contains("wall \"shell\""),
        "{text}"
    );
    assert!(text.contains("particle_side = \"front\""), "{text}");
    // Said: the particles are on the back of the shell's triangles (their normals point out
    // of the drum, geometry/README.md), so the 55% behind it is kept empty.
    let said = reaching_out().replace(
        "file = \"../geometry/lifter-drum-shell.stl\"",
        "file = \"../geometry/lifter-drum-shell.stl\"\nparticle_side = \"back\"",
    );
    let scene = tumble::api::load_str(&said, case_path()).unwrap();
    assert_eq!(scene.particles.len(), 500);
    for p in &scene.particles {
        assert!(p.position.truncate().length() + 0.003 <= RADIUS + 1e-12);
    }
    // 1 - (1 - 2.53%) (0.1205 / 0.18)^2 of the region: 56.4%, to the sampling's 0.2%.
    assert!(
        scene
            .notes
            .iter()
            .any(|n| n.starts_with("particles[0]: 56% of the region lies behind wall \"shell\"")),
        "{:?}",
        scene.notes
    );
    // A wrong word is refused with the choices.
    let Err(e) = tumble::api::load_str(&said.replace("\"back\"", "\"inside\""), case_path()) else {
        panic!("particle_side = \"inside\" was accepted");
    };
    assert!(e.to_string().contains("wall[0].particle_side"), "{e}");
}
