//! Wear parts (issue 24, item 3) against their closed forms: Archard's `k F s / H` for a
//! sphere sliding on a mesh plate under its weight, Finnie's `c m v^2 f(alpha) / (p psi K)`
//! for spheres striking it at known angles and speeds.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use tumble::Vec3;
use tumble::api::features::liner::{LinerLoads, asked};

/// The wear table the liner loads of scene `s` built, if they have one.
fn wear_of(s: &tumble::api::Scene) -> Option<tumble::api::features::wear::WearTable> {
    asked(s).and_then(|a| a.wear.clone())
}

const R: f64 = 0.01;
const RHO: f64 = 2500.0;
const E: f64 = 1e7;
const NU: f64 = 0.3;
const E_WALL: f64 = 1e12;
const G: f64 = 9.81;
const K_ARCHARD: f64 = 1e-4;
const HARDNESS: f64 = 2e9;
const FLOW_STRESS: f64 = 1e9;

fn scratch(name: &str) -> PathBuf {
    common::scratch("wear", name)
}

fn mass() -> f64 {
    tumble::api::material::sphere_mass(RHO, R)
}

/// Hertz static overlap `(m g / k_H)^(2/3)` of a sphere resting on the wall.
fn static_overlap() -> f64 {
    let e_star = 1.0 / ((1.0 - NU * NU) / E + (1.0 - NU * NU) / E_WALL);
    let k_h = 4.0 / 3.0 * e_star * R.sqrt();
    (mass() * G / k_h).powf(2.0 / 3.0)
}

/// The square [-0.5, 0.5]^2 at z = 0 in two triangles (split along y = x).
fn plate(dir: &Path) -> String {
    let (a, b, c, d) = (
        Vec3::new(-0.5, -0.5, 0.0),
        Vec3::new(0.5, -0.5, 0.0),
        Vec3::new(0.5, 0.5, 0.0),
        Vec3::new(-0.5, 0.5, 0.0),
    );
    stl(dir, "plate.stl", &[[a, b, c], [a, c, d]])
}

/// Spheres on the mesh plate, frictionless (no tangential force, so no spin: the contact
/// point slides at the centre's speed), with the wear parts `wear`.
fn case(file: &str, gravity: f64, wear: &str, particles: &str) -> String {
    format!(
        "[simulation]\ndt = 1e-5\nduration = 0.02\ngravity = [0, 0, {}]\nallow_initial_overlap = true\n\
         impact_velocity = 3\n\n\
         [model]\nnormal = \"hertz\"\nnormal_damping = \"tsuji\"\ntangential = \"none\"\nwear = {wear}\n\n{}{}\
         [[pair]]\nmaterials = [\"ball\", \"wall\"]\nrestitution = 0.5\narchard_coefficient = {K_ARCHARD}\n\
         hardness = {HARDNESS}\n{finnie}\n\
         [[pair]]\nmaterials = [\"ball\", \"ball\"]\nrestitution = 0.5\n\n\
         [[wall]]\nname = \"plate\"\nkind = \"mesh\"\nmaterial = \"wall\"\nfile = \"{file}\"\n\n\
         [liner_loads]\n\n[[particles]]\nmaterial = \"ball\"\nradius = {R}\n{particles}\n",
        -gravity,
        material("ball", E, NU, RHO),
        material("wall", E_WALL, NU, 1000.0),
        finnie = if wear.contains("finnie") {
            format!("flow_stress = {FLOW_STRESS}\n")
        } else {
            String::new()
        },
    )
}

/// The sum over the plate's triangles of column `name` after `steps` steps.
fn total(text: &str, name: &str, steps: u64) -> (f64, tumble::api::Simulation) {
    let s = scene(text);
    let mut sim = s.simulation().unwrap();
    sim.set_contact_records(true);
    let mut loads = LinerLoads::new(sim.walls(), &[0]).with_wear(wear_of(&s));
    for step in 1..=steps {
        sim.step();
        loads.add_step(&sim, step);
    }
    let columns = loads.columns(0);
    let column = columns.iter().find(|c| c.name == name).unwrap();
    (column.values.iter().sum(), sim)
}

#[test]
fn a_sphere_sliding_under_its_weight_wears_archards_volume() {
    let dir = scratch("archard");
    let file = plate(&dir);
    // At its static overlap, so that the normal force is its weight from the first step;
    // sliding at 0.3 m/s for 2000 steps (0.02 s): 6 mm, across the triangles' diagonal.
    let (v0, steps, dt) = (0.3, 2000u64, 1e-5);
    let z = R - static_overlap();
    let particles = format!("positions = [[-0.003, -0.006, {z}]]\nvelocities = [[{v0}, 0, 0]]");
    let (volume, sim) = total(
        &case(&file, G, "\"archard\"", &particles),
        "wear_volume_archard",
        steps,
    );
    // The premises: it slid at v0 and stayed at rest across the normal (1e-9 m/s).
    let v = sim.particles().velocity[0];
    assert!(
        (v.x - v0).abs() < 1e-12 && v.y.abs() < 1e-12 && v.z.abs() < 1e-9,
        "{v}"
    );
    // Archard: V = k F_n s / H, F_n = m g, s = v0 T.
    let expected = K_ARCHARD * mass() * G * v0 * (steps as f64 * dt) / HARDNESS;
    assert!(
        (volume - expected).abs() < 1e-9 * expected,
        "{volume:e} vs {expected:e}"
    );
    // The depth is the volume over each triangle's area (0.5 m^2 each).
    let s = scene(&case(&file, G, "\"archard\"", &particles));
    let mut sim = s.simulation().unwrap();
    sim.set_contact_records(true);
    let mut loads = LinerLoads::new(sim.walls(), &[0]).with_wear(wear_of(&s));
    for step in 1..=10 {
        sim.step();
        loads.add_step(&sim, step);
    }
    let columns = loads.columns(0);
    let get = |n: &str| &columns.iter().find(|c| c.name == n).unwrap().values;
    for t in 0..2 {
        assert_eq!(get("wear_depth")[t], get("wear_volume")[t] / 0.5);
    }
}

#[test]
fn spheres_striking_a_plate_wear_finnies_volume() {
    let dir = scratch("finnie");
    let file = plate(&dir);
    // No gravity: each flies at its given velocity until it touches. 2 m/s at 10 degrees
    // (tan < K/6 = 1/3: the cutting branch), at 40 degrees (the other), and head-on.
    let v = 2.0;
    let angles = [10f64, 40.0, 90.0];
    let start = |k: usize, a: f64| {
        let (c, s) = (a.to_radians().cos(), a.to_radians().sin());
        // 1 mm above the plate, 0.2 m apart.
        ([0.2 * k as f64 - 0.2, 0.0, R + 0.001], [v * c, 0.0, -v * s])
    };
    let list: Vec<_> = angles
        .iter()
        .enumerate()
        .map(|(k, &a)| start(k, a))
        .collect();
    let particles = format!(
        "positions = {:?}\nvelocities = {:?}",
        list.iter().map(|p| p.0).collect::<Vec<_>>(),
        list.iter().map(|p| p.1).collect::<Vec<_>>()
    );
    let (volume, _) = total(
        &case(&file, 0.0, "[\"archard\", \"finnie\"]", &particles),
        "wear_volume_finnie",
        2000,
    );
    // Finnie (1960), K = psi = 2, c = 1: V = m v^2 f(a) / (4 p), f = sin 2a - 3 sin^2 a for
    // tan a <= 1/3, cos^2 a / 3 beyond, and 0 head-on.
    let f = |a: f64| {
        let a = a.to_radians();
        if a.tan() <= 1.0 / 3.0 {
            (2.0 * a).sin() - 3.0 * a.sin().powi(2)
        } else {
            a.cos().powi(2) / 3.0
        }
    };
    let expected: f64 = angles
        .iter()
        .map(|&a| mass() * v * v * f(a) / (4.0 * FLOW_STRESS))
        .sum();
    assert!(
        (volume - expected).abs() < 1e-12 * expected,
        "{volume:e} vs {expected:e}"
    );
}

#[test]
fn wear_needs_liner_loads_its_keys_and_a_known_part() {
    let dir = scratch("errors");
    let file = plate(&dir);
    let base = case(&file, G, "\"archard\"", "positions = [[0, 0, 0.02]]");
    for (from, to, parts) in [
        (
            "[liner_loads]\n",
            "",
            vec!["model.wear", "add [liner_loads]"],
        ),
        (
            "wear = \"archard\"",
            "wear = \"oka\"",
            vec!["model.wear", "\"archard\", \"finnie\""],
        ),
        (
            "wear = \"archard\"",
            "wear = [\"archard\", \"archard\"]",
            vec!["model.wear", "twice"],
        ),
        (
            "hardness = 2000000000",
            "",
            vec!["pair[0].hardness", "add `hardness"],
        ),
        (
            "wear = \"archard\"",
            "wear = \"finnie\"",
            vec![
                "pair[0].archard_coefficient",
                "wear = \"archard\"",
                "flow_stress",
            ],
        ),
        (
            "hardness = 2000000000",
            "hardness = -1",
            vec!["pair[0].hardness", "> 0"],
        ),
    ] {
        assert!(base.contains(from), "{from}");
        let e = rejection(&base.replace(from, to)).to_string();
        for part in parts {
            assert!(e.contains(part), "{part} not in {e}");
        }
    }
    // Without wear, the tables have no wear column.
    let without = base
        .replace("wear = \"archard\"\n", "")
        .replace(&format!("archard_coefficient = {K_ARCHARD}\n"), "")
        .replace(&format!("hardness = {HARDNESS}\n"), "");
    let s = scene(&without);
    assert!(asked(&s).is_some() && wear_of(&s).is_none());
    let loads = LinerLoads::new(&s.walls, &[0]).with_wear(wear_of(&s));
    assert!(!loads.columns(0).iter().any(|c| c.name.starts_with("wear")));
}

#[test]
fn a_sticking_contact_whose_undamped_spring_oscillates_wears_nothing() {
    // A bead launched at v0 without spin on the plate with friction mu: it slides, friction
    // spinning it up, until it rolls. The contact point's slip speed v - a w (the branch
    // a = R - dn, SPEC section 2; I = 2/5 m R^2) falls at mu g (1 + 5 a^2 / (2 R^2)), so it
    // slips s = v0^2 / (2 mu g (1 + 5 a^2 / 2 R^2)) (v0^2 / 7 mu g at a = R), less half of
    // what the tangential spring holds when it sticks (xi = mu m g / k_t, DDt's
    // k_t = 16/3 G* sqrt(R dn)): the spring took up xi over its first steps while the slip
    // speed was v0, lengthening the slide by xi / 2 v0, and keeps xi as elastic stretch. After
    // that the undamped spring (DDt, eta_t = 0) keeps swinging about the rolling contact,
    // elastically: Archard's volume is k m g s / H and stops growing (with |v_t| dt it grew
    // without end: issue 40, +8.8% after 0.5 s).
    let dir = scratch("archard-stick");
    let file = plate(&dir);
    let (v0, mu, dt) = (0.3, 0.3, 1e-5);
    let z = R - static_overlap();
    let particles = format!("positions = [[-0.01, -0.006, {z}]]\nvelocities = [[{v0}, 0, 0]]");
    let plain = case(&file, G, "\"archard\"", &particles);
    let text = plain
        .replace(
            "tangential = \"none\"",
            "tangential = \"ddt\"\nhistory = \"vector\"",
        )
        .replace(
            "restitution = 0.5",
            &format!("restitution = 0.5\nfriction = {mu}"),
        );
    assert_ne!(text, plain);
    let s = scene(&text);
    let mut sim = s.simulation().unwrap();
    sim.set_contact_records(true);
    let mut loads = LinerLoads::new(sim.walls(), &[0]).with_wear(wear_of(&s));
    let worn = |loads: &LinerLoads| -> f64 {
        let columns = loads.columns(0);
        let c = columns.iter().find(|c| c.name == "wear_volume_archard");
        c.map_or(f64::NAN, |c| c.values.iter().sum())
    };
    let t_s = 2.0 * v0 / (7.0 * mu * G);
    let (rolling, end) = ((2.0 * t_s / dt) as u64, (6.0 * t_s / dt) as u64);
    let mut at_rolling = 0.0;
    for step in 1..=end {
        sim.step();
        loads.add_step(&sim, step);
        if step == rolling {
            at_rolling = worn(&loads);
        }
    }
    let a = R - static_overlap();
    let g_star = 1.0 / (2.0 * (2.0 - NU) * (1.0 + NU) * (1.0 / E + 1.0 / E_WALL));
    let k_t = 16.0 / 3.0 * g_star * (R * static_overlap()).sqrt();
    let (xi, stop) = (mu * mass() * G / k_t, 1.0 + 2.5 * a * a / (R * R));
    // The premises: it rolls at v0 (1 - 1 / stop) (5/7 v0 at a = R), to the swing of the
    // undamped spring, mu g / omega_t with omega_t = sqrt(k_t stop / m): 1.1% here, bound 2%;
    // and the contact point still swings (its speed is not zero).
    let (v, w) = (
        sim.particles().velocity[0].x,
        sim.particles().angular_velocity[0].y,
    );
    let rolling_speed = v0 * (1.0 - 1.0 / stop);
    assert!(
        (v / rolling_speed - 1.0).abs() < 0.02,
        "v = {v}, rolls at {rolling_speed}"
    );
    assert!(
        (v - a * w).abs() > 1e-4 * v0,
        "the spring swings: v - a w = {}",
        v - a * w
    );
    let total = worn(&loads);
    assert_eq!(
        total, at_rolling,
        "Archard's volume grew while the contact stuck"
    );
    // Tolerance 1e-3: the slide ends within a step, v0 dt / s = 7e-4, and the take-up is
    // estimated to first order.
    let slip = v0 * v0 / (2.0 * mu * G * stop) - xi / 2.0;
    let expected = K_ARCHARD * mass() * G * slip / HARDNESS;
    assert!(
        (total / expected - 1.0).abs() < 1e-3,
        "{total:e} m^3 vs k F s / H = {expected:e} ({:+.2e})",
        total / expected - 1.0
    );
}
