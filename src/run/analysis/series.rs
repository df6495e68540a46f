//! Reading a run's `timeseries.csv` (and the units from `timeseries_columns.csv`).

use super::AnalysisError;
use std::path::Path;

/// The sampled observables of a run, column by column.
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub names: Vec<String>,
    pub units: Vec<String>,
    /// `columns[k][s]`: column `k` at sample `s`.
    pub columns: Vec<Vec<f64>>,
}

impl Series {
    /// Reads `dir/timeseries.csv`. A last line without its newline (a run killed mid-write) is
    /// left out; any other unreadable value is an error naming the line and column.
    pub fn read(dir: &Path) -> Result<Self, AnalysisError> {
        let mut series = Self::read_csv(&dir.join("timeseries.csv"))?;
        series.units = Self::units(dir, &series.names);
        Ok(series)
    }

    /// Reads a CSV of numbered columns with a header (`flow.csv`), its units unknown, as
    /// [`Series::read`] reads `timeseries.csv`.
    pub fn read_csv(path: &Path) -> Result<Self, AnalysisError> {
        let path = path.to_path_buf();
        let text = std::fs::read_to_string(&path).map_err(|e| AnalysisError::io(&path, e))?;
        let mut lines = text.split_inclusive('\n');
        let header = lines.next().ok_or_else(|| AnalysisError::Format {
            file: path.clone(),
            line: 1,
            problem: "empty file".into(),
        })?;
        let names: Vec<String> = header.trim().split(',').map(str::to_string).collect();
        let mut columns = vec![Vec::new(); names.len()];
        for (k, line) in lines.enumerate() {
            if !line.ends_with('\n') {
                break;
            }
            let values: Vec<&str> = line.trim().split(',').collect();
            if values.len() != names.len() {
                return Err(AnalysisError::Format {
                    file: path.clone(),
                    line: k + 2,
                    problem: format!("{} values for {} columns", values.len(), names.len()),
                });
            }
            for (c, v) in values.iter().enumerate() {
                let x = v.parse().map_err(|_| AnalysisError::Format {
                    file: path.clone(),
                    line: k + 2,
                    problem: format!("column {} ({}): {v:?} is not a number", c + 1, names[c]),
                })?;
                columns[c].push(x);
            }
        }
        Ok(Self {
            units: vec![String::new(); names.len()],
            names,
            columns,
        })
    }

    /// Units from `timeseries_columns.csv` (`column,unit,meaning`), empty where unknown.
    fn units(dir: &Path, names: &[String]) -> Vec<String> {
        let text = std::fs::read_to_string(dir.join("timeseries_columns.csv")).unwrap_or_default();
        names
            .iter()
            .map(|n| {
                text.lines()
                    .filter_map(|l| l.split_once(','))
                    .find(|(name, _)| name == n)
                    .and_then(|(_, rest)| rest.split_once(','))
                    .map_or(String::new(), |(unit, _)| unit.to_string())
            })
            .collect()
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let k = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[k])
    }

    /// The samples of column `name` taken in the window `[from, to]` (ends included, as the
    /// summary's statistics take them).
    pub fn window(&self, name: &str, [from, to]: [f64; 2]) -> Option<Vec<f64>> {
        let x = self.column(name)?;
        let t = self.time();
        Some(
            t.iter()
                .zip(x)
                .filter(|(t, _)| **t >= from && **t <= to)
                .map(|(_, &x)| x)
                .collect(),
        )
    }

    /// Sample times.
    pub fn time(&self) -> &[f64] {
        self.column("t").unwrap_or(&[])
    }
}
