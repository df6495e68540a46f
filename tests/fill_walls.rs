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

/// The pilot mill of issue 40: 0.5 m across, 0.3 m long, six 30 x 30 mm lifter bars, written
/// into `dir` as `mill.stl`: `closed`, the shell with its lifters and end caps; otherwise the
/// open shell alone (normals out of the interior, as `tumble mesh drum` writes them).
fn pilot_mill(dir: &Path, closed: bool) -> tumble::api::geometry::DrumSpec {
    use tumble::api::geometry::{DrumSpec, LifterProfile, Lifters};
    let spec = DrumSpec {
        diameter: 0.5,
        length: 0.3,
        segments: 120,
        lifters: Some(Lifters {
            count: 6,
            height: 0.03,
            width: 0.03,
            profile: LifterProfile::Rectangle,
        }),
    };
    std::fs::create_dir_all(dir).unwrap();
    let triangles = spec.triangles(closed).unwrap();
    tumble::api::wall::stl::write(&dir.join("mill.stl"), &triangles).unwrap();
    spec
}

/// The pilot mill's case: steel balls and ore, each by a log-normal mass distribution and a
/// filling, the ore listed first, with `ends` (the end caps' walls of an open shell), turning at 70% of the critical speed 42.3 / sqrt(D) rpm
/// (59.8 rpm).
fn pilot_case(method: &str, ball_j: f64, ore_j: f64, ends: &str) -> String {
    format!(
        r#"
[simulation]
dt = 2e-6
duration = 1.0
allow_large_dt = true
domain = {{ min = [-0.3, -0.3, -0.2], max = [0.3, 0.3, 0.2] }}

[model]
normal = "hertz"
normal_damping = "mindlin"
tangential = "mindlin"

[[material]]
name = "ore"
youngs_modulus = 1.0e8
poisson = 0.25
density = 2700.0

[[material]]
name = "steel"
youngs_modulus = 2.0e8
poisson = 0.3
density = 7800.0

[[pair]]
materials = ["ore", "ore"]
friction = 0.5
restitution = 0.3

[[pair]]
materials = ["ore", "steel"]
friction = 0.5
restitution = 0.3

[[pair]]
materials = ["steel", "steel"]
friction = 0.3
restitution = 0.5

[[wall]]
name = "mill"
kind = "mesh"
material = "steel"
file = "mill.stl"
rotation = {{ rpm = 41.9, axis = [0.0, 0.0, 1.0], axis_point = [0.0, 0.0, 0.0] }}
{ends}

[[particles]]
material = "ore"
filling = {ore_j}
method = "{method}"
region = {{ kind = "cylinder", centre = [0.0, 0.0, 0.0], axis = [0.0, 0.0, 1.0], radius = 0.25, length = 0.3 }}
radius_distribution = {{ kind = "log_normal", by = "mass", median_radius = 0.008, geometric_std = 1.3, min_radius = 0.005, max_radius = 0.012 }}

[[particles]]
material = "steel"
filling = {ball_j}
method = "{method}"
region = {{ kind = "cylinder", centre = [0.0, 0.0, 0.0], axis = [0.0, 0.0, 1.0], radius = 0.25, length = 0.3 }}
radius_distribution = {{ kind = "log_normal", by = "mass", median_radius = 0.02, geometric_std = 1.2, min_radius = 0.015, max_radius = 0.025 }}
"#
    )
}

/// The end caps of the open pilot mill, as analytic discs.
const DISC_ENDS: &str = r#"
[[wall]]
name = "back"
kind = "disc"
material = "steel"
centre = [0.0, 0.0, -0.15]
normal = [0.0, 0.0, 1.0]
radius = 0.26

[[wall]]
name = "front"
kind = "disc"
material = "steel"
centre = [0.0, 0.0, 0.15]
normal = [0.0, 0.0, -1.0]
radius = 0.26
"#;

/// Distance from `(x, y)` to lifter `k` of `lifters` bars of `height` and `width` on a shell
/// of `radius` (bar k centred at the angle 2 pi k / lifters), 0 inside.
fn bar_distance(x: f64, y: f64, k: usize, lifters: usize, radius: f64, size: f64) -> f64 {
    let a = std::f64::consts::TAU * k as f64 / lifters as f64;
    let (u, v) = (x * a.cos() + y * a.sin(), -x * a.sin() + y * a.cos());
    let du = ((radius - size) - u).max(u - radius).max(0.0);
    let dv = (v.abs() - 0.5 * size).max(0.0);
    du.hypot(dv)
}

#[test]
fn the_pilot_mill_fills_to_its_filling_by_material_with_no_sphere_in_a_wall() {
    for (closed, method) in [(true, "random"), (false, "random"), (true, "layers")] {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("pilot-{closed}-{method}"));
        let spec = pilot_mill(&dir, closed);
        let ends = if closed { "" } else { DISC_ENDS };
        let (ball_j, ore_j) = (0.2, 0.1);
        let text = pilot_case(method, ball_j, ore_j, ends);
        let scene = tumble::api::load_str(&text, &dir.join("case.toml"))
            .unwrap_or_else(|e| panic!("{closed} {method}: {e}"));
        let (r_shell, size, half) = (0.25, 0.03, 0.15);
        // The facets of 120 segments lie inside the circle by at most R (1 - cos(pi/120)).
        let sagitta = r_shell * (1.0 - (std::f64::consts::PI / 120.0).cos());
        for p in &scene.particles {
            let (x, r) = (p.position, p.radius);
            assert!(
                x.truncate().length() + r <= r_shell + 1e-12,
                "{x} is behind the shell"
            );
            assert!(x.z.abs() + r <= half + 1e-12, "{x} is beyond an end");
            for k in 0..6 {
                assert!(
                    bar_distance(x.x, x.y, k, 6, r_shell, size) >= r - sagitta,
                    "{x} ({method}) touches or lies inside lifter {k}"
                );
            }
        }
        // No two spheres overlap.
        let ps = &scene.particles;
        for (i, a) in ps.iter().enumerate() {
            for b in &ps[i + 1..] {
                let gap = (a.position - b.position).length() - a.radius - b.radius;
                assert!(gap >= 0.0, "{} and {} overlap", a.position, b.position);
            }
        }
        // Each material's solid volume is its filling's, J (1 - 0.4) of the mill's free
        // volume: the profile's area (shoelace) times the length. Within half the largest
        // sphere (the nearest sphere) and the sampling of the free volume (three standard
        // errors, 0.4%: about 4,000 cells cut by the outline, at most 32 of 25,700 points).
        let profile = spec.profile().unwrap();
        let area: f64 = (0..profile.len())
            .map(|k| {
                let (a, b) = (profile[k], profile[(k + 1) % profile.len()]);
                0.5 * (a[0] * b[1] - b[0] * a[1])
            })
            .sum();
        let free = area * 0.3;
        for (material, j, r_max) in [(0u16, ore_j, 0.012f64), (1, ball_j, 0.025)] {
            let solid: f64 = ps
                .iter()
                .filter(|p| p.material == material)
                .map(|p| 4.0 / 3.0 * std::f64::consts::PI * p.radius.powi(3))
                .sum();
            let target = j * 0.6 * free;
            let slack = 0.5 * 4.0 / 3.0 * std::f64::consts::PI * r_max.powi(3) + 0.004 * target;
            assert!(
                (solid - target).abs() <= slack,
                "{closed} {method}: material {material}: {solid} vs {target} (+- {slack})"
            );
        }
    }
}

#[test]
fn a_fill_by_mass_places_that_mass_and_bad_targets_are_refused() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("pilot-mass");
    pilot_mill(&dir, true);
    let file = dir.join("case.toml");
    let text = pilot_case("random", 0.2, 0.1, "").replace("filling = 0.2", "mass = 40.0");
    let scene = tumble::api::load_str(&text, &file).unwrap();
    let mass: f64 = scene
        .particles
        .iter()
        .filter(|p| p.material == 1)
        .map(|p| 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * p.radius.powi(3))
        .sum();
    // To the nearest ball: within half the largest ball's mass (0.51 kg at 25 mm).
    let half_ball = 0.5 * 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.025f64.powi(3);
    assert!((mass - 40.0).abs() <= half_ball, "{mass} kg");
    assert!(
        scene
            .notes
            .iter()
            .any(|n| n.starts_with("particles[1]: mass 40 kg:")),
        "{:?}",
        scene.notes
    );
    for (edit, key, words) in [
        (
            "filling = 0.2",
            "filling = 0.2\ncount = 10",
            "exactly one of `count`",
        ),
        (
            "filling = 0.2",
            "filling = 1.5",
            "filling must be in (0, 1]",
        ),
        (
            "filling = 0.2",
            "filling = 0.2\nporosity = 1.0",
            "porosity must be in [0, 1)",
        ),
        (
            "filling = 0.2",
            "mass = 10.0\nporosity = 0.4",
            "`porosity` only applies",
        ),
        (
            "filling = 0.2",
            "mass = -1.0",
            "mass must be a positive number",
        ),
    ] {
        let Err(e) =
            tumble::api::load_str(&text.replace("mass = 40.0", edit).replace(edit, key), &file)
        else {
            panic!("{key} was accepted");
        };
        assert!(e.to_string().contains("particles[1]"), "{key}: {e}");
        assert!(e.to_string().contains(words), "{key}: {e}");
    }
}

#[test]
fn a_patch_missing_from_an_stl_is_named_as_an_opening_the_balls_pass() {
    // The shipped ball mill's shell with its triangles within 8 degrees of -67.5 degrees (midway
    // between the lifters at -90 and -45, where the charge lies) taken out: a gap 42 mm wide
    // and the mill's length, which the 10 mm balls pass. `check` names it: its wall, its
    // edges (the two long sides; the short ones lie on the end walls) and where (the end
    // walls' rims across the gap are open too, but beyond them is the outside). The whole
    // shell, whose rims meet the end walls, has none, and neither has the shell with one
    // triangle out (a sliver 7.9 mm wide, narrower than a ball).
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let case = repo.join("cases/ball-mill.toml");
    let text = std::fs::read_to_string(&case).unwrap();
    let openings = |scene: &tumble::api::Scene| -> Vec<String> {
        let found = scene.warnings.iter().filter(|w| w.contains("opening"));
        found.cloned().collect()
    };
    let shipped = tumble::api::load_str(&text, &case).unwrap();
    assert!(openings(&shipped).is_empty(), "{:?}", shipped.warnings);
    let shell = tumble::api::wall::stl::read(&repo.join("geometry/ball-mill-shell.stl")).unwrap();
    let centroid = |t: &[Vec3; 3]| (t[0] + t[1] + t[2]) / 3.0;
    let angle = |t: &[Vec3; 3]| centroid(t).y.atan2(centroid(t).x).to_degrees();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fill-walls-holed");
    std::fs::create_dir_all(&dir).unwrap();
    let from = "file = \"../geometry/ball-mill-shell.stl\"";
    assert_eq!(text.matches(from).count(), 1);
    let with_shell = |name: &str, keep: &dyn Fn(&[Vec3; 3]) -> bool| {
        let kept: Vec<[Vec3; 3]> = shell.iter().copied().filter(|t| keep(t)).collect();
        let path = dir.join(name);
        tumble::api::wall::stl::write(&path, &kept).unwrap();
        let to = format!("file = \"{}\"", path.display());
        (
            kept.len(),
            tumble::api::load_str(&text.replace(from, &to), &case).unwrap(),
        )
    };
    let (kept, scene) = with_shell("patch.stl", &|t| (angle(t) + 67.5).abs() > 8.0);
    assert!(shell.len() - kept >= 8, "{} of {}", kept, shell.len());
    let found = openings(&scene);
    assert_eq!(found.len(), 1, "{:?}", scene.warnings);
    let w = &found[0];
    for says in [
        "in the mesh wall \"shell\" (2 boundary edges",
        "spheres of radius 0.01 m pass through it",
    ] {
        assert!(w.contains(says), "{says} not in {w}");
    }
    // Across: the gap's diagonal, its 0.1 m length by its 16 degrees of the 0.15 m circle.
    let chord = 2.0 * 0.15 * (8f64).to_radians().sin();
    let across: f64 = w[w.find("an opening ").unwrap() + 11..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (across - 0.1f64.hypot(chord)).abs() < 0.05 * chord,
        "{across} m, {w}"
    );
    // Where: half way along, at -67.5 degrees on the shell.
    let at = &w[w.find(" at [").unwrap() + 5..];
    let xyz: Vec<f64> = at[..at.find(']').unwrap()]
        .split(", ")
        .map(|v| v.parse().unwrap())
        .collect();
    let degrees = xyz[1].atan2(xyz[0]).to_degrees();
    assert!(xyz[2].abs() < 1e-3 && (degrees + 67.5).abs() < 1.0, "{w}");
    // One triangle out: beside a lifter's foot (the lowest two, either side of the bar at -90
    // degrees: 9.7 mm wide) and in the middle of the gap between lifters.
    let lowest = shell
        .iter()
        .map(|t| centroid(t).y)
        .fold(f64::INFINITY, f64::min);
    let (kept, sliver) = with_shell("sliver.stl", &|t| centroid(t).y != lowest);
    assert_eq!(kept, shell.len() - 2);
    assert!(openings(&sliver).is_empty(), "{:?}", sliver.warnings);
    let middle = (0..shell.len())
        .min_by(|&a, &b| {
            (angle(&shell[a]) + 67.5)
                .abs()
                .total_cmp(&(angle(&shell[b]) + 67.5).abs())
        })
        .unwrap();
    let (kept, one) = with_shell("one.stl", &|t| *t != shell[middle]);
    assert_eq!(kept, shell.len() - 1);
    assert!(openings(&one).is_empty(), "{:?}", one.warnings);
}
