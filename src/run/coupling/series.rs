//! A time series written while another solver drives the simulation: the rows of a run's
//! `timeseries.csv` (the observables of SPEC section 9 and each wall's load), one whenever the
//! coupled program asks, so the same analysis reads a coupled run and a `tumble run`.

use crate::engine::sim::Simulation;
use crate::features::observe::{Roles, sample};
use crate::io::output::csv::TimeseriesWriter;
use std::path::{Path, PathBuf};

/// `dir/timeseries.csv` with its columns file, opened for a coupled simulation.
pub struct Series {
    writer: TimeseriesWriter,
    roles: Roles,
}

impl Series {
    /// Creates (replaces) `dir/timeseries.csv` and `dir/timeseries_columns.csv` with the
    /// columns of `sim`'s walls; `roles` (from [`crate::io::scene::Scene::roles`]) names the drum
    /// walls of the shell and end columns. `dir` must exist.
    pub fn create(dir: &Path, sim: &Simulation, roles: Roles) -> Result<Self, SeriesError> {
        let writer = TimeseriesWriter::create(dir, sim.walls()).map_err(|e| SeriesError {
            path: dir.join("timeseries.csv"),
            source: e,
        })?;
        Ok(Self { writer, roles })
    }

    /// Appends the row of `sim` now: its time, contacts and the loads of its last force
    /// evaluation. Flushed at once, so a coupled program that dies leaves whole rows.
    pub fn write(&mut self, sim: &Simulation) -> Result<(), SeriesError> {
        self.writer
            .write(&sample(sim, &self.roles))
            .map_err(|e| SeriesError {
                path: self.writer.path().to_path_buf(),
                source: e,
            })
    }
}

/// A time-series file that could not be created or written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
pub struct SeriesError {
    pub path: PathBuf,
    pub source: std::io::Error,
}
