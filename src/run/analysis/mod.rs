//! Post-processing of a run's outputs (SPEC section 9): statistics of the sampled observables,
//! the free surface and angle of repose, mixing, and the drum checks.

pub mod campaign;
pub mod charge;
pub mod charge_plot;
pub mod compare;
pub mod drum;
pub mod layer;
pub mod liner;
pub mod mill;
pub mod mixing;
pub mod morrell;
pub mod outline;
pub mod plots;
pub mod repose;
pub mod rtd;
pub mod run_scene;
pub mod series;
pub mod snapshot;
pub mod spectra;
pub mod stats;
pub mod summary;

use std::path::{Path, PathBuf};

/// Why an analysis could not be made.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}:{line}: {problem}", file.display())]
    Format {
        file: PathBuf,
        line: usize,
        problem: String,
    },
    #[error("{}: {problem}. Fix: {fix}", file.display())]
    Case {
        file: PathBuf,
        problem: String,
        fix: String,
    },
    #[error("{}: {problem}. Fix: {fix}", dir.display())]
    Run {
        dir: PathBuf,
        problem: String,
        fix: String,
    },
}

/// Writes `dir/<stem>.json` (`value`, pretty) and `dir/<stem>.md` (`markdown`), each atomically.
pub fn write_json_and_markdown(
    dir: &Path,
    stem: &str,
    value: &impl serde::Serialize,
    markdown: &str,
) -> Result<(), AnalysisError> {
    let json_path = dir.join(format!("{stem}.json"));
    let json = serde_json::to_string_pretty(value).map_err(|e| AnalysisError::Format {
        file: json_path.clone(),
        line: 0,
        problem: e.to_string(),
    })?;
    for (path, text) in [
        (json_path, json.as_str()),
        (dir.join(format!("{stem}.md")), markdown),
    ] {
        crate::base::files::write_atomic(&path, text.as_bytes())
            .map_err(|e| AnalysisError::io(&path, e))?;
    }
    Ok(())
}

impl AnalysisError {
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// A figure that could not be drawn or written to `path`.
pub(crate) fn plot_error(path: &Path, e: impl std::fmt::Display) -> AnalysisError {
    AnalysisError::io(path, std::io::Error::other(e.to_string()))
}
