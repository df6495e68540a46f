//! Per-triangle liner loads on mesh walls (issue 24, item 1), against statics and against the
//! wall totals the kernel reports.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use tumble::Vec3;
use tumble::api::features::liner::LinerLoads;

const R: f64 = 0.01;
const RHO: f64 = 2500.0;
const E: f64 = 1e7;
const NU: f64 = 0.3;
const E_WALL: f64 = 1e12;
const G: f64 = 9.81;

fn scratch(name: &str) -> PathBuf {
    common::scratch("liner", name)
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

/// One sphere at `x` (at rest) on the mesh `file`, gravity -z.
fn resting(file: &str, x: Vec3) -> String {
    format!(
        "[simulation]\ndt = 1e-5\nduration = 0.01\ngravity = [0, 0, -9.81]\nallow_initial_overlap = true\n\n\
         [model]\nnormal = \"hertz\"\nnormal_damping = \"tsuji\"\ntangential = \"mindlin\"\n\n{}{}{}\
         [[wall]]\nname = \"plate\"\nkind = \"mesh\"\nmaterial = \"wall\"\nfile = \"{file}\"\n\n\
         [liner_loads]\n\n\
         [[particles]]\nmaterial = \"ball\"\nradius = {R}\npositions = [{:?}]\n",
        material("ball", E, NU, RHO),
        material("wall", E_WALL, NU, 1000.0),
        pair("ball", "wall", 0.5, 0.5),
        x.to_array(),
    )
}

/// The square [-0.1, 0.1]^2 at z = 0, split along its diagonal y = x (dyadic coordinates are
/// not needed: the plate is flat and the diagonal exact in single precision at the origin).
fn plate() -> Vec<[Vec3; 3]> {
    let (a, b, c, d) = (
        Vec3::new(-0.125, -0.125, 0.0),
        Vec3::new(0.125, -0.125, 0.0),
        Vec3::new(0.125, 0.125, 0.0),
        Vec3::new(-0.125, 0.125, 0.0),
    );
    vec![[a, b, c], [a, c, d]]
}

/// The normal force on each triangle, averaged over `steps` steps of a sphere resting at
/// `(x, y)` on the plate at its static overlap (so the contact force is its weight from the
/// first step: the ball stays at rest to round-off).
fn resting_split(name: &str, x: f64, y: f64, steps: u64) -> Vec<f64> {
    let dir = scratch(name);
    let file = stl(&dir, "plate.stl", &plate());
    let s = scene(&resting(&file, Vec3::new(x, y, R - static_overlap())));
    let mut sim = s.simulation().unwrap();
    sim.set_contact_records(true);
    let mut loads = LinerLoads::new(sim.walls(), &[0]);
    for step in 1..=steps {
        sim.step();
        loads.add_step(&sim, step);
    }
    let v = sim.particles().velocity[0].length();
    assert!(v < 1e-9, "the ball moved: {v} m/s");
    let columns = loads.columns(0);
    columns
        .iter()
        .find(|c| c.name == "normal_force")
        .unwrap()
        .values
        .clone()
}

#[test]
fn a_ball_on_the_shared_edge_loads_each_triangle_with_half_its_weight() {
    let w = mass() * G;
    // Centred on the diagonal: its contact disc is halved by it.
    let f = resting_split("edge", 0.0, 0.0, 100);
    for k in 0..2 {
        // The contact force is the weight to the ball's rest (1e-9 m/s): 1e-9 relative.
        assert!(
            (f[k] - 0.5 * w).abs() < 1e-9 * w,
            "triangle {k}: {f:?}, weight {w}"
        );
    }
    // Well inside triangle 0 (below the diagonal): all of it.
    let f = resting_split("inside", 0.05, -0.05, 100);
    assert!((f[0] - w).abs() < 1e-9 * w && f[1] == 0.0, "{f:?}");
    // Off the diagonal, into triangle 0, by half the Hertz contact radius a = sqrt(R dn):
    // triangle 1 gets the circular segment beyond a chord at a/2, (pi/3 - sqrt(3)/4) / pi of
    // the disc (docs/liners.md).
    let a = (R * static_overlap()).sqrt();
    let off = 0.5 * a / 2f64.sqrt();
    let f = resting_split("off-edge", off, -off, 100);
    let across = (std::f64::consts::PI / 3.0 - 3f64.sqrt() / 4.0) / std::f64::consts::PI;
    // The overlap is the static one to the ball's rest, so a is to 1e-9 as well; the share
    // moves by about its derivative (0.8 per radius) times that.
    assert!(
        (f[1] - across * w).abs() < 1e-8 * w,
        "{f:?}, expected {}",
        across * w
    );
    assert!((f[0] + f[1] - w).abs() < 1e-9 * w);
}

/// A small lifter drum (100 mm, four lifters, closed by its caps in one mesh) with 150 beads
/// poured in, turning at 60 RPM.
fn drum_case(dir: &Path, extra: &str) -> String {
    let file = small_lifter_drum(dir);
    format!(
        "[simulation]\ndt = 2e-5\nduration = 0.3\ngravity = [0, -9.81, 0]\noutput_every = 100\n\
         vtk_every = 5000\nseed = 3\n\n\
         [model]\nnormal = \"hertz\"\nnormal_damping = \"tsuji\"\ntangential = \"mindlin\"\n\n{}{}{}{}\
         [[wall]]\nname = \"drum\"\nkind = \"mesh\"\nmaterial = \"wall\"\nfile = \"{file}\"\n\
         rotation = {{ rpm = 60, axis = [0, 0, 1], axis_point = [0, 0, 0] }}\n\n\
         [[particles]]\nmaterial = \"ball\"\ncount = 150\nradius = 0.003\n\
         region = {{ kind = \"cylinder\", centre = [0, 0, 0], axis = [0, 0, 1], radius = 0.035, length = 0.022 }}\n\n{extra}",
        material("ball", 5e6, NU, RHO),
        material("wall", 5e7, NU, 1000.0),
        pair("ball", "ball", 0.5, 0.5),
        pair("ball", "wall", 0.5, 0.5),
    )
}

#[test]
fn the_triangles_loads_add_up_to_the_wall_total_at_every_step() {
    let dir = scratch("sums");
    let s = scene(&drum_case(&dir, ""));
    let mut sim = s.simulation().unwrap();
    sim.set_contact_records(true);
    let mut loads = LinerLoads::new(sim.walls(), &[0]);
    let mut checked = 0;
    for step in 1..=15000u64 {
        sim.step();
        // One step's window: the sums are this step's loads times dt.
        loads.reset();
        loads.add_step(&sim, step);
        if step % 50 != 0 {
            continue;
        }
        let pose = *sim.walls()[0].pose();
        let total: Vec3 = loads.sums[0]
            .iter()
            .map(|l| pose.direction_to_world(l.impulse))
            .sum::<Vec3>()
            / sim.dt();
        let wall = sim.wall_loads()[0].force;
        // Round-off of sums of a few hundred contact forces, each at most the scale.
        let scale: f64 = loads.sums[0].iter().map(|l| l.normal_impulse).sum::<f64>() / sim.dt();
        assert!(
            (total - wall).length() <= 1e-12 * scale.max(1e-30),
            "step {step}: triangles {total:?}, wall {wall:?}"
        );
        if scale > 0.0 {
            checked += 1;
        }
    }
    assert!(checked > 200, "only {checked} steps had contacts");
}

#[test]
fn liner_loads_are_written_per_window_and_resume_bit_for_bit() {
    let dir = scratch("run");
    let text = drum_case(
        &dir,
        "[liner_loads]\nfrom = 0.1\nevery = 0.1\n\n[impact_spectra]\nfrom = 0.1\n\n\
         [output]\ncheckpoint_every = 5000\nshell_walls = [\"drum\"]\n",
    );
    let s = scene(&text);
    let (a, b) = (dir.join("a"), dir.join("b"));
    tumble::api::run(&s, &a, 1, |_| {}).unwrap();
    // Windows (0.1, 0.2] and (0.2, 0.3].
    for k in 0..2 {
        let text = std::fs::read_to_string(a.join(format!("liner/drum_{k}.csv"))).unwrap();
        let mut lines = text.lines();
        let head = lines.next().unwrap();
        assert!(head.contains("0.1 s summed"), "{head}");
        let triangles = lines.filter(|l| !l.starts_with('#')).count() - 1;
        let tumble::api::wall::Shape::Mesh(m) = &s.walls[0].shape else {
            panic!("a mesh drum")
        };
        assert_eq!(triangles, m.indices().len());
    }
    assert!(!a.join("liner/drum_2.csv").exists());
    // tumble analyze reads the newest window back and plots it.
    let latest = tumble::api::analysis::liner::latest(&a);
    assert_eq!(latest.len(), 1);
    assert_eq!((latest[0].0.as_str(), latest[0].1), ("drum", 1));
    let table = tumble::api::analysis::liner::read(&latest[0].2, "drum", 1).unwrap();
    let written = std::fs::read_to_string(&latest[0].2).unwrap();
    let first_row: Vec<f64> = written
        .lines()
        .filter(|l| !l.starts_with('#'))
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(table.area[0], first_row[4]);
    assert_eq!(table.columns["normal_force"][0], first_row[8]);
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).unwrap();
    let drum = tumble::api::analysis::drum::Drum::of(&s).unwrap();
    tumble::api::analysis::liner::plots(&plots, &a, &s.walls, &drum).unwrap();
    for name in ["liner-drum-around.png", "liner-drum-section.png"] {
        assert!(
            std::fs::read(plots.join(name))
                .unwrap()
                .starts_with(b"\x89PNG")
        );
    }
    // The mesh snapshots carry the loads as cell data.
    let vtp = std::fs::read_to_string(a.join("vtk/wall_drum_000003.vtp")).unwrap();
    for name in [
        "pressure",
        "shear_stress",
        "impact_energy",
        "contact_fraction",
        "force",
    ] {
        assert!(
            vtp.contains(&format!("Name=\"{name}\"")),
            "{name} not in the .vtp"
        );
    }
    // Stopped after the checkpoint at step 10000 (inside window 1) and resumed on two threads.
    let stop = std::sync::atomic::AtomicBool::new(false);
    let options = tumble::api::RunOptions {
        threads: 2,
        resume: false,
        stop: Some(&stop),
        ..Default::default()
    };
    let observers = tumble::api::default_observers(&s, &b, |p| {
        if p.step >= 10500 {
            stop.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    });
    assert!(
        tumble::api::run_observed(&s, &b, &options, observers)
            .unwrap()
            .stopped
            .is_some()
    );
    let resume = tumble::api::RunOptions {
        threads: 2,
        resume: true,
        stop: None,
        ..Default::default()
    };
    tumble::api::run_with(&s, &b, &resume, |_| {}).unwrap();
    // The spectra too (the stop's checkpoint, at an odd step, keeps which pairs touch).
    let spectra = std::fs::read_to_string(a.join("spectra/impacts.csv")).unwrap();
    for kind in ["particle-particle", "particle-shell", "particle-lifter"] {
        assert!(spectra.contains(kind), "no {kind} collision:\n{spectra}");
    }
    for file in [
        "liner/drum_0.csv",
        "liner/drum_1.csv",
        "spectra/impacts.csv",
        "spectra/summary.csv",
        "final.csv",
    ] {
        let (x, y) = (a.join(file), b.join(file));
        assert_eq!(
            std::fs::read(&x).unwrap(),
            std::fs::read(&y).unwrap(),
            "{file} differs"
        );
    }
}

#[test]
fn liner_loads_need_mesh_walls_and_a_window() {
    let dir = scratch("errors");
    let file = stl(&dir, "plate.stl", &plate());
    let base = resting(&file, Vec3::new(0.0, 0.0, 0.02));
    let with = |table: &str| base.replace("[liner_loads]\n", table);
    let cases = [
        (
            "[liner_loads]\nwalls = [\"lid\"]\n",
            vec![
                "liner_loads.walls[0]",
                "no wall is called \"lid\"",
                "[\"plate\"]",
            ],
        ),
        (
            "[liner_loads]\nfrom = 0.5\nto = 0.2\n",
            vec!["liner_loads.to", "the window (0.5, 0.2] s is empty"],
        ),
        ("[liner_loads]\nevery = 0\n", vec!["liner_loads.every"]),
        ("[liner_loads]\nwindow = 1\n", vec!["window"]),
    ];
    for (table, parts) in cases {
        let e = rejection(&with(table)).to_string();
        for part in parts {
            assert!(e.contains(part), "{part} not in {e}");
        }
    }
    // A window that starts after a (shortened) run's end is no error: nothing is summed,
    // and the scene says so.
    let s = scene(&with("[liner_loads]\nfrom = 5.0\n"));
    assert!(tumble::api::features::liner::asked(&s).is_none());
    assert!(
        s.notes
            .iter()
            .any(|n| n.contains("[liner_loads] starts at t = 5 s")),
        "{:?}",
        s.notes
    );
    // A wall that is not a mesh.
    let plane = with("[liner_loads]\nwalls = [\"floor\"]\n").replace(
        "[liner_loads]",
        "[[wall]]\nname = \"floor\"\nkind = \"plane\"\nmaterial = \"wall\"\npoint = [0, 0, -1]\nnormal = [0, 0, 1]\n\n[liner_loads]",
    );
    let e = rejection(&plane).to_string();
    assert!(e.contains("wall \"floor\" is not a mesh"), "{e}");
}

#[test]
fn collision_spectra_do_not_depend_on_the_neighbour_skin() {
    // The trajectories do not (tests/scenes.rs); nor may the collisions counted, though the
    // list is rebuilt at other steps: a pair's flag of touching goes with it through each
    // rebuild, or a contact that begins at a rebuild would go uncounted.
    let dir = scratch("skins");
    let spectra: Vec<String> = ["0.0004", "0.0015"]
        .iter()
        .map(|skin| {
            let extra = format!(
                "[impact_spectra]\nfrom = 0.05\n\n[output]\nshell_walls = [\"drum\"]\n\n\
                 [neighbor]\nskin = {skin}\n"
            );
            let out = dir.join(skin);
            let s = scene(&drum_case(&dir, &extra));
            tumble::api::run(&s, &out, 1, |_| {}).unwrap();
            std::fs::read_to_string(out.join("spectra/impacts.csv")).unwrap()
        })
        .collect();
    assert!(spectra[0].contains("particle-particle"));
    assert_eq!(spectra[0], spectra[1]);
}
