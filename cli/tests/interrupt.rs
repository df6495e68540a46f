//! Interruption (issue 8): SIGTERM stops `tumble run` at the end of a step with a checkpoint,
//! and `kill -9` at any moment loses at most one checkpoint interval, never leaves a truncated
//! CSV row or VTK file behind, and the resumed run writes exactly the uninterrupted run's
//! outputs.

#[path = "../../tests/common/mod.rs"]
mod common;
use common::{assert_whole, outputs, step_of};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The settled paper drum turning, 12,000 steps (several seconds on one thread), a sample
/// every 200 steps, a snapshot and a checkpoint every 2000.
fn case(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../cases/bench/xu2010-20rpm-settled.toml"
    ))
    .unwrap();
    let text = text
        .replace("duration = 0.02", "duration = 0.012")
        .replace("output_every = 1000", "output_every = 200")
        .replace("vtk_every = 0", "vtk_every = 2000")
        .replace("[output]", "[output]\ncheckpoint_every = 2000");
    // The settled bed it starts from, by absolute path (the case is written elsewhere).
    let state = std::fs::canonicalize(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../cases/states/xu2010-settled.csv"
    ))
    .unwrap();
    let text = text.replace(
        "\"../states/xu2010-settled.csv\"",
        &format!("{:?}", state.display().to_string()),
    );
    assert!(text.contains("checkpoint_every") && text.contains("duration = 0.012"));
    assert!(!text.contains("../states"));
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn tumble(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tumble"));
    c.args(args)
        .args(["--threads", "1", "--quiet"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

/// Runs tumble to completion and fails the test with its messages if it does not succeed.
fn run_ok(args: &[&str]) {
    let out = tumble(args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn fresh(name: &str) -> PathBuf {
    common::fresh_path(&format!("int-{name}"))
}

#[test]
fn killed_and_stopped_runs_resume_to_the_same_bytes() {
    let root = fresh("root");
    let case = case(&root);
    let case_arg = case.to_str().unwrap();
    let dt = tumble::api::load(&case).unwrap().dt;
    let whole = root.join("whole");
    run_ok(&["run", case_arg, "--out", whole.to_str().unwrap()]);
    let expected = outputs(&whole);

    // SIGTERM: a clean stop with a checkpoint (exit status 130), then --resume.
    let term = root.join("term");
    let mut child = tumble(&["run", case_arg, "--out", term.to_str().unwrap()])
        .spawn()
        .unwrap();
    wait_for_rows(&term, 10);
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    let stderr = child
        .stderr
        .take()
        .map(std::io::read_to_string)
        .unwrap()
        .unwrap();
    assert_eq!(status.code(), Some(130), "{stderr}");
    assert_whole(&term);
    // "continue with: tumble run CASE --resume DIR (checkpoint P)" (issue 27, item 2): P is
    // the newest checkpoint, whole, of the step the run stopped at, and the command works.
    let said = stderr
        .split("continue with: ")
        .nth(1)
        .unwrap_or_else(|| panic!("tells how to continue: {stderr}"));
    let (command, rest) = said.split_once(" (checkpoint ").unwrap();
    let named = Path::new(rest.split_once(')').unwrap().0);
    let listed = tumble::api::output::checkpoint::CheckpointDir::new(&term).list();
    assert_eq!(listed.last().map(PathBuf::as_path), Some(named), "{stderr}");
    let state = tumble::api::output::checkpoint::read(named)
        .unwrap()
        .simulation;
    assert_eq!(Some(state.step), step_of(named), "{}", named.display());
    assert_eq!(
        command,
        format!("tumble run {case_arg} --resume {}", term.display())
    );
    let words: Vec<&str> = command.split_whitespace().collect();
    run_ok(&words[1..]);
    assert!(outputs(&term) == expected, "resumed after SIGTERM");

    // kill -9 at three moments: whole files only, then --resume gives the same bytes.
    let mut resumed_runs = 0;
    // Moments drawn afresh each run (from the process id: printed on failure), between the
    // first checkpoint (row 10) and the end (row 60).
    let seed = std::process::id() as usize;
    let moments: Vec<usize> = (1..=3)
        .map(|k| 11 + (seed * 7919 * k + 13 * k) % 48)
        .collect();
    for (k, after_rows) in moments.into_iter().enumerate() {
        let dir = root.join(format!("kill{k}"));
        let mut child = tumble(&["run", case_arg, "--out", dir.to_str().unwrap()])
            .spawn()
            .unwrap();
        wait_for_rows(&dir, after_rows);
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        assert_whole(&dir);
        if tumble::api::output::checkpoint::CheckpointDir::new(&dir)
            .list()
            .is_empty()
        {
            continue; // Killed before its first checkpoint: nothing to resume.
        }
        // The resume says where it starts and what it runs again (issue 27, item 3): from the
        // newest checkpoint's step, the time the killed run's series had reached.
        let newest = tumble::api::output::checkpoint::CheckpointDir::new(&dir).list();
        let step = newest
            .last()
            .and_then(|p| step_of(p))
            .expect("a checkpoint named step-N.tck");
        let series = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
        let reached: f64 = series
            .lines()
            .last()
            .and_then(|l| l.split(',').next()?.parse().ok())
            .unwrap();
        let resumed = Command::new(env!("CARGO_BIN_EXE_tumble"))
            .args([
                "run",
                case_arg,
                "--resume",
                dir.to_str().unwrap(),
                "--threads",
                "1",
            ])
            .output()
            .unwrap();
        let said = String::from_utf8_lossy(&resumed.stderr);
        assert!(resumed.status.success(), "{said}");
        let from = step as f64 * dt;
        let start = format!("resuming at step {step} (t = {from:.6} s)");
        assert!(said.contains(&start), "expected {start:?} in: {said}");
        if reached > from {
            let lost = format!("so {:.6} s of simulated time are run again", reached - from);
            assert!(said.contains(&lost), "expected {lost:?} in: {said}");
        }
        assert!(
            outputs(&dir) == expected,
            "resumed after kill -9 at row {after_rows}"
        );
        resumed_runs += 1;
    }
    assert!(
        resumed_runs >= 2,
        "the kills came too early to test resuming"
    );
    let _ = std::fs::remove_dir_all(&root);
}

/// Waits until `dir/timeseries.csv` has `rows` data rows (or 60 s).
fn wait_for_rows(dir: &Path, rows: usize) {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(60) {
        let n = std::fs::read_to_string(dir.join("timeseries.csv"))
            .map(|t| t.lines().count().saturating_sub(1))
            .unwrap_or(0);
        if n >= rows {
            return;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    panic!("the run in {} did not get to {rows} rows", dir.display());
}

/// The quickstart as shipped checkpoints by default (issue 27), and a kill -9 loses at most
/// one interval. Lengthened to 20 s of simulated time (about a minute on one thread here), so
/// that its expected time's tenth is below the shortest automatic interval, 10 s: it
/// checkpoints every 10 s. Killed 11.5 to 14 s after its first checkpoint, it must have written
/// a second; then --resume continues from the newest (to a duration just past it, to keep the
/// test short).
#[test]
fn the_quickstart_checkpoints_by_default_and_a_kill_loses_at_most_one_interval() {
    use std::time::SystemTime;
    use tumble::api::output::cadence::Cadence;
    use tumble::api::output::checkpoint::CheckpointDir;
    let root = fresh("quickstart");
    std::fs::create_dir_all(&root).unwrap();
    let shipped = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../cases/quickstart.toml"
    ))
    .unwrap();
    assert!(
        !shipped.contains("checkpoint_every"),
        "the default, as shipped"
    );
    let long = shipped.replace("duration = 6.0", "duration = 20.0");
    assert_ne!(long, shipped);
    let case = root.join("quickstart.toml");
    std::fs::write(&case, &long).unwrap();
    let scene = tumble::api::load(&case).unwrap();
    assert_eq!(scene.checkpoint, Cadence::Auto);
    let out = root.join("out");
    let mut child = tumble(&[
        "run",
        case.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .spawn()
    .unwrap();
    let checkpoints = CheckpointDir::new(&out);
    let start = Instant::now();
    while checkpoints.list().is_empty() {
        assert!(start.elapsed() < Duration::from_secs(120), "no checkpoint");
        assert!(
            child.try_wait().unwrap().is_none(),
            "ended before a checkpoint"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let first = start.elapsed().as_secs_f64();
    // Cadence::AUTO_MIN after the first, plus 1.5 to 4 s (from the process id: printed), so
    // that without a second checkpoint the newest would be older than the bound below.
    let extra = 1.5 + (std::process::id() % 250) as f64 / 100.0;
    std::thread::sleep(Duration::from_secs_f64(Cadence::AUTO_MIN + extra));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended before the kill, {:.1} s after its first checkpoint (at {first:.1} s)",
        Cadence::AUTO_MIN + extra
    );
    child.kill().unwrap(); // SIGKILL
    let killed = SystemTime::now();
    child.wait().unwrap();
    assert_whole(&out);
    let newest = checkpoints.list().pop().unwrap();
    let written = std::fs::metadata(&newest).unwrap().modified().unwrap();
    let age = killed
        .duration_since(written)
        .unwrap_or_default()
        .as_secs_f64();
    // One interval, plus: the step after it is due (under 1 ms here), the write, and this
    // test's polling (20 ms); 1 s more for a busy machine's scheduling.
    assert!(
        age <= Cadence::AUTO_MIN + 1.0,
        "killed {age:.2} s after the newest checkpoint ({}), {extra:.2} s into the second \
         interval",
        newest.display()
    );
    // --resume continues from it (to just past it).
    let step = step_of(&newest).unwrap();
    let from = step as f64 * scene.dt;
    let end = from + 0.01;
    std::fs::write(
        &case,
        long.replace("duration = 20.0", &format!("duration = {end}")),
    )
    .unwrap();
    let resumed = Command::new(env!("CARGO_BIN_EXE_tumble"))
        .args([
            "run",
            case.to_str().unwrap(),
            "--resume",
            out.to_str().unwrap(),
        ])
        .args(["--threads", "1"])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&resumed.stderr);
    assert!(resumed.status.success(), "{said}");
    assert!(
        said.contains(&format!("resuming at step {step} (t = {from:.6} s)")),
        "{said}"
    );
    let _ = std::fs::remove_dir_all(&root);
}
