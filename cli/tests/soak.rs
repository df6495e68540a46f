//! The soak test (issue 27, item 4): a checkpointing mesh-drum run is killed with SIGKILL at
//! random moments and resumed each time, then finished; every output byte must be the
//! uninterrupted run's, and each kill may lose at most one checkpoint interval of work.
//!
//! The default suite runs 3 kills (`three_kills_lose_at_most_an_interval_each`). The full
//! soak, 50 kills of a longer run, is ignored by default; its figures are in
//! docs/reliability.md:
//!
//! ```sh
//! cargo test --release -p tumble-cli --test soak -- --ignored --nocapture
//! ```
//!
//! Each writes a table of its kills to `target/tmp/soak-NAME/kills.csv`. The moments come
//! from `SOAK_SEED` (else the process id), printed.

#[path = "../../tests/common/mod.rs"]
mod common;
use common::{assert_whole, outputs, step_of};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

const CASE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../cases/bench/xu2010-mesh-20rpm-settled.toml"
);

/// A soak: `kills` kills, each `moments` seconds (drawn uniformly) after its leg starts, of a
/// run of `duration` s simulated time checkpointing every `interval` s of wall-clock time.
struct Soak {
    name: &'static str,
    kills: usize,
    duration: f64,
    interval: f64,
    moments: (f64, f64),
}

/// One kill: when, on how many threads, the newest checkpoint's step then, and what it lost.
struct Kill {
    moment: f64,
    threads: usize,
    checkpoint_step: Option<u64>,
    /// Simulated time of the time series' last row at the kill, s.
    reached: f64,
    /// Simulated time written beyond the newest checkpoint, which the resume runs again, s.
    lost: f64,
    /// Wall-clock work lost: from the later of the leg's start and the newest checkpoint to
    /// the kill, s.
    lost_wall: f64,
}

/// The mesh drum of [`CASE`] for `duration` s, with every file it names made absolute (the
/// copy is written elsewhere), a row every 1000 steps and a snapshot every 20000.
fn case_text(duration: f64) -> String {
    let dir = Path::new(CASE).parent().unwrap();
    let text = std::fs::read_to_string(CASE).unwrap();
    let mut lines = Vec::new();
    for line in text.lines() {
        let line = match line.trim().strip_prefix("file = \"") {
            Some(rest) => {
                let rel = rest.split('"').next().unwrap();
                let abs = std::fs::canonicalize(dir.join(rel)).unwrap();
                format!("file = {:?}", abs.display().to_string())
            }
            None => line.to_string(),
        };
        lines.push(line);
    }
    let text = lines.join("\n");
    let text = text
        .replace("duration = 0.02", &format!("duration = {duration}"))
        .replace("vtk_every = 0", "vtk_every = 20000");
    assert!(text.contains(&format!("duration = {duration}")) && text.contains("vtk_every = 20000"));
    assert!(!text.contains("\"../"), "a relative path is left: {text}");
    text
}

/// A small generator for the kill moments (splitmix64).
struct Moments(u64);

impl Moments {
    fn next(&mut self, (lo, hi): (f64, f64)) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        lo + (hi - lo) * (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn tumble(case: &Path, folder: (&str, &Path), threads: usize, interval: f64) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tumble"));
    c.arg("run")
        .arg(case)
        .arg(folder.0)
        .arg(folder.1)
        .args(["--threads", &threads.to_string()])
        .args(["--checkpoint-every", &format!("{interval} s")])
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    c
}

/// The simulated time of the time series' last row (0 without one).
fn reached(dir: &Path) -> f64 {
    std::fs::read_to_string(dir.join("timeseries.csv"))
        .ok()
        .and_then(|t| t.lines().last()?.split(',').next()?.parse().ok())
        .unwrap_or(0.0)
}

/// Runs the soak; returns its kills.
fn soak(s: &Soak) -> Vec<Kill> {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("soak-{}", s.name));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let case = root.join("case.toml");
    std::fs::write(&case, case_text(s.duration)).unwrap();
    let dt = tumble::api::load(&case).unwrap().dt;
    let seed = std::env::var("SOAK_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(std::process::id() as u64);
    eprintln!("soak {}: seed {seed}", s.name);
    let mut moments = Moments(seed);

    let whole = root.join("whole");
    let status = tumble(&case, ("--out", &whole), 2, s.interval)
        .status()
        .unwrap();
    assert!(status.success());
    let expected = outputs(&whole);

    let dir = root.join("killed");
    let checkpoints = tumble::api::output::checkpoint::CheckpointDir::new(&dir);
    let mut kills = Vec::new();
    while kills.len() < s.kills {
        let threads = 1 + kills.len() % 2;
        let moment = moments.next(s.moments);
        // The first leg, or one after a kill before any checkpoint, starts afresh.
        let fresh = checkpoints.list().is_empty();
        let folder = match fresh {
            true => ("--out", dir.as_path()),
            false => ("--resume", dir.as_path()),
        };
        if fresh {
            let _ = std::fs::remove_dir_all(&dir);
        }
        let began = SystemTime::now();
        let mut child = tumble(&case, folder, threads, s.interval).spawn().unwrap();
        let clock = Instant::now();
        while clock.elapsed() < Duration::from_secs_f64(moment) {
            std::thread::sleep(Duration::from_millis(2));
        }
        if child.try_wait().unwrap().is_some() {
            panic!(
                "the run ended after {} kills: lengthen it (kill {} at {moment:.2} s)",
                kills.len(),
                kills.len() + 1
            );
        }
        child.kill().unwrap(); // SIGKILL
        let killed = SystemTime::now();
        child.wait().unwrap();
        assert_whole(&dir);
        let newest = checkpoints.list().pop();
        let checkpoint_step = newest.as_ref().map(|p| step_of(p).unwrap());
        let saved = newest
            .as_ref()
            .map(|p| std::fs::metadata(p).unwrap().modified().unwrap());
        let since = saved.map_or(began, |t| t.max(began));
        let at = reached(&dir);
        kills.push(Kill {
            moment,
            threads,
            checkpoint_step,
            reached: at,
            lost: (at - checkpoint_step.map_or(0.0, |n| n as f64 * dt)).max(0.0),
            lost_wall: killed
                .duration_since(since)
                .unwrap_or_default()
                .as_secs_f64(),
        });
    }
    // The last leg runs to the end.
    let status = tumble(&case, ("--resume", &dir), 2, s.interval)
        .status()
        .unwrap();
    assert!(status.success(), "the last resume failed");
    write_table(&root.join("kills.csv"), &kills);
    let got = outputs(&dir);
    assert_eq!(
        got.iter().map(|f| &f.0).collect::<Vec<_>>(),
        expected.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for (a, b) in got.iter().zip(&expected) {
        assert!(a.1 == b.1, "{} differs from the uninterrupted run's", a.0);
    }
    kills
}

fn write_table(path: &PathBuf, kills: &[Kill]) {
    let mut text =
        String::from("kill,moment_s,threads,checkpoint_step,reached_t_s,lost_t_s,lost_wall_s\n");
    for (k, c) in kills.iter().enumerate() {
        text.push_str(&format!(
            "{},{:.3},{},{},{:.6},{:.6},{:.3}\n",
            k + 1,
            c.moment,
            c.threads,
            c.checkpoint_step.map_or(String::new(), |n| n.to_string()),
            c.reached,
            c.lost,
            c.lost_wall
        ));
    }
    std::fs::write(path, text).unwrap();
}

/// Every kill survived (the outputs compared in [`soak`]) and lost at most one interval of
/// work: the interval, plus what the bound leaves to a busy machine (a leg's start, loading
/// the case and the checkpoint, and scheduling), 1 s.
fn check(s: &Soak, kills: &[Kill]) {
    let worst = kills.iter().map(|k| k.lost_wall).fold(0.0, f64::max);
    let lost = kills.iter().map(|k| k.lost).fold(0.0, f64::max);
    let resumed = kills.iter().filter(|k| k.checkpoint_step.is_some()).count();
    eprintln!(
        "soak {}: {} kills survived ({resumed} resumed from a checkpoint), every output byte \
         the uninterrupted run's; largest loss per kill {lost:.4} s of simulated time, {worst:.2} \
         s of work (interval {} s)",
        s.name,
        kills.len(),
        s.interval
    );
    assert!(resumed >= 1, "no kill came after a checkpoint");
    assert!(
        worst <= s.interval + 1.0,
        "a kill lost {worst:.2} s of work"
    );
}

#[test]
fn three_kills_lose_at_most_an_interval_each() {
    let s = Soak {
        name: "ci",
        kills: 3,
        duration: 0.1,
        interval: 0.5,
        moments: (1.0, 2.5),
    };
    let kills = soak(&s);
    check(&s, &kills);
}

#[test]
#[ignore = "the full soak, minutes: cargo test --release -p tumble-cli --test soak -- --ignored"]
fn fifty_kills_lose_at_most_an_interval_each() {
    let s = Soak {
        name: "full",
        kills: 50,
        duration: 1.2,
        interval: 1.0,
        moments: (0.3, 3.0),
    };
    let kills = soak(&s);
    check(&s, &kills);
}
