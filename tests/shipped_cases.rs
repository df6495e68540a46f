//! Every case file shipped with the repository validates: a user copying one as a starting
//! point must never meet an error in it.

use std::path::{Path, PathBuf};

fn toml_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            toml_files(&path, out);
        } else if path.extension().is_some_and(|x| x == "toml") {
            out.push(path);
        }
    }
}

#[test]
fn every_shipped_case_file_validates() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    toml_files(&root.join("cases"), &mut files);
    toml_files(&root.join("bench/liggghts/tumble"), &mut files);
    assert!(files.len() > 10, "found {files:?}");
    let mut failures = Vec::new();
    for f in &files {
        let result = tumble::api::load(f);
        if f.ends_with("cases/verify/hard-large-dt.toml") {
            // Deliberately a step above the stable limit: it must be refused, for that reason.
            match result {
                Err(e) if e.to_string().contains("above the stable limit") => {}
                other => failures.push(format!("{}: not refused for dt: {other:?}", f.display())),
            }
        } else if let Err(e) = result {
            failures.push(e.to_string());
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// The paper cases and the quickstart checkpoint by default (issue 27): automatically, a
/// tenth of the run apart within 10 s and 10 min (src/io/output/cadence.rs, whose tests bound
/// what a kill loses), and every other case that runs for long checkpoints too.
#[test]
fn the_paper_cases_and_the_quickstart_checkpoint_by_default() {
    use tumble::api::output::cadence::Cadence;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = ["20", "40", "60", "80"]
        .iter()
        .flat_map(|rpm| [format!("xu2010-{rpm}rpm"), format!("xu2010-hm-{rpm}rpm")])
        .collect();
    names.extend(
        [
            "quickstart",
            "xu2010-mesh-20rpm",
            "lifter-drum",
            "rolling-drum",
        ]
        .map(String::from),
    );
    for name in names {
        let path = root.join("cases").join(format!("{name}.toml"));
        let scene = tumble::api::load(&path).unwrap();
        match scene.checkpoint {
            Cadence::Auto => {}
            Cadence::Steps(n) => {
                // Explicitly every 1 s of simulated time or more often.
                assert!(n as f64 * scene.dt <= 1.0 + 1e-9, "{name}: every {n} steps");
            }
            other => panic!("{name}: checkpoints {other:?}"),
        }
    }
}
