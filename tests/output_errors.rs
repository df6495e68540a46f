//! Output failures (issue 8): an output folder that cannot be created, a full disk and an
//! unwritable checkpoint folder stop the run with an error that names the file.

mod common;
use common::*;
use std::path::PathBuf;

fn bead(checkpoint_every: u64) -> tumble::api::Scene {
    let sim = "dt = 2e-5\nduration = 0.01\nintegrator = \"velocity_verlet\"\noutput_every = 50";
    let mut s = bead_on_floor(sim, 5e7, 0.5, 0.006);
    s.checkpoint = tumble::api::output::cadence::Cadence::steps(checkpoint_every);
    s
}

fn fresh(name: &str) -> PathBuf {
    common::fresh_path(&format!("outerr-{name}"))
}

#[test]
fn an_output_folder_under_a_file_is_refused() {
    let file = fresh("file");
    std::fs::write(&file, "not a folder").unwrap();
    let e = tumble::api::run(&bead(0), &file.join("out"), 1, |_| {}).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains(&file.join("out").display().to_string()),
        "{text}"
    );
    let _ = std::fs::remove_file(&file);
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_names_the_file() {
    // /dev/full answers every write with ENOSPC, as a full disk does.
    let out = fresh("full");
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink("/dev/full", out.join("timeseries.csv")).unwrap();
    let e = tumble::api::run(&bead(0), &out, 1, |_| {}).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("timeseries.csv") && text.contains("No space left"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn an_unwritable_checkpoint_folder_names_it() {
    let out = fresh("ckpt");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("checkpoints"), "a file where the folder goes").unwrap();
    let e = tumble::api::run(&bead(100), &out, 1, |_| {}).unwrap_err();
    let text = e.to_string();
    assert!(text.contains("checkpoints"), "{text}");
    // What was written before stays readable.
    assert!(
        std::fs::read_to_string(out.join("timeseries.csv"))
            .unwrap()
            .lines()
            .count()
            > 1
    );
    let _ = std::fs::remove_dir_all(&out);
}
