//! A drum as meshes against the same drum as analytic walls (issue 3): the time-averaged
//! drive torque, contact counts and bed angle agree within their statistical errors, and the
//! drive torque balances the charge, `T = -M g x_c` (SPEC section 9), within 3% for both.
//!
//! Reduced size so that it runs in the default suite: 300 softened beads in a 160 mm drum at
//! 30 RPM, one revolution averaged after the bed has formed. The full-size comparison is the
//! pair `cases/xu2010-20rpm.toml` / `cases/xu2010-mesh-20rpm.toml`.

mod common;
use common::*;
use std::path::Path;
use tumble::Vec3;
use tumble::api::geometry::DrumSpec;

const DIAMETER: f64 = 0.16;
const LENGTH: f64 = 0.04;
const SEGMENTS: usize = 120;

fn drum_case(walls: &str) -> String {
    format!(
        "[simulation]\ndt = 1e-5\nduration = 3.8\nintegrator = \"velocity_verlet\"\nseed = 4\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n{}{}{}{}{walls}\
         [[particles]]\nmaterial = \"beads\"\ncount = 300\nradius = 0.004\n\
         region = {{ kind = \"cylinder\", centre = [0, 0, 0], axis = [0, 0, 1], radius = 0.079, length = 0.038 }}\n\n\
         [output]\nend_wall = \"front\"\nshell_walls = [\"shell\"]\n",
        material("beads", 5e7, 0.25, 2500.0),
        material("liner", 2e8, 0.3, 1000.0),
        pair("beads", "beads", 0.3, 0.8),
        pair("beads", "liner", 0.6, 0.7),
    )
}

const ROTATION: &str =
    "rotation = { rpm = 30, start = 0.6, ramp = 0.2, axis = [0, 0, 1], axis_point = [0, 0, 0] }";

fn analytic_walls() -> String {
    let (r, h) = (0.5 * DIAMETER, 0.5 * LENGTH);
    format!(
        "[[wall]]\nname = \"shell\"\nkind = \"cylinder\"\nmaterial = \"liner\"\ncentre = [0, 0, 0]\naxis = [0, 0, 1]\nradius = {r}\nlength = {LENGTH}\n{ROTATION}\n\n\
         [[wall]]\nname = \"back\"\nkind = \"disc\"\nmaterial = \"liner\"\ncentre = [0, 0, {}]\nnormal = [0, 0, 1]\nradius = {r}\n{ROTATION}\n\n\
         [[wall]]\nname = \"front\"\nkind = \"disc\"\nmaterial = \"liner\"\ncentre = [0, 0, {h}]\nnormal = [0, 0, -1]\nradius = {r}\n{ROTATION}\n\n",
        -h
    )
}

fn mesh_walls() -> String {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("mesh_drum");
    std::fs::create_dir_all(&dir).unwrap();
    let spec = DrumSpec {
        diameter: DIAMETER,
        length: LENGTH,
        segments: SEGMENTS,
        lifters: None,
    };
    let mut out = String::new();
    for (name, triangles) in [
        ("shell", spec.triangles(false).unwrap()),
        ("back", spec.cap(false).unwrap()),
        ("front", spec.cap(true).unwrap()),
    ] {
        let path = dir.join(format!("{name}.stl"));
        tumble::api::wall::stl::write(&path, &triangles).unwrap();
        out += &format!(
            "[[wall]]\nname = \"{name}\"\nkind = \"mesh\"\nmaterial = \"liner\"\nfile = \"{}\"\n{ROTATION}\n\n",
            path.display()
        );
    }
    out
}

/// Time series over the averaging window.
struct Run {
    torque: Vec<f64>,
    contacts: Vec<f64>,
    /// Gravity's moment balance: -M g x_c.
    balance: Vec<f64>,
    /// Angle of the centroid from the downward vertical, degrees.
    angle: Vec<f64>,
}

/// The reduced drum: one revolution (2 s) averaged after the bed has formed (rotation from
/// 0.6 s, full speed at 0.8 s).
fn simulate(text: &str) -> Run {
    simulate_from(text, Path::new("tests/inline.toml"), 1.8)
}

/// Runs case text (relative paths resolved against `file`), sampling from `from` seconds.
fn simulate_from(text: &str, file: &Path, from: f64) -> Run {
    let scene = match tumble::api::load_str(text, file) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    let roles = scene.roles();
    let mut sim = scene.simulation().unwrap();
    let weight = sim.particles().total_mass() * 9.81;
    let mut run = Run {
        torque: Vec::new(),
        contacts: Vec::new(),
        balance: Vec::new(),
        angle: Vec::new(),
    };
    let start = (from / sim.dt()) as u64;
    for step in 0..scene.steps() {
        sim.step();
        if step >= start && step % 10 == 0 {
            let s = tumble::api::features::observe::sample(&sim, &roles);
            let c: Vec3 = sim.particles().centroid();
            run.torque.push(s.torque);
            run.contacts.push(s.contacts_all as f64);
            run.balance.push(-weight * c.x);
            run.angle.push(c.x.atan2(-c.y).to_degrees());
        }
    }
    run
}

/// Mean and its standard error from 10 batch means (the series are correlated in time).
fn mean_and_error(x: &[f64]) -> (f64, f64) {
    let batches = 10;
    let size = x.len() / batches;
    let means: Vec<f64> = (0..batches)
        .map(|b| x[b * size..(b + 1) * size].iter().sum::<f64>() / size as f64)
        .collect();
    let mean = means.iter().sum::<f64>() / batches as f64;
    let var = means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (batches - 1) as f64;
    (mean, (var / batches as f64).sqrt())
}

/// The mesh run matches the analytic run, and both balance the charge's torque.
fn compare(analytic: &Run, mesh: &Run) {
    for (what, a, m) in [
        ("torque", &analytic.torque, &mesh.torque),
        ("contacts", &analytic.contacts, &mesh.contacts),
        ("centroid angle", &analytic.angle, &mesh.angle),
    ] {
        let ((ma, ea), (mm, em)) = (mean_and_error(a), mean_and_error(m));
        eprintln!("{what}: analytic {ma:.5} +- {ea:.5}, mesh {mm:.5} +- {em:.5}");
        // Equal within three combined standard errors (a 0.3% chance of a false alarm if the
        // batch means are Gaussian).
        assert!(
            (ma - mm).abs() < 3.0 * (ea * ea + em * em).sqrt(),
            "{what} differs"
        );
    }
    for (name, run) in [("analytic", analytic), ("mesh", mesh)] {
        let (t, _) = mean_and_error(&run.torque);
        let (b, _) = mean_and_error(&run.balance);
        eprintln!("{name}: torque {t:.5} N m, -M g x_c {b:.5} N m");
        assert!(
            (t / b - 1.0).abs() < 0.03,
            "{name}: drive torque {t} vs -M g x_c {b}"
        );
    }
}

#[test]
fn a_mesh_drum_turns_its_bed_like_the_analytic_drum() {
    let analytic = simulate(&drum_case(&analytic_walls()));
    let mesh = simulate(&drum_case(&mesh_walls()));
    compare(&analytic, &mesh);
}

/// The full validation drum (SPEC section 10), 1200 glass beads, as meshes and as analytic
/// walls, both from the bed settled in the mesh drum (it lies inside the facets, so it is
/// valid in the analytic drum too) and turning at 20 RPM from t = 0: 0.5 s to form the flow,
/// then one revolution (3 s) averaged. About 20 minutes:
///
///     cargo test --release --test mesh_drum -- --ignored
#[test]
#[ignore = "long: the full validation drum, about 20 minutes"]
fn the_validation_drum_as_mesh_turns_like_the_analytic_drum() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/bench");
    let read = |name: &str| {
        std::fs::read_to_string(dir.join(name))
            .unwrap()
            .replace("duration = 0.02", "duration = 3.5")
            .replace("output_every = 1000", "output_every = 100000")
            .replace(
                "../states/xu2010-settled.csv",
                "../states/xu2010-mesh-settled.csv",
            )
    };
    let file = dir.join("inline.toml");
    let analytic = simulate_from(&read("xu2010-20rpm-settled.toml"), &file, 0.5);
    let mesh = simulate_from(&read("xu2010-mesh-20rpm-settled.toml"), &file, 0.5);
    compare(&analytic, &mesh);
}
