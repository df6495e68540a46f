//! The `tumble` binary: outputs of a run, exit codes, and `check`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn tumble() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tumble"))
}

/// A fresh folder under cargo's scratch space for integration tests.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A small drum (40 beads) that runs in a fraction of a second.
const SMALL_DRUM: &str = include_str!("cases/small-drum.toml");

#[test]
fn run_writes_every_output() {
    let dir = scratch("run_writes_every_output");
    let case = dir.join("drum.toml");
    std::fs::write(&case, SMALL_DRUM).unwrap();
    let out = dir.join("out");
    let status = tumble()
        .args(["run", "--quiet"])
        .arg(&case)
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());

    // timeseries.csv: SPEC section 9 columns first, one row per 100 steps (5000 steps).
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = ts.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with(
        "t,revolutions,contacts_all,contacts_pp,contacts_pw,torque,power,force_shell_y,force_end_z,kinetic_energy,max_overlap_ratio,"
    ));
    assert!(header.contains("wall_front_fz"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 50);
    let last: Vec<f64> = rows[49].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(last.len(), header.split(',').count());
    assert!((last[0] - 0.05).abs() < 1e-12);
    // 30 RPM for 0.05 s is 1/40 of a turn.
    assert!((last[1] - 0.025).abs() < 1e-9);
    let units = std::fs::read_to_string(out.join("timeseries_columns.csv")).unwrap();
    assert!(units.contains("power,W,"));

    // final.csv: one row per particle.
    let fin = std::fs::read_to_string(out.join("final.csv")).unwrap();
    assert_eq!(fin.lines().count(), 41);
    assert!(fin.starts_with("id,tag,radius,x,y,z,vx,vy,vz,wx,wy,wz\n"));

    // VTK: snapshots at steps 0, 2000, 4000 and a .pvd listing them, readable by vtkio.
    let pvd = std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 3);
    let vtk = vtkio::Vtk::import(out.join("vtk/particles_000002.vtp")).unwrap();
    let vtkio::model::DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("not PolyData")
    };
    let vtkio::model::Piece::Inline(piece) = &pieces[0] else {
        panic!("not inline")
    };
    assert_eq!(piece.num_points(), 40);
    let names: Vec<&str> = piece.data.point.iter().map(|a| a.name()).collect();
    assert_eq!(
        names,
        ["radius", "velocity", "angular_velocity", "tag", "id"]
    );
    assert!(out.join("case.toml").exists());
}

#[test]
fn check_prints_derived_numbers() {
    let dir = scratch("check_prints_derived_numbers");
    let case = dir.join("drum.toml");
    std::fs::write(&case, SMALL_DRUM).unwrap();
    let output = tumble().arg("check").arg(&case).output().unwrap();
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    for fragment in [
        "Rayleigh time",
        "contact time",
        "Froude number",
        "realised",
        "total mass",
    ] {
        assert!(text.contains(fragment), "{fragment} missing from:\n{text}");
    }
}

#[test]
fn exit_codes_distinguish_bad_input_from_runtime_failure() {
    let dir = scratch("exit_codes");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, SMALL_DRUM.replace("poisson = 0.25", "poisson = 2")).unwrap();
    let output = tumble().arg("check").arg(&bad).output().unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("bad.toml:"));
    let output = tumble()
        .arg("run")
        .arg(&bad)
        .args(["--out"])
        .arg(dir.join("o"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));

    // A time step far too large, forced through: the contacts blow up at run time.
    let unstable = dir.join("unstable.toml");
    let text = SMALL_DRUM
        .replace("dt = 1e-5", "dt = 2e-3\nallow_large_dt = true")
        .replace("duration = 0.05", "duration = 2");
    std::fs::write(&unstable, text).unwrap();
    let out = dir.join("unstable-out");
    let output = tumble()
        .args(["run", "--quiet"])
        .arg(&unstable)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let err = String::from_utf8_lossy(&output.stderr);
    assert!(err.contains("run stopped") && err.contains("dt"), "{err}");
    // The last state is kept for diagnosis.
    assert!(out.join("final.csv").exists());
}
