//! The Python module `tumble._tumble` (re-exported by the package `tumble`): a [`Simulation`]
//! driven from Python through the coupling interface of the library (`tumble::api`).
//!
//! Arrays cross the boundary as numpy arrays of float64 (vectors as `(N, 3)`), in ascending
//! particle id, the order of `ids` (the coupling interface's order). tumble stores particles in
//! cell order and reorders them every so often, so an array in id order is a copy, gathered
//! when it is asked for; `docs/python.md` gives its measured cost. Errors become
//! `tumble.TumbleError` with tumble's message (which names the file, the key and the fix).

use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use tumble::api::Grid;
use tumble::api::{Coupled, ExternalLoads, NewParticle};

create_exception!(
    _tumble,
    TumbleError,
    PyException,
    "An error from tumble: a case file it refuses, a step that blew up, an array of the wrong shape."
);

fn error(e: impl std::fmt::Display) -> PyErr {
    TumbleError::new_err(e.to_string())
}

/// A DEM simulation built from a case file.
#[pyclass(module = "tumble")]
struct Simulation {
    sim: tumble::api::Simulation,
    /// Material names, case-file order, for the state file.
    materials: Vec<String>,
    /// The drum walls of the time series' shell and end columns.
    roles: tumble::api::Roles,
    /// The time series `open_timeseries` opened.
    series: Option<tumble::api::Series>,
}

/// The `(N, 3)` float64 array of one vector field of the particles, gathered into id order.
fn gathered<'py>(
    py: Python<'py>,
    sim: &tumble::api::Simulation,
    field: impl Fn(&tumble::api::Particles) -> &[tumble::api::Vec3],
) -> Bound<'py, PyArray2<f64>> {
    let p = sim.particles();
    let v = field(p);
    let order = p.by_id();
    let mut flat = Vec::with_capacity(3 * order.len());
    for &i in &order {
        flat.extend_from_slice(&v[i].to_array());
    }
    PyArray1::from_vec(py, flat)
        .reshape([order.len(), 3])
        .expect("3 N values")
}

/// One scalar field of the particles, gathered into id order.
fn gathered_scalars<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    sim: &tumble::api::Simulation,
    field: impl Fn(&tumble::api::Particles) -> &[T],
) -> Bound<'py, PyArray1<T>> {
    let p = sim.particles();
    let v = field(p);
    PyArray1::from_vec(py, p.by_id().iter().map(|&i| v[i]).collect())
}

/// The rows of an `(N, 3)` array, `what` naming it in the error.
fn rows(what: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vector3<f64>>> {
    let shape = a.shape();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(error(format!(
            "{what} must be an (N, 3) float64 array, got shape {shape:?}"
        )));
    }
    let view = a.as_array();
    Ok(view
        .rows()
        .into_iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]))
        .collect())
}

impl Simulation {
    fn of(scene: &tumble::api::Scene) -> PyResult<Self> {
        Ok(Self {
            sim: scene.simulation().map_err(error)?,
            materials: scene.materials.iter().map(|m| m.name.clone()).collect(),
            roles: scene.roles(),
            series: None,
        })
    }
}

/// An I/O error naming the file.
fn io_error(path: &Path, e: std::io::Error) -> PyErr {
    error(format!("{}: {e}", path.display()))
}

#[pymethods]
impl Simulation {
    /// The simulation of the case file at `path` (relative paths in it resolve against its
    /// folder).
    #[staticmethod]
    fn from_case(path: PathBuf) -> PyResult<Self> {
        Self::of(&tumble::api::load(&path).map_err(error)?)
    }

    /// The simulation of case-file text; relative paths in it resolve against `base_dir`
    /// (default: the working directory).
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = None))]
    fn from_toml(text: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let file = base_dir.unwrap_or_default().join("inline.toml");
        Self::of(&tumble::api::load_str(text, &file).map_err(error)?)
    }

    /// Writes the particles' state as `tumble run` writes `final.csv` (one row per particle;
    /// a `[[particles]] file` group of a case file starts from it).
    fn write_state(&self, path: PathBuf) -> PyResult<()> {
        tumble::api::write_particles(&path, self.sim.particles(), &self.materials)
            .map_err(|e| io_error(&path, e))
    }

    /// Creates (replaces) `dir/timeseries.csv` and `dir/timeseries_columns.csv`, the time
    /// series of a `tumble run` (SPEC section 9 observables and each wall's load), for rows
    /// that `write_timeseries` appends. `dir` must exist.
    fn open_timeseries(&mut self, dir: PathBuf) -> PyResult<()> {
        let series =
            tumble::api::Series::create(&dir, &self.sim, self.roles.clone()).map_err(error)?;
        self.series = Some(series);
        Ok(())
    }

    /// Appends the current state's row to the series `open_timeseries` opened (time, contacts,
    /// the loads of the last force evaluation), flushed at once.
    fn write_timeseries(&mut self) -> PyResult<()> {
        match self.series.as_mut() {
            Some(s) => s.write(&self.sim).map_err(error),
            None => Err(error(
                "no time series is open. Fix: call open_timeseries(dir) first",
            )),
        }
    }

    /// Writes a VTK PolyData snapshot of the particles (`.vtp`, as the run's `vtk/` series:
    /// radius, velocity, material, resultant contact force, coordination number).
    fn write_vtp(&self, path: PathBuf) -> PyResult<()> {
        let contacts = tumble::api::ParticleContacts::new(
            self.sim.particles(),
            self.sim.contacts().as_deref(),
        );
        tumble::api::write_vtp(&path, self.sim.particles(), &contacts)
            .map_err(|e| io_error(&path, e))
    }

    /// Advances `n` DEM steps (the GIL is released meanwhile).
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let sim = &mut self.sim;
        py.detach(|| {
            for _ in 0..n {
                sim.step();
            }
            sim.check_health()
        })
        .map_err(error)
    }

    /// Advances `dt` (a whole number of DEM steps) holding the external `forces` (and
    /// `torques`) on each particle constant: `(N, 3)` float64 arrays in the order of `ids`.
    /// Returns the coupling report as a dict (`substeps`, `contacts`, `impulse`,
    /// `angular_impulse`, `wall_impulse`). The GIL is released while stepping.
    #[pyo3(signature = (forces, dt, torques = None))]
    fn step_with_external_forces<'py>(
        &mut self,
        py: Python<'py>,
        forces: PyReadonlyArray2<'py, f64>,
        dt: f64,
        torques: Option<PyReadonlyArray2<'py, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let loads = ExternalLoads {
            force: rows("forces", &forces)?,
            torque: torques.as_ref().map(|t| rows("torques", t)).transpose()?,
        };
        let sim = &mut self.sim;
        let report = py
            .detach(|| sim.step_with_external_forces(&loads, dt))
            .map_err(error)?;
        let d = PyDict::new(py);
        d.set_item("substeps", report.substeps)?;
        d.set_item("contacts", report.contacts)?;
        let v = |x: Vector3<f64>| [x.x, x.y, x.z];
        d.set_item("impulse", v(report.impulse))?;
        d.set_item("angular_impulse", v(report.angular_impulse))?;
        d.set_item("wall_impulse", v(report.wall_impulse))?;
        Ok(d)
    }

    /// Adds particles (arrays of one row per particle: `positions` (N, 3), `radii` (N,),
    /// optional `velocities`, `angular_velocities` (N, 3), a material index of the case's
    /// particle materials and a tag for all); returns their ids.
    #[pyo3(signature = (positions, radii, velocities = None, angular_velocities = None, material = 0, tag = 0))]
    #[allow(clippy::too_many_arguments)]
    fn add_particles<'py>(
        &mut self,
        positions: PyReadonlyArray2<'py, f64>,
        radii: Vec<f64>,
        velocities: Option<PyReadonlyArray2<'py, f64>>,
        angular_velocities: Option<PyReadonlyArray2<'py, f64>>,
        material: u16,
        tag: u32,
    ) -> PyResult<Vec<u64>> {
        let x = rows("positions", &positions)?;
        let n = x.len();
        let or_zero = |what: &str, a: &Option<PyReadonlyArray2<'py, f64>>| match a {
            Some(a) => rows(what, a),
            None => Ok(vec![Vector3::zeros(); n]),
        };
        let (v, w) = (
            or_zero("velocities", &velocities)?,
            or_zero("angular_velocities", &angular_velocities)?,
        );
        for (what, len) in [
            ("radii", radii.len()),
            ("velocities", v.len()),
            ("angular_velocities", w.len()),
        ] {
            if len != n {
                return Err(error(format!("{what} has {len} rows for {n} positions")));
            }
        }
        let new: Vec<NewParticle> = (0..n)
            .map(|k| NewParticle {
                position: x[k],
                velocity: v[k],
                angular_velocity: w[k],
                radius: radii[k],
                material,
                tag,
            })
            .collect();
        Coupled::add_particles(&mut self.sim, &new).map_err(error)
    }

    /// Removes the particles with these ids (all or none).
    fn remove_particles(&mut self, ids: Vec<u64>) -> PyResult<()> {
        Coupled::remove_particles(&mut self.sim, &ids).map_err(error)
    }

    /// The particles' solid fraction on the grid of `dims` cells of size `cell` from
    /// `origin`, each sphere's volume split exactly between the cells it overlaps: a float64
    /// array of shape `dims` (index `[i, j, k]`).
    fn solid_fraction<'py>(
        &self,
        py: Python<'py>,
        origin: [f64; 3],
        cell: [f64; 3],
        dims: [usize; 3],
    ) -> PyResult<Bound<'py, numpy::PyArray3<f64>>> {
        let grid = Grid::new(origin, cell, dims).map_err(error)?;
        let fields = grid.deposit(&self.sim.particle_state());
        // tumble's index is x fastest: numpy's Fortran order of shape dims.
        PyArray1::from_vec(py, fields.solid_fraction)
            .reshape_with_order(dims, numpy::npyffi::NPY_ORDER::NPY_FORTRANORDER)
    }

    /// Sets the number of threads stepping uses (results do not depend on it).
    fn set_threads(&mut self, threads: usize) -> PyResult<()> {
        if threads == 0 {
            return Err(error("threads must be at least 1"));
        }
        self.sim.set_threads(threads).map_err(error)
    }

    #[getter]
    fn threads(&self) -> usize {
        self.sim.threads()
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time()
    }

    /// DEM time step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.sim.dt()
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.sim.steps()
    }

    /// Number of particles.
    fn __len__(&self) -> usize {
        self.sim.particles().len()
    }

    /// Particle ids, ascending: the order of every array.
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        gathered_scalars(py, &self.sim, |p| &p.id)
    }

    /// Centres, m, `(N, 3)`.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        gathered(py, &self.sim, |p| &p.position)
    }

    /// Velocities, m/s, `(N, 3)`.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        gathered(py, &self.sim, |p| &p.velocity)
    }

    /// Angular velocities, rad/s, `(N, 3)`.
    #[getter]
    fn angular_velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        gathered(py, &self.sim, |p| &p.angular_velocity)
    }

    /// Radii, m.
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        gathered_scalars(py, &self.sim, |p| &p.radius)
    }

    /// Masses, kg.
    #[getter]
    fn masses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        gathered_scalars(py, &self.sim, |p| &p.mass)
    }

    /// Material index of each particle (case-file order of the materials).
    #[getter]
    fn materials<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u16>> {
        gathered_scalars(py, &self.sim, |p| &p.material)
    }
}

/// Runs the case file `case` to its end in the folder `out`, writing what `tumble run` writes
/// there (time series, snapshots, `final.csv`, checkpoints as the case asks), on `threads`
/// threads (0: one); the GIL is released meanwhile. A folder that already holds files is
/// refused unless `overwrite`, which removes tumble's outputs there and keeps the rest.
/// Returns the run's summary (steps, particles, wall seconds, neighbour builds, model).
#[pyfunction]
#[pyo3(signature = (case, out, threads = 0, overwrite = false))]
fn run(
    py: Python<'_>,
    case: PathBuf,
    out: PathBuf,
    threads: usize,
    overwrite: bool,
) -> PyResult<Bound<'_, PyDict>> {
    let scene = tumble::api::load(&case).map_err(error)?;
    use tumble::api::folder::{self, Prepared};
    if let Prepared::Occupied(contents) =
        folder::prepare(&out, overwrite).map_err(|e| io_error(&out, e))?
    {
        return Err(error(format!(
            "{} already holds {} entries. Fix: overwrite=True to replace tumble's outputs there, or another folder",
            out.display(),
            contents.outputs.len() + contents.others.len()
        )));
    }
    let summary = py
        .detach(|| tumble::api::run(&scene, &out, threads, |_| {}))
        .map_err(error)?;
    let d = PyDict::new(py);
    d.set_item("steps", summary.steps)?;
    d.set_item("particles", summary.particles)?;
    d.set_item("wall_seconds", summary.wall_seconds)?;
    d.set_item("neighbor_builds", summary.neighbor_builds)?;
    d.set_item("model", summary.model)?;
    Ok(d)
}

/// The summary of the run in `run_dir` (what `tumble analyze` writes as summary.json), as a
/// dict.
#[pyfunction]
fn analyze(py: Python<'_>, run_dir: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    let options = tumble::api::AnalyzeOptions::default();
    let summary = tumble::api::analyze(&run_dir, &options).map_err(error)?;
    let text = serde_json::to_string(&summary).map_err(error)?;
    py.import("json")?.call_method1("loads", (text,))
}

#[pymodule]
fn _tumble(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Simulation>()?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add("TumbleError", m.py().get_type::<TumbleError>())?;
    Ok(())
}
