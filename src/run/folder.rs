//! What an output folder holds before a run, and clearing tumble's own files from it, so
//! that a new run never mixes with an older one's outputs (a shorter rerun would otherwise
//! leave the older run's snapshots and plots beside its own).

use std::path::Path;

/// The files a run and `tumble analyze` write into an output folder.
pub const OUTPUT_FILES: [&str; 16] = [
    "case.toml",
    "contacts.pvd",
    "residence.csv",
    "flow.csv",
    "campaign.csv",
    "case_path.txt",
    "timeseries.csv",
    "timeseries_columns.csv",
    "final.csv",
    "particles.pvd",
    "summary.json",
    "summary.md",
    "moving_average.csv",
    "surface.csv",
    "layer.csv",
    "surface_velocity.csv",
];

/// The folders they write (snapshots, checkpoints, plots, liner loads, spectra); a wear
/// campaign's `interval-K` folders too (`is_output_folder`).
pub const OUTPUT_FOLDERS: [&str; 5] = ["vtk", "checkpoints", "plots", "liner", "spectra"];

/// Whether `name` is a folder tumble writes: one of [`OUTPUT_FOLDERS`] or a campaign's
/// `interval-K`.
fn is_output_folder(name: &str) -> bool {
    OUTPUT_FOLDERS.contains(&name)
        || name
            .strip_prefix("interval-")
            .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
}

/// What a folder holds, by name, sorted: tumble's outputs and anything else.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Contents {
    pub outputs: Vec<String>,
    pub others: Vec<String>,
}

impl Contents {
    pub fn is_empty(&self) -> bool {
        self.outputs.is_empty() && self.others.is_empty()
    }
}

/// The entries of `dir` (none if it does not exist).
pub fn contents(dir: &Path) -> std::io::Result<Contents> {
    let mut c = Contents::default();
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(c),
        Err(e) => return Err(e),
    };
    for entry in entries {
        let name = entry?.file_name().to_string_lossy().into_owned();
        if OUTPUT_FILES.contains(&name.as_str()) || is_output_folder(&name) {
            c.outputs.push(name);
        } else {
            c.others.push(name);
        }
    }
    c.outputs.sort();
    c.others.sort();
    Ok(c)
}

/// Removes tumble's outputs from `dir` (the files of [`OUTPUT_FILES`] and the folders of
/// [`OUTPUT_FOLDERS`] and a campaign's intervals), leaving every other entry; returns what it
/// removed.
pub fn clear_outputs(dir: &Path) -> std::io::Result<Vec<String>> {
    let found = contents(dir)?.outputs;
    for name in &found {
        let path = dir.join(name);
        if is_output_folder(name) && path.is_dir() {
            std::fs::remove_dir_all(&path)?;
        } else {
            std::fs::remove_file(&path)?;
        }
    }
    Ok(found)
}

/// What [`prepare`] did with a folder about to receive a run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Prepared {
    /// It was empty or did not exist.
    Empty,
    /// It held files and `overwrite` removed tumble's outputs among them (these).
    Cleared(Vec<String>),
    /// It holds files and nothing was removed: the run must not go there.
    Occupied(Contents),
}

/// Readies `dir` for a new run: a folder that holds files is refused (`Occupied`) unless
/// `overwrite`, which removes tumble's earlier outputs from it first and keeps everything else.
pub fn prepare(dir: &Path, overwrite: bool) -> std::io::Result<Prepared> {
    let contents = contents(dir)?;
    Ok(if contents.is_empty() {
        Prepared::Empty
    } else if overwrite {
        Prepared::Cleared(clear_outputs(dir)?)
    } else {
        Prepared::Occupied(contents)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clears_only_tumbles_outputs() {
        let dir = std::env::temp_dir().join(format!("tumble-folder-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("vtk")).expect("temp dir");
        std::fs::write(dir.join("vtk/particles_000120.vtp"), b"old").expect("write");
        std::fs::write(dir.join("timeseries.csv"), b"t\n").expect("write");
        std::fs::write(dir.join("notes.txt"), b"mine").expect("write");
        // A wear campaign's interval and the liner loads are tumble's; "interval-x" is not.
        std::fs::create_dir_all(dir.join("interval-3/liner")).expect("temp dir");
        std::fs::create_dir_all(dir.join("liner")).expect("temp dir");
        std::fs::create_dir_all(dir.join("interval-x")).expect("temp dir");
        let c = contents(&dir).expect("read");
        let ours = ["interval-3", "liner", "timeseries.csv", "vtk"];
        assert_eq!(c.outputs, ours);
        assert_eq!(c.others, ["interval-x", "notes.txt"]);
        assert_eq!(clear_outputs(&dir).expect("clear"), ours);
        let after = contents(&dir).expect("read");
        assert!(after.outputs.is_empty());
        assert_eq!(after.others, ["interval-x", "notes.txt"]);
        let _ = std::fs::remove_dir_all(&dir);
        assert!(contents(&dir).expect("missing folder").is_empty());
    }
}
