//! The collision-energy spectra of a run in `tumble analyze` (`spectra/impacts.csv`,
//! [`crate::features::spectra`]): the collision frequency per logarithmic energy bin, and the frequency
//! of collisions at least as energetic, per kind of contact, on log-log axes.

use super::AnalysisError;
use crate::base::plot::{Figure, Series, Style, render};
use std::path::Path;

/// One row of `spectra/impacts.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Bin {
    pub kind: String,
    pub low: f64,
    pub high: f64,
    pub collisions: u64,
    pub frequency: f64,
    pub at_least: f64,
}

/// The table's comment line and rows; `None` when the run wrote no spectra.
pub fn read(dir: &Path) -> Result<Option<(String, Vec<Bin>)>, AnalysisError> {
    let path = dir.join("spectra/impacts.csv");
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| AnalysisError::io(&path, e))?;
    let bad = |line: usize, problem: String| AnalysisError::Format {
        file: path.clone(),
        line,
        problem,
    };
    let mut title = String::new();
    let mut bins = Vec::new();
    for (k, line) in text.lines().enumerate() {
        if let Some(comment) = line.strip_prefix("# ") {
            // "collision-energy spectra over t in (a, b] s (N steps, T s); ...": the window.
            title = comment
                .split(';')
                .next()
                .unwrap_or(comment)
                .replace("collision-energy spectra over", "collisions counted over")
                .to_string();
            continue;
        }
        if line.starts_with("kind,") || line.is_empty() {
            continue;
        }
        let c: Vec<&str> = line.split(',').collect();
        if c.len() != 6 {
            return Err(bad(k + 1, format!("{} columns, not 6", c.len())));
        }
        let number = |i: usize| {
            c[i].parse::<f64>().map_err(|_| {
                bad(
                    k + 1,
                    format!("column {} is not a number: {:?}", i + 1, c[i]),
                )
            })
        };
        bins.push(Bin {
            kind: c[0].to_string(),
            low: number(1)?,
            high: number(2)?,
            collisions: number(3)? as u64,
            frequency: number(4)?,
            at_least: number(5)?,
        });
    }
    Ok(Some((title, bins)))
}

/// `impact-spectra.png` (frequency per bin at the bin's geometric centre) and
/// `impact-spectra-cumulative.png` (frequency of collisions at least as energetic as a bin's
/// lower edge), when the run wrote spectra.
pub fn plots(out: &Path, dir: &Path) -> Result<(), AnalysisError> {
    let Some((title, bins)) = read(dir)? else {
        return Ok(());
    };
    let kinds: Vec<&str> = crate::features::spectra::Kind::ALL
        .iter()
        .map(|k| k.name())
        .collect();
    // Each kind's non-empty bins as runs of neighbours: an empty bin (no collision, nothing on
    // a log axis) breaks the line rather than being bridged; a lone bin is a point.
    let series = |value: &dyn Fn(&Bin) -> (f64, f64)| -> Vec<Series> {
        let mut out = Vec::new();
        for (k, kind) in kinds.iter().enumerate() {
            let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for b in bins.iter().filter(|b| b.kind == *kind && b.low > 0.0) {
                let p = value(b);
                if p.1 > 0.0 {
                    if let Some(r) = runs.last_mut() {
                        r.push(p);
                    }
                } else if runs.last().is_some_and(|r| !r.is_empty()) {
                    runs.push(Vec::new());
                }
            }
            runs.retain(|r| !r.is_empty());
            // The legend names the kind at its longest run, drawn as a line.
            let longest = (0..runs.len()).max_by_key(|&i| runs[i].len());
            for (i, run) in runs.into_iter().enumerate() {
                let style = if run.len() == 1 {
                    Style::Points
                } else {
                    Style::Line
                };
                let label = if Some(i) == longest {
                    kind.to_string()
                } else {
                    String::new()
                };
                out.push(Series::new(label, run, style).coloured(k));
            }
        }
        out
    };
    let figures = [
        (
            "impact-spectra",
            "Collision-energy spectra: collisions per energy bin",
            "collisions per second in the bin (1/s)",
            series(&|b| ((b.low * b.high).sqrt(), b.frequency)),
        ),
        (
            "impact-spectra-cumulative",
            "Collision-energy spectra: collisions at least as energetic",
            "collisions per second with at least this energy (1/s)",
            series(&|b| (b.low, b.at_least)),
        ),
    ];
    for (name, heading, y_label, lines) in figures {
        if lines.is_empty() {
            continue;
        }
        let mut figure = Figure::new(
            name,
            heading,
            "normal impact energy at first contact, m* v_n^2 / 2 (J)",
            y_label,
        )
        .log_log()
        .note(title.clone())
        .note("each bin's count over the window's length; gaps are bins without a collision");
        for s in lines {
            figure = figure.with(s);
        }
        render(&figure, out).map_err(|e| super::plot_error(out, e))?;
    }
    Ok(())
}
