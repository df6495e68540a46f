//! `run::decomposed::run_decomposed` (issue 26): the run loop split across ranks (threads of
//! this process standing in for MPI ranks) writes the same bytes on 1, 2 and 3 ranks, the
//! same `final.csv` as the undivided run loop, and its checkpoints resume on another number of
//! ranks with the same bytes.

use std::path::{Path, PathBuf};
use tumble::api::Scene;
use tumble::api::parallel::{Communicator, ThreadRanks};
use tumble::api::{RunOptions, default_observers, run_decomposed};

/// The quickstart, run for `duration` seconds, with no automatic checkpoints (whose steps
/// depend on the clock: the folders compared here hold the checkpoints too).
fn quickstart(duration: f64) -> Scene {
    let path = Path::new("cases/quickstart.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let text = text.replace("duration = 6.0", &format!("duration = {duration}"));
    let mut scene = tumble::api::load_str(&text, path).unwrap();
    scene.checkpoint = tumble::api::output::cadence::Cadence::Off;
    scene
}

fn on_ranks(scene: &Scene, out: &Path, ranks: usize, options: &RunOptions<'_>) {
    std::thread::scope(|s| {
        for comm in ThreadRanks::group(ranks) {
            s.spawn(move || {
                let observers = match comm.rank() {
                    0 => default_observers(scene, out, |_| {}),
                    _ => Vec::new(),
                };
                run_decomposed(scene, out, options, comm, observers).unwrap();
            });
        }
    });
}

/// Every file under `dir`, by path relative to it, with its bytes.
fn files(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().unwrap() != "case_path.txt" {
                let bytes = std::fs::read(&p).unwrap();
                out.push((p.strip_prefix(dir).unwrap().to_path_buf(), bytes));
            }
        }
    }
    out.sort();
    out
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tumble-run-ranks-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn the_outputs_are_the_same_bytes_on_1_2_and_3_ranks() {
    // 0.12 s: the beads land, three snapshots, 120 time-series rows.
    let scene = quickstart(0.12);
    let options = RunOptions::default();
    let one = temp("one");
    on_ranks(&scene, &one, 1, &options);
    let reference = files(&one);
    let names: Vec<_> = reference
        .iter()
        .map(|f| f.0.display().to_string())
        .collect();
    for expected in [
        "final.csv",
        "timeseries.csv",
        "particles.pvd",
        "vtk/particles_000002.vtp",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "{expected} in {names:?}"
        );
    }
    for ranks in [2, 3] {
        let dir = temp(&format!("{ranks}"));
        on_ranks(&scene, &dir, ranks, &options);
        let got = files(&dir);
        assert_eq!(got.len(), reference.len(), "{ranks} ranks: files");
        for (a, b) in got.iter().zip(&reference) {
            assert_eq!(a.0, b.0);
            assert!(a.1 == b.1, "{ranks} ranks: {} differs", a.0.display());
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
    // The undivided run loop: the same particles (the wall loads, summed in another order
    // there, may differ in their last bits).
    let serial = temp("serial");
    tumble::api::run_with(&scene, &serial, &options, |_| {}).unwrap();
    let final_csv = |d: &Path| std::fs::read(d.join("final.csv")).unwrap();
    assert!(
        final_csv(&serial) == final_csv(&one),
        "final.csv against the undivided loop"
    );
    std::fs::remove_dir_all(&one).unwrap();
    std::fs::remove_dir_all(&serial).unwrap();
}

#[test]
fn a_checkpoint_written_on_3_ranks_continues_on_2_with_the_same_bytes() {
    let (half, whole) = (quickstart(0.06), quickstart(0.12));
    let first = temp("first");
    let options = RunOptions {
        final_checkpoint: true,
        ..RunOptions::default()
    };
    on_ranks(&half, &first, 3, &options);
    let checkpoint = first.join("checkpoints").join("step-000000006000.tck");
    let listed: Vec<_> = std::fs::read_dir(first.join("checkpoints"))
        .unwrap()
        .collect();
    assert!(checkpoint.exists(), "{checkpoint:?} among {listed:?}");
    let (second, straight) = (temp("second"), temp("straight"));
    let start = RunOptions {
        start: Some(&checkpoint),
        ..RunOptions::default()
    };
    on_ranks(&whole, &second, 2, &start);
    on_ranks(&whole, &straight, 1, &RunOptions::default());
    let final_csv = |d: &Path| std::fs::read(d.join("final.csv")).unwrap();
    assert!(
        final_csv(&second) == final_csv(&straight),
        "continued on 2 ranks"
    );
    for d in [first, second, straight] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// Checkpoints on rank 0's clock (issue 27), every 10 ms of wall-clock time, at steps that
/// change from run to run: agreed by every rank before the step, they change no output byte.
#[test]
fn wall_clock_checkpoints_on_ranks_change_no_output() {
    use tumble::api::output::cadence::Cadence;
    let mut scene = quickstart(0.06);
    let none = temp("clock-none");
    on_ranks(&scene, &none, 2, &RunOptions::default());
    scene.checkpoint = Cadence::Wall(0.01);
    let timed = temp("clock-timed");
    on_ranks(&scene, &timed, 2, &RunOptions::default());
    let written = std::fs::read_dir(timed.join("checkpoints"))
        .unwrap()
        .count();
    assert!(written >= 1, "no checkpoint written");
    let outputs = |d: &Path| {
        let mut f = files(d);
        f.retain(|(p, _)| !p.starts_with("checkpoints"));
        f
    };
    assert!(outputs(&timed) == outputs(&none), "the outputs differ");
    for d in [none, timed] {
        std::fs::remove_dir_all(d).unwrap();
    }
}
