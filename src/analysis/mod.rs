//! Post-processing of a run's outputs (SPEC section 9): statistics of the sampled observables,
//! the free surface and angle of repose, mixing, and the drum checks.

pub mod campaign;
pub mod compare;
pub mod drum;
pub mod layer;
pub mod liner;
pub mod mixing;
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

/// `x` to four significant digits, without float noise or trailing zeros: fixed-point from
/// 1e-3 to 1e5 (`1.468`, `0.01235`, `12346`, `0.05`), else scientific (`1.235e-5`); "0" for
/// zero and "-" for a value that is not finite.
pub fn sig(x: f64) -> String {
    if !x.is_finite() {
        return "-".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let magnitude = x.abs().log10().floor();
    if (-3.0..5.0).contains(&magnitude) {
        let decimals = (3.0 - magnitude).max(0.0) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        // "-0" and the like round to zero.
        if s.trim_start_matches('-') == "0" {
            "0".into()
        } else {
            s
        }
    } else {
        let s = format!("{x:.3e}");
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    }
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
        crate::output::write_atomic(&path, text.as_bytes())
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

#[cfg(test)]
mod tests {
    #[test]
    fn significant_digits() {
        for (x, s) in [
            (1.467741935483871, "1.468"),
            (0.012345, "0.01235"),
            (12345.6, "12346"),
            (-0.0004, "-4e-4"),
            (-0.004, "-0.004"),
            (0.05000000000000001, "0.05"),
            (2.0000000000000004, "2"),
            (-0.00001, "-1e-5"),
            (1.2345e-5, "1.234e-5"),
            (2.5e7, "2.5e7"),
            (0.0, "0"),
            (f64::NAN, "-"),
        ] {
            assert_eq!(super::sig(x), s, "{x}");
        }
    }
}
