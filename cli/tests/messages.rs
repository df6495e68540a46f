//! Every message of `tumble run` that names a file or a state tells the truth (issue 27, item
//! 2): at a normal end, a blow-up, a failed resume and bad input, each file it names exists and
//! holds what it says, and each command it offers works. SIGTERM and kill -9 with `--resume`
//! are in `interrupt.rs`.

#[path = "../../tests/common/mod.rs"]
mod common;
use common::{outputs, step_of};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SMALL_DRUM: &str = include_str!("../../tests/cases/small-drum.toml");

fn tumble() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tumble"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("messages-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `tumble run CASE FLAG DIR --threads 1` (FLAG: --out or --resume), with `--checkpoint-every
/// EVERY` if given; and what it said on stderr.
fn run(case: &Path, flag: &str, dir: &Path, every: Option<&str>) -> (Output, String) {
    use std::ffi::OsStr;
    let mut args = vec![case.as_os_str(), OsStr::new(flag), dir.as_os_str()];
    if let Some(e) = every {
        args.extend([OsStr::new("--checkpoint-every"), OsStr::new(e)]);
    }
    run_args(&args)
}

/// `tumble run ARGS --threads 1`, with what it said on stderr.
fn run_args(args: &[&std::ffi::OsStr]) -> (Output, String) {
    let output = tumble()
        .arg("run")
        .args(args)
        .args(["--threads", "1"])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&output.stderr).into_owned();
    (output, said)
}

/// The text between `start` and the next `end` in `said`.
fn between<'a>(said: &'a str, start: &str, end: &str) -> &'a str {
    let from = said
        .find(start)
        .unwrap_or_else(|| panic!("no {start:?} in: {said}"))
        + start.len();
    let to = said[from..].find(end).map_or(said.len(), |i| from + i);
    &said[from..to]
}

/// Runs a command that a message offers ("tumble run CASE --out DIR ..."), word by word.
fn run_offered(command: &str) -> (Output, String) {
    let words: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(&words[..2], ["tumble", "run"], "{command}");
    let args: Vec<&std::ffi::OsStr> = words[2..].iter().map(std::ffi::OsStr::new).collect();
    run_args(&args)
}

#[test]
fn a_normal_end_names_its_outputs_and_a_checkpoint_that_goes_on() {
    let dir = scratch("normal");
    let case = dir.join("drum.toml");
    std::fs::write(&case, SMALL_DRUM).unwrap();
    let out = dir.join("out");
    let (output, said) = run(&case, "--out", &out, Some("1500"));
    assert!(output.status.success(), "{said}");
    // "the outputs are in OUT: a, b/, ...; the newest checkpoint is P (raise duration ...)":
    // every entry of OUT, each as it is (folders with a slash).
    let listed = between(
        &said,
        &format!("the outputs are in {}: ", out.display()),
        ";",
    );
    let mut entries: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            match e.path().is_dir() {
                true => format!("{name}/"),
                false => name,
            }
        })
        .collect();
    entries.sort();
    assert_eq!(listed.split(", ").collect::<Vec<_>>(), entries, "{said}");
    let newest = PathBuf::from(between(&said, "the newest checkpoint is ", " ("));
    // 5000 steps, a checkpoint every 1500 and one of the last step (the last two kept): the
    // last step's is the newest, so that a longer run goes on from the end.
    assert_eq!(step_of(&newest), Some(5000));
    let checkpoint = tumble::api::output::checkpoint::read(&newest).unwrap();
    assert_eq!(checkpoint.simulation.step, 5000);
    // Raising the duration and resuming, as it says, is the longer run.
    let longer = SMALL_DRUM.replace("duration = 0.05", "duration = 0.08");
    assert_ne!(longer, SMALL_DRUM);
    let longer_case = dir.join("longer.toml");
    std::fs::write(&longer_case, &longer).unwrap();
    std::fs::write(&case, &longer).unwrap();
    let every = Some("1500");
    let (output, said) = run(&case, "--resume", out.as_ref(), every);
    assert!(output.status.success(), "{said}");
    assert!(said.contains("resuming at step 5000"), "{said}");
    let straight = dir.join("straight");
    let (output, said) = run(&longer_case, "--out", straight.as_ref(), every);
    assert!(output.status.success(), "{said}");
    let same = |a: &Path, b: &Path| {
        let strip = |d: &Path| {
            let mut o = outputs(d);
            // The copy of the case names its own file; the case text is the same.
            o.retain(|(name, _)| name != "case_path.txt");
            o
        };
        strip(a) == strip(b)
    };
    assert!(same(&out, &straight), "the extended run differs");
}

#[test]
fn a_blow_up_names_the_state_it_stopped_in() {
    let dir = scratch("blowup");
    let case = dir.join("unstable.toml");
    let text = SMALL_DRUM
        .replace("dt = 1e-5", "dt = 2e-3\nallow_large_dt = true")
        .replace("duration = 0.05", "duration = 2");
    std::fs::write(&case, text).unwrap();
    let out = dir.join("out");
    let (output, said) = run(&case, "--out", &out, None);
    assert_eq!(output.status.code(), Some(1), "{said}");
    let last = out.join("final.csv");
    assert!(
        said.contains(&format!("the last state is in {}", last.display())),
        "{said}"
    );
    // "an overlap reached R of the particle radius ... between particles A and B": final.csv
    // holds that state, the two beads overlapping by R radii.
    let ratio: f64 = between(&said, "an overlap reached ", " ").parse().unwrap();
    let pair = between(&said, "between particles ", ".");
    let ids: Vec<u64> = pair.split(" and ").map(|s| s.parse().unwrap()).collect();
    let text = std::fs::read_to_string(&last).unwrap();
    assert_eq!(text.lines().count(), 41, "every bead");
    let bead = |id: u64| -> (f64, [f64; 3]) {
        let row: Vec<f64> = text
            .lines()
            .skip(1)
            .find(|l| l.split(',').next() == Some(&id.to_string()))
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap_or(f64::NAN))
            .collect();
        (row[3], [row[4], row[5], row[6]])
    };
    let ((ra, a), (rb, b)) = (bead(ids[0]), bead(ids[1]));
    let distance = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    let overlap = (ra + rb - distance) / ra.min(rb);
    // The message prints 3 decimals.
    assert!((overlap - ratio).abs() <= 5e-4, "{overlap} against {ratio}");
}

#[test]
fn a_failed_resume_says_why_and_how_to_start_again() {
    let dir = scratch("failed-resume");
    let case = dir.join("drum.toml");
    std::fs::write(&case, SMALL_DRUM).unwrap();

    // Nothing ran there: the start it offers works.
    let empty = dir.join("empty");
    let (output, said) = run(&case, "--resume", &empty, None);
    assert_eq!(output.status.code(), Some(1), "{said}");
    assert!(
        said.contains("tumble: cannot resume: no checkpoint in"),
        "{said}"
    );
    assert!(
        !said.contains("final.csv") && !said.contains("run stopped"),
        "{said}"
    );
    let offered = between(&said, "no run has written there; start it with: ", "\n");
    let (output, again) = run_offered(offered);
    assert!(output.status.success(), "{offered}: {again}");
    assert!(empty.join("final.csv").exists());

    // A run without checkpoints: nothing to resume; the restart offered overwrites it.
    let none = dir.join("none");
    let (output, said) = run(&case, "--out", &none, Some("0"));
    assert!(output.status.success(), "{said}");
    assert!(!said.contains("newest checkpoint"), "{said}");
    let (output, said) = run(&case, "--resume", &none, None);
    assert_eq!(output.status.code(), Some(1), "{said}");
    let offered = between(
        &said,
        "the run there cannot continue; start it with: ",
        "\n",
    );
    assert!(offered.ends_with("--overwrite"), "{offered}");
    let (output, again) = run_offered(offered);
    assert!(output.status.success(), "{offered}: {again}");

    // A damaged newest checkpoint: the one before is used, and the warning names both.
    let damaged = dir.join("damaged");
    let (output, said) = run(&case, "--out", &damaged, Some("2000"));
    assert!(output.status.success(), "{said}");
    let newest = damaged.join("checkpoints/step-000000005000.tck");
    let older = damaged.join("checkpoints/step-000000004000.tck");
    let mut bytes = std::fs::read(&newest).unwrap();
    let n = bytes.len();
    bytes[n - 5] ^= 0xff;
    std::fs::write(&newest, bytes).unwrap();
    let (output, said) = run(&case, "--resume", &damaged, None);
    assert!(output.status.success(), "{said}");
    assert!(
        said.contains(&format!("{} is damaged", newest.display())),
        "{said}"
    );
    assert!(
        said.contains(&format!("resumed from {}", older.display())),
        "{said}"
    );
    assert!(said.contains("resuming at step 4000"), "{said}");

    // Another case's checkpoint: refused with the setting that differs; no restart offered
    // (the fix is the case the run started with).
    let other = dir.join("other.toml");
    std::fs::write(&other, SMALL_DRUM.replace("dt = 1e-5", "dt = 5e-6")).unwrap();
    let before = outputs(&damaged);
    let (output, said) = run(&other, "--resume", &damaged, None);
    assert_eq!(output.status.code(), Some(1), "{said}");
    let refused = "cannot resume: the checkpoint was written with [simulation] dt = 1e-5";
    assert!(said.contains(refused), "{said}");
    assert!(
        outputs(&damaged) == before,
        "a refused resume changed the outputs"
    );
    assert!(!said.contains("start it with"), "{said}");
}

#[test]
fn bad_input_names_the_file_and_key_and_touches_no_output() {
    let dir = scratch("bad-input");
    let case = dir.join("drum.toml");
    std::fs::write(&case, SMALL_DRUM).unwrap();
    let out = dir.join("out");
    let (output, said) = run(&case, "--out", &out, Some("0"));
    assert!(output.status.success(), "{said}");
    let before = outputs(&out);

    // A bad value in the case: the file and the key, exit 2, the folder as it was.
    let bad = dir.join("bad.toml");
    assert!(!SMALL_DRUM.contains("[output]"));
    let text = format!("{SMALL_DRUM}\n[output]\ncheckpoint_every = \"ten minutes\"\n");
    std::fs::write(&bad, text).unwrap();
    let (output, said) = run(&bad, "--resume", &out, None);
    assert_eq!(output.status.code(), Some(2), "{said}");
    assert!(said.contains(&bad.display().to_string()), "{said}");
    assert!(said.contains("checkpoint_every"), "{said}");
    assert!(said.contains("\"10 min\""), "names a fix: {said}");
    assert!(
        outputs(&out) == before,
        "a refused case changed the outputs"
    );

    // A bad --checkpoint-every: exit 2, naming the flag.
    let (output, said) = run(&case, "--out", &dir.join("never"), Some("soon"));
    assert_eq!(output.status.code(), Some(2), "{said}");
    assert!(said.contains("--checkpoint-every"), "{said}");
    assert!(!dir.join("never").exists());

    // --out on a finished run without checkpoints: refused, offering no --resume.
    let (output, said) = run(&case, "--out", &out, None);
    assert_eq!(output.status.code(), Some(2), "{said}");
    assert!(
        said.contains("--overwrite") && !said.contains("--resume"),
        "{said}"
    );
    assert!(outputs(&out) == before, "a refused run changed the outputs");

    // With checkpoints: the --resume it offers works.
    let kept = dir.join("kept");
    let every = Some("2000");
    let (output, said) = run(&case, "--out", kept.as_ref(), every);
    assert!(output.status.success(), "{said}");
    let (output, said) = run(&case, "--out", &kept, None);
    assert_eq!(output.status.code(), Some(2), "{said}");
    let offered = between(&said, ", --resume ", " to continue");
    assert_eq!(Path::new(offered), kept);
    let (output, said) = run(&case, "--resume", offered.as_ref(), every);
    assert!(output.status.success(), "{said}");
    // It had finished (its last step's checkpoint is kept): nothing to run.
    assert!(
        said.contains("is complete") && said.contains("(step 5000)"),
        "{said}"
    );
}

#[test]
fn a_finished_campaign_names_its_worn_liners_and_table() {
    let dir = scratch("campaign");
    let case = dir.join("campaign.toml");
    std::fs::write(&case, common::campaign_case(&dir, 1e4)).unwrap();
    let out = dir.join("out");
    let (output, said) = run(&case, "--out", &out, None);
    assert!(output.status.success(), "{said}");
    // "done: 3 intervals of the wear campaign (from interval 0); the worn liners are in
    // OUT/interval-*/worn, the table in OUT/campaign.csv"
    let worn = format!("{}/interval-*/worn", out.display());
    let table = out.join("campaign.csv");
    let expected = format!(
        "the worn liners are in {worn}, the table in {}",
        table.display()
    );
    assert!(said.contains("done: 3 intervals"), "{said}");
    assert!(said.contains(&expected), "{said}");
    for k in 0..3 {
        let stl = out.join(format!("interval-{k}/worn/drum.stl"));
        assert!(stl.exists(), "{}", stl.display());
    }
    let rows = std::fs::read_to_string(&table).unwrap();
    let intervals: Vec<&str> = rows
        .lines()
        .filter(|l| l.starts_with(|c: char| c.is_ascii_digit()))
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(intervals, ["0", "1", "2"], "a row per interval: {rows}");

    // Interrupted in interval 2 after its checkpoint at step 12000 (of 10000 to 12500): the
    // resume says where it goes on and what of that interval's time series it runs again
    // (it used to say "the interrupted run left no time series").
    std::fs::remove_file(out.join("interval-2/wear.csv")).unwrap();
    std::fs::remove_file(out.join("interval-2/checkpoints/step-000000012500.tck")).unwrap();
    let (output, said) = run(&case, "--resume", &out, None);
    assert!(output.status.success(), "{said}");
    assert!(
        said.contains("resuming at step 12000 (t = 0.240000 s)"),
        "{said}"
    );
    assert!(
        said.contains("had reached t = 0.250000 s, so 0.010000 s of simulated time"),
        "{said}"
    );
    assert!(!said.contains("left no time series"), "{said}");
    assert!(out.join("interval-2/wear.csv").exists());
}
