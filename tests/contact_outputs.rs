//! The richer outputs of issue 23 (item 7): materials in `final.csv` and the snapshots, each
//! particle's contact force and coordination number, and the contact network. The expected
//! forces are statics: two balls stacked on a floor carry, at rest, the top ball's weight
//! between them and both weights on the floor; the linear spring (`normal = "lsd"`) then has
//! the overlap `F / k_n`.

mod common;
use common::*;
use std::collections::HashMap;
use std::path::Path;
use vtkio::model::{Attribute, DataSet, Piece};

const K_N: f64 = 1e4;
const R: f64 = 0.01;
const G: f64 = 9.81;
/// Densities of the bottom ("glass", material 0) and the top ("steel", material 1) ball.
const RHO: [f64; 2] = [2500.0, 7800.0];

fn mass(rho: f64) -> f64 {
    rho * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3)
}

/// The two balls dropped 10 and 20 um onto the floor and left to settle for 0.4 s, with
/// restitution 0.1 (the linear dashpot's damping ratio is 0.59 on each contact). The tests check
/// that they are then at rest ([`at_rest`]).
fn stack(out: &Path) -> String {
    let pairs: String = [
        ("glass", "glass"),
        ("glass", "steel"),
        ("steel", "steel"),
        ("glass", "floor"),
        ("steel", "floor"),
    ]
    .iter()
    .map(|(a, b)| pair(a, b, 0.5, 0.1))
    .collect();
    format!(
        "[simulation]\ndt = 1e-5\nduration = 0.4\noutput_every = 1000\nvtk_every = 10000\n\n\
         [model]\nnormal = \"lsd\"\nnormal_stiffness = {K_N:e}\ntangential = \"lsd\"\n\n\
         [output]\ncontact_network_every = 2\n\n\
         {}{}{}{pairs}\
         [[wall]]\nname = \"floor\"\nkind = \"plane\"\nmaterial = \"floor\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n\
         [[particles]]\nmaterial = \"glass\"\nradius = {R}\npositions = [[0, 0.01001, 0]]\ntag = 4\n\n\
         [[particles]]\nmaterial = \"steel\"\nradius = {R}\npositions = [[0, 0.03003, 0]]\ntag = 7\n\n\
         # {}\n",
        material("glass", 1e8, 0.25, RHO[0]),
        material("steel", 2e11, 0.3, RHO[1]),
        rigid("floor", 0.3),
        out.display()
    )
}

/// The point and cell data arrays of a `.vtp` file by name, as f64, with its points.
fn read_vtp(path: &Path) -> (Vec<f64>, HashMap<String, Vec<f64>>) {
    let vtk = vtkio::Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("{}: not PolyData", path.display())
    };
    let Some(Piece::Inline(piece)) = pieces.into_iter().next() else {
        panic!("{}: no inline piece", path.display())
    };
    let mut arrays = HashMap::new();
    for a in piece.data.point.into_iter().chain(piece.data.cell) {
        if let Attribute::DataArray(a) = a {
            arrays.insert(a.name.clone(), a.data.cast_into::<f64>().unwrap());
        }
    }
    (piece.points.cast_into::<f64>().unwrap(), arrays)
}

/// `final.csv` as header names to columns (strings).
fn read_csv(path: &Path) -> HashMap<String, Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut columns: HashMap<String, Vec<String>> = HashMap::new();
    for line in lines {
        for (name, value) in header.iter().zip(line.split(',')) {
            columns
                .entry(name.clone())
                .or_default()
                .push(value.to_string());
        }
    }
    columns
}

fn run_stack(name: &str) -> std::path::PathBuf {
    let out = std::env::temp_dir().join(format!("tumble-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let scene = scene(&stack(&out));
    tumble::api::run(&scene, &out, 1, |_| {}).unwrap();
    out
}

/// Both balls of `final.csv` slower than 1e-12 m/s. What is left of the oscillation then adds
/// at most about `c v + m w v` to a contact force (dashpot `c = 2 zeta sqrt(m k_n)` below
/// 30 N s/m, `m w = sqrt(m k_n)` below 20 kg/s): 5e-11 N, 5e-10 of the lighter ball's weight.
fn at_rest(f: &HashMap<String, Vec<String>>) {
    for name in ["vx", "vy", "vz"] {
        for v in &f[name] {
            let v: f64 = v.parse().unwrap();
            assert!(v.abs() < 1e-12, "{name} = {v}: not at rest");
        }
    }
}

/// `|a - b| <= 1e-9 |b|`: twice the bound of [`at_rest`].
fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= 1e-9 * b.abs(), "{what}: {a}, statics {b}");
}

#[test]
fn a_resting_stack_carries_its_weights_in_the_outputs() {
    let out = run_stack("stack-outputs");
    let final_csv = read_csv(&out.join("final.csv"));
    at_rest(&final_csv);
    let (m_bottom, m_top) = (mass(RHO[0]), mass(RHO[1]));
    // Last snapshot: particles in id order (bottom ball id 0, top ball id 1).
    let (_, p) = read_vtp(&out.join("vtk/particles_000004.vtp"));
    assert_eq!(p["material"], [0.0, 1.0]);
    assert_eq!(p["coordination"], [1.0, 1.0]);
    assert_eq!(p["wall_contacts"], [1.0, 0.0]);
    // The resultant contact force balances each ball's weight.
    close(
        p["contact_force"][0],
        m_bottom * G,
        "bottom ball's contact force",
    );
    close(p["contact_force"][1], m_top * G, "top ball's contact force");
    // The first snapshot comes before any force evaluation: no contacts yet.
    let (_, first) = read_vtp(&out.join("vtk/particles_000000.vtp"));
    assert_eq!(first["coordination"], [0.0, 0.0]);

    // The network at every second snapshot (steps 20000 and 40000); the last: the pair, then
    // the wall.
    let pvd = std::fs::read_to_string(out.join("contacts.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 2, "{pvd}");
    for (k, t) in ["0.2", "0.4"].iter().enumerate() {
        let entry =
            format!("timestep=\"{t}\" group=\"\" part=\"0\" file=\"vtk/contacts_00000{k}.vtp\"");
        assert!(pvd.contains(&entry), "{entry} not in {pvd}");
    }
    let (points, c) = read_vtp(&out.join("vtk/contacts_000001.vtp"));
    assert_eq!(c["id"], [0.0, 0.0]);
    assert_eq!(c["partner_id"], [1.0, -1.0]);
    assert_eq!(c["wall"], [-1.0, 0.0]);
    close(
        c["normal_force"][0],
        m_top * G,
        "normal force between the balls",
    );
    close(
        c["normal_force"][1],
        (m_top + m_bottom) * G,
        "normal force on the floor",
    );
    close(
        c["overlap"][0],
        m_top * G / K_N,
        "overlap between the balls",
    );
    close(
        c["overlap"][1],
        (m_top + m_bottom) * G / K_N,
        "floor overlap",
    );
    for k in 0..2 {
        assert!(
            c["tangential_force"][k] <= 1e-12,
            "{:?}",
            c["tangential_force"]
        );
    }
    // The force on the bottom ball from the top one points down; from the floor, up.
    close(
        -c["force"][1],
        m_top * G,
        "y force of the pair on the bottom ball",
    );
    close(
        c["force"][4],
        (m_top + m_bottom) * G,
        "y force of the floor",
    );
    // Lines: bottom centre to top centre, and bottom centre to the floor point below it.
    let y: Vec<f64> = final_csv["y"].iter().map(|v| v.parse().unwrap()).collect();
    assert_eq!(points.len(), 12);
    assert_eq!((points[1], points[4]), (y[0], y[1]));
    assert_eq!((points[7], points[10]), (y[0], 0.0));
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn snapshot_fields_read_back_equal_to_final_csv() {
    let out = run_stack("stack-readback");
    let f = read_csv(&out.join("final.csv"));
    let (points, p) = read_vtp(&out.join("vtk/particles_000004.vtp"));
    let numbers = |name: &str| -> Vec<f64> { f[name].iter().map(|v| v.parse().unwrap()).collect() };
    assert_eq!(f["material"], ["glass", "steel"]);
    // The snapshot at the last step is the final state, number for number.
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        let from_vtp: Vec<f64> = points.iter().skip(k).step_by(3).copied().collect();
        assert_eq!(from_vtp, numbers(axis), "{axis}");
        for (vec, col) in [("velocity", "v"), ("angular_velocity", "w")] {
            let from_vtp: Vec<f64> = p[vec].iter().skip(k).step_by(3).copied().collect();
            assert_eq!(from_vtp, numbers(&format!("{col}{axis}")), "{vec} {axis}");
        }
    }
    for name in ["id", "tag", "radius"] {
        assert_eq!(p[name], numbers(name), "{name}");
    }
    let index = |m: &String| ["glass", "steel"].iter().position(|n| n == m).unwrap() as f64;
    let materials: Vec<f64> = f["material"].iter().map(index).collect();
    assert_eq!(p["material"], materials);
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_bed_restarted_from_final_csv_keeps_its_materials() {
    let out = run_stack("stack-restart");
    let pairs = "[[pair]]\nmaterials = [\"glass\", \"glass\"]\nfriction = 0.5\nrestitution = 0.3\n\n\
                 [[pair]]\nmaterials = [\"glass\", \"steel\"]\nfriction = 0.5\nrestitution = 0.3\n\n\
                 [[pair]]\nmaterials = [\"steel\", \"steel\"]\nfriction = 0.5\nrestitution = 0.3\n\n";
    let restart = |group: &str| {
        format!(
            "[simulation]\ndt = 1e-5\nduration = 0.01\nallow_initial_overlap = true\n\n\
             [model]\nnormal = \"lsd\"\nnormal_stiffness = {K_N:e}\ntangential = \"lsd\"\n\n\
             {}{}{pairs}[[particles]]\n{group}file = \"{}\"\n",
            material("glass", 1e8, 0.25, RHO[0]),
            material("steel", 2e11, 0.3, RHO[1]),
            out.join("final.csv").display()
        )
    };
    // Without `material`, each sphere gets the one its row names.
    let s = scene(&restart(""));
    let m: Vec<u16> = s.particles.iter().map(|p| p.material).collect();
    assert_eq!(m, [0, 1]);
    let tags: Vec<u32> = s.particles.iter().map(|p| p.tag).collect();
    assert_eq!(tags, [4, 7]);
    // With it, every sphere is of that material.
    let s = scene(&restart("material = \"steel\"\n"));
    assert!(s.particles.iter().all(|p| p.material == 1));

    // A material the case lacks is named with the line and the fix.
    let text = restart("")
        .replace("name = \"steel\"", "name = \"iron\"")
        .replace("\"steel\"]", "\"iron\"]");
    let e = rejection(&text).to_string();
    for part in [
        "particles[0].file",
        "final.csv:3",
        "unknown material \"steel\"",
        "`material`",
    ] {
        assert!(e.contains(part), "{part} not in {e}");
    }

    // A final.csv of the older format (no material column) needs the group's material.
    let old = out.join("old.csv");
    let lines = std::fs::read_to_string(out.join("final.csv")).unwrap();
    let old_text: String = lines
        .lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f.remove(2);
            f.join(",") + "\n"
        })
        .collect();
    assert!(old_text.starts_with("id,tag,radius,x,"));
    std::fs::write(&old, old_text).unwrap();
    let text = restart("").replace("final.csv", "old.csv");
    let e = rejection(&text).to_string();
    for part in [
        "particles[0].file",
        "old.csv:2",
        "no material column",
        "`material`",
    ] {
        assert!(e.contains(part), "{part} not in {e}");
    }
    let s = scene(&restart("material = \"glass\"\n").replace("final.csv", "old.csv"));
    assert_eq!(s.particles.len(), 2);
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_contact_network_needs_snapshots() {
    let text = stack(Path::new("x")).replace("vtk_every = 10000\n", "");
    let e = rejection(&text).to_string();
    for part in ["output.contact_network_every", "vtk_every"] {
        assert!(e.contains(part), "{part} not in {e}");
    }
}

#[test]
fn contacts_are_recorded_only_when_asked() {
    // A run that writes nothing from its contacts does not keep their records (issue 24: no
    // cost when off); asked for, the step's contacts are there.
    let mut sim = scene(&stack(Path::new("x"))).simulation().unwrap();
    for _ in 0..2000 {
        sim.step();
    }
    assert!(sim.contacts().is_none());
    assert!(!sim.wall_contacts(|_| {}));
    sim.set_contact_records(true);
    sim.step();
    let contacts = sim.contacts().expect("recorded");
    assert_eq!(contacts.len(), 2, "{contacts:?}");
    let mut walls = 0;
    assert!(sim.wall_contacts(|_| walls += 1));
    assert_eq!(walls, 1);
}
