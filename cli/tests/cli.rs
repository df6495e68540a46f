//! The `tumble` binary: outputs of a run, exit codes, and `check`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn tumble() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tumble"))
}

/// `tumble run --quiet CASE --out OUT`.
fn run_quiet(case: &Path, out: &Path) -> std::process::Output {
    tumble()
        .args(["run", "--quiet"])
        .arg(case)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// A fresh folder under cargo's scratch space for integration tests.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A small drum (40 beads) that runs in a fraction of a second.
const SMALL_DRUM: &str = include_str!("../../tests/cases/small-drum.toml");

#[test]
fn run_writes_every_output() {
    let dir = scratch("run_writes_every_output");
    let case = dir.join("drum.toml");
    std::fs::write(&case, SMALL_DRUM).unwrap();
    let out = dir.join("out");
    assert!(run_quiet(&case, &out).status.success());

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
    assert!(fin.starts_with("id,tag,material,radius,x,y,z,vx,vy,vz,wx,wy,wz\n"));
    assert!(
        fin.lines()
            .skip(1)
            .all(|l| l.split(',').nth(2) == Some("beads"))
    );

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
        [
            "radius",
            "velocity",
            "angular_velocity",
            "tag",
            "id",
            "material",
            "contact_force",
            "coordination",
            "wall_contacts"
        ]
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
        "checkpoints: automatic: a tenth of the run's expected time apart, 10 s to 10 min",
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
    let output = run_quiet(&unstable, &out);
    assert_eq!(output.status.code(), Some(1));
    let err = String::from_utf8_lossy(&output.stderr);
    assert!(err.contains("run stopped") && err.contains("dt"), "{err}");
    // The last state is kept for diagnosis, where the message says.
    assert!(out.join("final.csv").exists());
    let named = format!("the last state is in {}", out.join("final.csv").display());
    assert!(err.contains(&named), "{err}");
}

#[test]
fn a_failed_resume_names_no_state_it_did_not_write() {
    // Issue 27: `--resume` on a folder without checkpoints stopped with "the last state is in
    // DIR/final.csv", a file that was never written.
    let dir = scratch("failed_resume");
    let case = dir.join("small.toml");
    std::fs::write(&case, SMALL_DRUM).unwrap();
    let out = dir.join("never-ran");
    std::fs::create_dir_all(&out).unwrap();
    let output = tumble()
        .args(["run", "--quiet"])
        .arg(&case)
        .arg("--resume")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{err}");
    assert!(err.contains("no checkpoint in"), "{err}");
    assert!(!out.join("final.csv").exists());
    assert!(
        !err.contains("final.csv"),
        "names a file that does not exist: {err}"
    );
}

#[test]
fn mesh_drum_writes_watertight_stl_and_runs_with_mesh_snapshots() {
    let dir = scratch("mesh_drum_cli");
    let stl = dir.join("drum.stl");
    let status = tumble()
        .args([
            "mesh",
            "drum",
            "--diameter",
            "0.12",
            "--length",
            "0.03",
            "--segments",
            "96",
        ])
        .args([
            "--lifters",
            "4",
            "--lifter-height",
            "0.008",
            "--lifter-width",
            "0.008",
            "--caps",
            "-o",
        ])
        .arg(&stl)
        .status()
        .unwrap();
    assert!(status.success());
    let triangles = tumble::api::wall::stl::read(&stl).unwrap();
    let mesh = tumble::api::wall::MeshShape::from_triangles(&triangles).unwrap();
    assert!(mesh.info().closed() && mesh.info().consistently_oriented());
    // Invalid geometry is bad input.
    let bad = tumble()
        .args([
            "mesh",
            "drum",
            "--diameter",
            "0.12",
            "--length",
            "0.03",
            "--segments",
            "4",
            "-o",
        ])
        .arg(dir.join("bad.stl"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));

    // The small drum with the mesh as its wall; snapshots include the mesh, posed.
    let split = dir.join("parts.stl");
    assert!(
        tumble()
            .args([
                "mesh",
                "drum",
                "--diameter",
                "0.12",
                "--length",
                "0.03",
                "--segments",
                "96",
                "--split",
                "-o"
            ])
            .arg(&split)
            .status()
            .unwrap()
            .success()
    );
    let mut case = String::from(SMALL_DRUM);
    let walls_at = case.find("[[wall]]").unwrap();
    let particles_at = case.find("[[particles]]").unwrap();
    let rotation = "rotation = { rpm = 30, axis = [0, 0, 1], axis_point = [0, 0, 0] }";
    let mut walls = String::new();
    for part in ["shell", "back", "front"] {
        walls += &format!(
            "[[wall]]\nname = \"{part}\"\nkind = \"mesh\"\nmaterial = \"liner\"\nfile = \"parts-{part}.stl\"\n{rotation}\n\n"
        );
    }
    case.replace_range(walls_at..particles_at, &walls);
    let case = case.replace(
        "region = { kind = \"inside_wall\", wall = \"shell\" }",
        "region = { kind = \"cylinder\", centre = [0, 0, 0], axis = [0, 0, 1], radius = 0.059, length = 0.029 }",
    );
    let path = dir.join("mesh-drum.toml");
    std::fs::write(&path, case).unwrap();
    let out = dir.join("out");
    assert!(run_quiet(&path, &out).status.success());
    let pvd = std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    assert_eq!(pvd.matches("part=\"3\"").count(), 3, "{pvd}");
    let vtk = vtkio::Vtk::import(out.join("vtk/wall_shell_000002.vtp")).unwrap();
    let vtkio::model::DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("not PolyData")
    };
    let vtkio::model::Piece::Inline(piece) = &pieces[0] else {
        panic!("not inline")
    };
    assert_eq!(piece.num_points(), 192);
    // At t = 0.04 s the drum has turned by 30 RPM * 0.04 s = 0.02 turns: the first vertex,
    // at angle 0 in the file, is at angle 2 pi 0.02.
    let vtkio::model::IOBuffer::F64(p) = &piece.points else {
        panic!("f64 points")
    };
    let angle = p[1].atan2(p[0]);
    assert!(
        (angle - std::f64::consts::TAU * 0.02).abs() < 1e-6,
        "angle {angle}"
    );
}

#[test]
fn verify_prints_the_table_and_writes_the_report() {
    let dir = scratch("verify_cli");
    let output = tumble()
        .args(["verify", "--quick", "--only", "t7,t1", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let table = String::from_utf8_lossy(&output.stdout);
    assert!(
        table.contains("expected") && table.contains("t1") && table.contains("0 failed"),
        "{table}"
    );
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("Chung & Ooi test 7") && report.contains("t1-force-time.png"));
    assert!(dir.join("t1-force-time.png").exists());
    let unknown = tumble().args(["verify", "--only", "t99"]).output().unwrap();
    assert_eq!(unknown.status.code(), Some(2));
}

#[test]
fn bench_refuses_a_scaling_count_that_is_not_whole_slices_before_preparing_anything() {
    let cache = scratch("bench_scaling_count");
    let out = tumble()
        .args(["bench", "--scaling", "10000,15000", "--cache"])
        .arg(&cache)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "bad input is exit code 2");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--scaling 15000"), "{err}");
    assert!(err.contains("multiples of 10000"), "{err}");
    // Refused up front: no slice was poured into the cache.
    assert_eq!(std::fs::read_dir(&cache).unwrap().count(), 0);
}

#[test]
fn verify_runs_from_any_directory() {
    // The hard cases read thin-wall.stl by a path relative to their case file: tumble verify
    // carries the file, so it runs (and passes) outside the repository too.
    let dir = scratch("verify-elsewhere");
    let out = tumble()
        .current_dir(&dir)
        .args(["verify", "--quick", "--only", "hard", "--out", "report"])
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("0 failed"), "{text}");
    assert!(text.contains("thin wall at the accepted dt"), "{text}");
    assert!(dir.join("report/report.md").is_file());
}

/// `--out` into a folder that holds files is refused (exit 2, the files untouched) unless
/// `--overwrite`, which removes the earlier run's outputs (here a stale snapshot a longer
/// run left) and keeps the user's own files.
#[test]
fn run_refuses_a_folder_with_files_unless_overwrite() {
    let dir = scratch("run_refuses_a_folder_with_files_unless_overwrite");
    let case = dir.join("drum.toml");
    std::fs::write(&case, SMALL_DRUM).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("vtk")).unwrap();
    std::fs::write(out.join("vtk/particles_000120.vtp"), "stale").unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();

    let refused = run_quiet(&case, &out);
    assert_eq!(refused.status.code(), Some(2));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("already holds vtk, notes.txt"), "{err}");
    assert!(err.contains("--overwrite"), "{err}");
    assert!(out.join("vtk/particles_000120.vtp").exists());
    assert!(!out.join("timeseries.csv").exists());

    let ok = tumble()
        .args(["run", "--quiet", "--overwrite"])
        .arg(&case)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(!out.join("vtk/particles_000120.vtp").exists());
    assert!(out.join("vtk/particles_000002.vtp").exists());
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );

    // A second run into the finished run's folder is refused the same way.
    assert_eq!(run_quiet(&case, &out).status.code(), Some(2));
}

/// A run shorter than one revolution after the drive starts is analysed over the second half
/// of its turning time, with a note; `compare --from/--to` analyses every run over that
/// window, and a later `compare` reuses the fresh summaries without analysing again.
#[test]
fn short_runs_analyse_and_compare_takes_a_window() {
    let dir = scratch("short_runs_analyse_and_compare_takes_a_window");
    let case = dir.join("drum.toml");
    std::fs::write(&case, SMALL_DRUM).unwrap();
    let (a, b) = (dir.join("a"), dir.join("b"));
    assert!(run_quiet(&case, &a).status.success());
    assert!(run_quiet(&case, &b).status.success());

    // 30 RPM: one revolution is 2 s, the run 0.05 s, the drive turning from t = 0.
    let analyze = tumble().arg("analyze").arg(&a).output().unwrap();
    assert!(
        analyze.status.success(),
        "{}",
        String::from_utf8_lossy(&analyze.stderr)
    );
    let md = std::fs::read_to_string(a.join("summary.md")).unwrap();
    assert!(md.contains("steady window 0.025 s to 0.050 s"), "{md}");
    assert!(md.contains("Note: the run ends at t = 0.05 s"), "{md}");
    // No NaN or float noise: too few samples say so ("-"), numbers carry four significant
    // digits (no run of eight or more decimals).
    let noisy = |text: &str| {
        text.contains("NaN")
            || text.contains("inf")
            || text
                .split(|c: char| !(c.is_ascii_digit() || c == '.'))
                .any(|w| w.split('.').nth(1).is_some_and(|d| d.len() >= 8))
    };
    assert!(!noisy(&md), "{md}");
    // Every figure of the analysis, as a PNG (item 6 of issue 23: torque, kinetic energy and
    // mixing among them).
    for name in [
        "contacts",
        "power",
        "torque",
        "forces",
        "kinetic-energy",
        "box_contacts",
        "box_power",
        "box_torque",
        "box_forces",
        "section",
    ] {
        let png = std::fs::read(a.join("plots").join(format!("{name}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{name}.png is not a PNG");
    }
    // The Lacey index needs cells of five beads: 40 falling beads have none, so there is no
    // curve to draw (tests/figures.rs draws one).
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("summary.json")).unwrap()).unwrap();
    let points = summary["mixing"].as_array().map_or(0, |m| m.len());
    assert_eq!(
        a.join("plots/mixing.png").exists(),
        points >= 2,
        "{points} points"
    );

    let compare = |extra: &[&str]| {
        tumble()
            .arg("compare")
            .arg(&a)
            .arg(&b)
            .arg("--out")
            .arg(dir.join("cmp"))
            .args(extra)
            .output()
            .unwrap()
    };
    let windowed = compare(&["--from", "0.01", "--to", "0.04"]);
    assert!(
        windowed.status.success(),
        "{}",
        String::from_utf8_lossy(&windowed.stderr)
    );
    for run in [&a, &b] {
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(json["window"], serde_json::json!([0.01, 0.04]));
    }
    let cmp = std::fs::read_to_string(dir.join("cmp").join("compare.md")).unwrap();
    assert!(!noisy(&cmp), "{cmp}");
    let again = compare(&[]);
    assert!(again.status.success());
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(!err.contains("analysing"), "{err}");
}

/// `--threads 0` is refused before anything runs (it used to run "with 0 threads"), with the
/// fix, and no output folder is made; so is a count that is not a whole number.
#[test]
fn zero_threads_are_refused() {
    let dir = scratch("zero_threads_are_refused");
    let case = dir.join("drum.toml");
    std::fs::write(&case, SMALL_DRUM).unwrap();
    let out = dir.join("out");
    for (value, says) in [("0", "give 1 or more"), ("two", "not a whole number")] {
        let o = tumble()
            .args(["run", "--quiet", "--threads", value])
            .arg(&case)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "--threads {value} ran");
        assert!(err.contains("--threads") && err.contains(says), "{err}");
        assert!(!out.exists(), "--threads {value} made {}", out.display());
    }
    let o = tumble()
        .args(["bench", "--threads", "1,0", "--steps", "10"])
        .arg(&case)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("give 1 or more"));
}

/// A finished run keeps a checkpoint of its last step: `--resume` of it says it is complete
/// and writes nothing, and with the duration raised it goes on from the end to the bytes of
/// a run that was that long from the start.
#[test]
fn a_finished_run_can_be_extended_from_its_end() {
    let dir = scratch("a_finished_run_can_be_extended_from_its_end");
    let short = dir.join("short.toml");
    let long = dir.join("long.toml");
    assert!(SMALL_DRUM.contains("duration = 0.05\n"));
    std::fs::write(&short, SMALL_DRUM).unwrap();
    std::fs::write(
        &long,
        SMALL_DRUM.replace("duration = 0.05\n", "duration = 0.1\n"),
    )
    .unwrap();
    let (extended, whole) = (dir.join("extended"), dir.join("whole"));
    assert!(run_quiet(&short, &extended).status.success());
    let last = extended.join("checkpoints").join("step-000000005000.tck");
    assert!(last.exists(), "no checkpoint of the last step");
    let before = std::fs::metadata(extended.join("final.csv"))
        .unwrap()
        .modified()
        .unwrap();
    let resume = |case: &Path| {
        tumble()
            .args(["run", "--quiet"])
            .arg(case)
            .arg("--resume")
            .arg(&extended)
            .output()
            .unwrap()
    };
    let again = resume(&short);
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{err}");
    assert!(
        err.contains("is complete") && err.contains("t = 0.05 s (step 5000)"),
        "{err}"
    );
    let after = std::fs::metadata(extended.join("final.csv"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(before, after, "a complete run was run again");
    // Longer: on from step 5000, to the bytes of the 0.1 s run.
    let on = resume(&long);
    assert!(
        on.status.success(),
        "{}",
        String::from_utf8_lossy(&on.stderr)
    );
    assert!(run_quiet(&long, &whole).status.success());
    for file in ["timeseries.csv", "final.csv"] {
        let read = |d: &Path| std::fs::read(d.join(file)).unwrap();
        assert!(read(&extended) == read(&whole), "{file} differs");
    }
}

/// `tumble analyze` of a run without particle snapshots (`vtk_every = 0`) gives the time
/// series' statistics and figures and says what needs snapshots, instead of failing on the
/// missing `particles.pvd`; with snapshots whose surface no line fits, it says that (not "no
/// snapshots in the window"), counting one snapshot as one.
#[test]
fn analyze_works_without_snapshots_and_says_why_an_angle_is_missing() {
    let dir = scratch("analyze_without_snapshots");
    let (none, one) = (dir.join("none.toml"), dir.join("one.toml"));
    assert!(SMALL_DRUM.contains("vtk_every = 2000\n"));
    std::fs::write(
        &none,
        SMALL_DRUM.replace("vtk_every = 2000\n", "vtk_every = 0\n"),
    )
    .unwrap();
    std::fs::write(&one, SMALL_DRUM).unwrap();
    let analyze = |case: &Path, name: &str| {
        let out = dir.join(name);
        assert!(run_quiet(case, &out).status.success());
        let o = tumble().arg("analyze").arg(&out).output().unwrap();
        let said =
            String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{said}");
        let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
        (out, md)
    };
    let (out, md) = analyze(&none, "none");
    assert!(md.contains("| power | W |"), "{md}");
    assert!(md.contains("the run wrote no particle snapshots"), "{md}");
    assert!(
        md.contains("by the bed - (no snapshot in the window"),
        "{md}"
    );
    assert!(out.join("plots/power.png").exists());
    assert!(!out.join("plots/section.png").exists());
    // 0.05 s: the window is its second half, with the snapshot at t = 0.04 s only; 40
    // beads leave no surface to fit.
    let (_, md) = analyze(&one, "one");
    assert!(
        md.contains("the one snapshot in the window has no free surface that a line fits"),
        "{md}"
    );
    assert!(
        !md.contains(" 1 snapshots") && !md.contains("airborne -0.00%"),
        "{md}"
    );
}
