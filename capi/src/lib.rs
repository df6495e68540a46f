//! tumble's C ABI (`include/tumble.h`): create a simulation from a case file or a string,
//! read its particles into caller arrays, step it with caller forces, add and remove
//! particles, deposit their solid fraction on a grid, read the wall loads, write its state and
//! snapshots, write and restore checkpoints, set its threads, free it.
//!
//! Contract (the same as [`tumble::api::Coupled`]; `docs/coupling.md` has it in full):
//! - Every per-particle array is in ascending particle id (`tumble_ids`); vectors are
//!   interleaved `x0 y0 z0 x1 y1 z1 ...`, SI units, world frame.
//! - The caller owns every array it passes and must size it for `tumble_particle_count`
//!   (`3 n` doubles for vectors); the library owns the `TumbleSimulation` until
//!   `tumble_free`.
//! - Every function returns a `TumbleStatus`; on an error, `tumble_last_error` gives the
//!   message (per thread, valid until the next call on that thread). A panic inside the
//!   library is caught and reported as `TUMBLE_STATUS_PANIC`; it never unwinds into C.
//! - One simulation may be used from one thread at a time; different simulations are
//!   independent.

#![allow(clippy::missing_safety_doc)] // Every function's safety contract is in its C comment.

use engine::Engine;
use nalgebra::Vector3;
use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use tumble::api::ExternalLoads;
use tumble::api::sphere_volume;
use tumble::api::{Checkpoint, SavedState, checkpoint};

mod engine;

/// A failed call's status and message.
type Failure = (TumbleStatus, String);

/// What a call did.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TumbleStatus {
    /// Success.
    Ok = 0,
    /// A null pointer, an array of the wrong length, or a non-finite value.
    InvalidArgument = 1,
    /// The case file or string was rejected (the message names the field and the fix).
    Case = 2,
    /// The simulation stopped: a blow-up, a particle out of the domain, a coupling step that
    /// is not a multiple of the DEM step.
    Run = 3,
    /// A file could not be read or written.
    Io = 4,
    /// A bug in tumble (a panic), caught at the boundary.
    Panic = 5,
}

/// A simulation, opaque to C.
pub struct TumbleSimulation {
    engine: Engine,
    /// Material names, case-file order (the state file names each particle's).
    materials: Vec<String>,
    /// The drum walls of the time series' shell and end columns.
    roles: tumble::api::Roles,
    /// The time series `tumble_open_timeseries` opened.
    series: Option<tumble::api::Series>,
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_error(message: impl Into<String>) {
    let text = message.into().replace('\0', " ");
    LAST_ERROR.with(|e| *e.borrow_mut() = CString::new(text).unwrap_or_default());
}

/// Runs `f`, turning an error into its status and message, and a panic into `Panic`.
fn guard(f: impl FnOnce() -> Result<(), (TumbleStatus, String)>) -> TumbleStatus {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => {
            set_error("");
            TumbleStatus::Ok
        }
        Ok(Err((status, message))) => {
            set_error(message);
            status
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            set_error(format!("internal error (please report it): {what}"));
            TumbleStatus::Panic
        }
    }
}

fn invalid(message: impl Into<String>) -> (TumbleStatus, String) {
    (TumbleStatus::InvalidArgument, message.into())
}

unsafe fn c_str<'a>(p: *const c_char, what: &str) -> Result<&'a str, (TumbleStatus, String)> {
    if p.is_null() {
        return Err(invalid(format!("{what} is NULL")));
    }
    // SAFETY: the caller passes a NUL-terminated string (the header says so).
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| invalid(format!("{what} is not UTF-8")))
}

unsafe fn simulation<'a>(
    p: *const TumbleSimulation,
) -> Result<&'a TumbleSimulation, (TumbleStatus, String)> {
    // SAFETY: a non-null pointer came from tumble_create_* and was not freed (header).
    unsafe { p.as_ref() }.ok_or_else(|| invalid("the simulation is NULL"))
}

unsafe fn simulation_mut<'a>(
    p: *mut TumbleSimulation,
) -> Result<&'a mut TumbleSimulation, (TumbleStatus, String)> {
    // SAFETY: as `simulation`, and no other call uses it meanwhile (one thread at a time).
    unsafe { p.as_mut() }.ok_or_else(|| invalid("the simulation is NULL"))
}

/// A caller array of `len` values as a slice, or an error naming it.
unsafe fn slice_mut<'a, T>(
    p: *mut T,
    len: usize,
    what: &str,
) -> Result<&'a mut [T], (TumbleStatus, String)> {
    if p.is_null() {
        return Err(invalid(format!("{what} is NULL")));
    }
    // SAFETY: the caller provides `len` writable values (header).
    Ok(unsafe { std::slice::from_raw_parts_mut(p, len) })
}

unsafe fn slice<'a, T>(
    p: *const T,
    len: usize,
    what: &str,
) -> Result<&'a [T], (TumbleStatus, String)> {
    if p.is_null() {
        return Err(invalid(format!("{what} is NULL")));
    }
    // SAFETY: the caller provides `len` readable values (header).
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

/// Interleaved `x0 y0 z0 x1 ...` as vectors.
fn vectors(v: &[f64]) -> Vec<Vector3<f64>> {
    v.chunks_exact(3)
        .map(|c| Vector3::new(c[0], c[1], c[2]))
        .collect()
}

fn check_count(
    sim: &TumbleSimulation,
    n: usize,
    what: &str,
) -> Result<usize, (TumbleStatus, String)> {
    let have = sim.engine.count();
    if n != have {
        return Err(invalid(format!(
            "{what}: sized for {n} particles, the simulation has {have}. Fix: size it with tumble_particle_count"
        )));
    }
    Ok(have)
}

/// Where a new simulation runs: whole, or split across the ranks of an MPI communicator
/// (its Fortran handle).
#[derive(Clone, Copy)]
enum Placement {
    Whole,
    #[cfg(feature = "mpi")]
    Split(i32),
}

fn create(
    scene: Result<tumble::api::Scene, tumble::api::CaseError>,
    out: *mut *mut TumbleSimulation,
    placement: Placement,
) -> Result<(), Failure> {
    if out.is_null() {
        return Err(invalid("the output pointer is NULL"));
    }
    #[allow(unused_mut)] // (only a split simulation changes the scene)
    let mut scene = scene.map_err(|e| (TumbleStatus::Case, e.to_string()))?;
    let case = |e: &dyn std::fmt::Display| (TumbleStatus::Case, e.to_string());
    let engine = match placement {
        Placement::Whole => Engine::Whole(Box::new(scene.simulation().map_err(|e| case(&e))?)),
        #[cfg(feature = "mpi")]
        Placement::Split(handle) => split(&mut scene, handle)?,
    };
    let materials = scene.materials.iter().map(|m| m.name.clone()).collect();
    let boxed = Box::into_raw(Box::new(TumbleSimulation {
        engine,
        materials,
        roles: scene.roles(),
        series: None,
    }));
    // SAFETY: `out` is non-null and points to writable storage for a pointer (header).
    unsafe { *out = boxed };
    Ok(())
}

/// This rank's part of `scene` split across the communicator whose Fortran handle is
/// `handle` (collective): ids kept in order (no spatial sort), one thread per rank unless MPI
/// allows more.
#[cfg(feature = "mpi")]
fn split(scene: &mut tumble::api::Scene, handle: i32) -> Result<Engine, Failure> {
    use tumble::api::{Communicator, Decomposed, MpiRanks};
    let case = |e: &dyn std::fmt::Display| (TumbleStatus::Case, e.to_string());
    // SAFETY: the caller passes a valid handle (header).
    let comm = unsafe { MpiRanks::from_fortran(handle) }.map_err(invalid)?;
    scene.neighbor.sort_interval = Some(0);
    let mut sim = scene.simulation().map_err(|e| case(&e))?;
    if !tumble::api::threads_allowed() {
        sim.set_threads(1)
            .map_err(|e| (TumbleStatus::Run, e.to_string()))?;
    }
    let template = match comm.rank() {
        0 => Some(scene.simulation().map_err(|e| case(&e))?),
        _ => None,
    };
    let ranks = Decomposed::new(sim, comm).map_err(|e| (TumbleStatus::Run, e.to_string()))?;
    Ok(Engine::Split(Box::new(engine::Split {
        ranks,
        scene: scene.clone(),
        template,
    })))
}

/// Creates a simulation at t = 0 from the case file at `path` (relative paths in it resolve
/// against its folder). On success `*out` owns it: free it with `tumble_free`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_create_from_file(
    path: *const c_char,
    out: *mut *mut TumbleSimulation,
) -> TumbleStatus {
    guard(|| {
        let path = unsafe { c_str(path, "path") }?;
        create(tumble::api::load(Path::new(path)), out, Placement::Whole)
    })
}

/// Creates a simulation from case-file text. `name` is the file name that messages quote and
/// relative paths resolve against (e.g. "coupled.toml" for the working folder).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_create_from_string(
    text: *const c_char,
    name: *const c_char,
    out: *mut *mut TumbleSimulation,
) -> TumbleStatus {
    guard(|| {
        let text = unsafe { c_str(text, "text") }?;
        let name = unsafe { c_str(name, "name") }?;
        create(
            tumble::api::load_str(text, Path::new(name)),
            out,
            Placement::Whole,
        )
    })
}

/// As tumble_create_from_file, split across the ranks of an MPI communicator: a collective
/// call, with the same case on every rank. `comm` is the communicator's Fortran handle,
/// `MPI_Comm_c2f(comm)` in C (so that this header needs no mpi.h). Each rank then reads and
/// loads the particles it owns (`tumble_particle_count`, `tumble_ids`, `tumble_get` and
/// `tumble_step` see only those, in ascending id), and every call that changes the simulation
/// is collective; the run has the same bits on any number of ranks (docs/coupling.md, "On
/// several ranks"). Initialise MPI with MPI_Init_thread at MPI_THREAD_SERIALIZED to let a
/// rank use more than one thread. Free it with tumble_free before MPI_Finalize.
/// Only in a library built with the `mpi` feature.
#[cfg(feature = "mpi")]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_create_from_file_mpi(
    path: *const c_char,
    comm: i32,
    out: *mut *mut TumbleSimulation,
) -> TumbleStatus {
    guard(|| {
        let path = unsafe { c_str(path, "path") }?;
        create(
            tumble::api::load(Path::new(path)),
            out,
            Placement::Split(comm),
        )
    })
}

/// As tumble_create_from_string, split across the ranks of an MPI communicator (see
/// tumble_create_from_file_mpi). Only in a library built with the `mpi` feature.
#[cfg(feature = "mpi")]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_create_from_string_mpi(
    text: *const c_char,
    name: *const c_char,
    comm: i32,
    out: *mut *mut TumbleSimulation,
) -> TumbleStatus {
    guard(|| {
        let text = unsafe { c_str(text, "text") }?;
        let name = unsafe { c_str(name, "name") }?;
        let scene = tumble::api::load_str(text, Path::new(name));
        create(scene, out, Placement::Split(comm))
    })
}

/// Frees a simulation (NULL is ignored).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_free(sim: *mut TumbleSimulation) {
    if !sim.is_null() {
        // SAFETY: it came from tumble_create_* (Box::into_raw) and is freed once (header).
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(sim) })));
    }
}

/// The message of the last failed call on this thread ("" after a success). The string is
/// owned by the library and valid until the next call on this thread.
#[unsafe(no_mangle)]
pub extern "C" fn tumble_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// Number of particles (0 for NULL).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_particle_count(sim: *const TumbleSimulation) -> usize {
    unsafe { sim.as_ref() }.map_or(0, |s| s.engine.count())
}

/// Number of walls, in case-file order (0 for NULL).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_wall_count(sim: *const TumbleSimulation) -> usize {
    unsafe { sim.as_ref() }.map_or(0, |s| s.engine.sim().walls().len())
}

/// The DEM's time step, s (0 for NULL).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_dem_dt(sim: *const TumbleSimulation) -> f64 {
    unsafe { sim.as_ref() }.map_or(0.0, |s| s.engine.sim().dt())
}

/// Simulated time, s (0 for NULL).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_time(sim: *const TumbleSimulation) -> f64 {
    unsafe { sim.as_ref() }.map_or(0.0, |s| s.engine.sim().time())
}

/// Copies the particle ids, ascending, into `ids` (`n` values, n = tumble_particle_count).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_ids(
    sim: *const TumbleSimulation,
    ids: *mut u64,
    n: usize,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation(sim) }?;
        check_count(sim, n, "ids")?;
        let out = unsafe { slice_mut(ids, n, "ids") }?;
        let p = sim.engine.sim().particles();
        for (o, i) in out.iter_mut().zip(sim.engine.order()) {
            *o = p.id[i];
        }
        Ok(())
    })
}

/// Which per-particle quantity to copy.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TumbleField {
    /// Centres, m (3 values per particle).
    Position = 0,
    /// m/s (3 per particle).
    Velocity = 1,
    /// rad/s (3 per particle).
    AngularVelocity = 2,
    /// m (1 per particle).
    Radius = 3,
    /// kg (1 per particle).
    Mass = 4,
    /// m^3 (1 per particle).
    Volume = 5,
}

impl TumbleField {
    fn width(self) -> usize {
        match self {
            Self::Position | Self::Velocity | Self::AngularVelocity => 3,
            Self::Radius | Self::Mass | Self::Volume => 1,
        }
    }
}

/// Copies one quantity of every particle, in id order, into `values`: `len` doubles, which
/// must be 3 n for vectors (interleaved x, y, z) and n for scalars. `field` is a
/// `TumbleField`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_get(
    sim: *const TumbleSimulation,
    field: i32,
    values: *mut f64,
    len: usize,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation(sim) }?;
        // An int from C, not the enum: a value outside the enum must be an error, not UB.
        let field = match field {
            0 => TumbleField::Position,
            1 => TumbleField::Velocity,
            2 => TumbleField::AngularVelocity,
            3 => TumbleField::Radius,
            4 => TumbleField::Mass,
            5 => TumbleField::Volume,
            other => return Err(invalid(format!("{other} is not a TumbleField"))),
        };
        let p = sim.engine.sim().particles();
        let order = sim.engine.order();
        let width = field.width();
        if len != width * order.len() {
            return Err(invalid(format!(
                "{field:?}: {len} values for {} particles, expected {}",
                order.len(),
                width * order.len()
            )));
        }
        let out = unsafe { slice_mut(values, len, "values") }?;
        let vectors = match field {
            TumbleField::Position => Some(&p.position),
            TumbleField::Velocity => Some(&p.velocity),
            TumbleField::AngularVelocity => Some(&p.angular_velocity),
            TumbleField::Radius | TumbleField::Mass | TumbleField::Volume => None,
        };
        if let Some(v) = vectors {
            for (o, &i) in out.chunks_exact_mut(3).zip(&order) {
                o.copy_from_slice(&v[i].to_array());
            }
        } else {
            for (o, &i) in out.iter_mut().zip(&order) {
                *o = match field {
                    TumbleField::Mass => p.mass[i],
                    TumbleField::Volume => sphere_volume(p.radius[i]),
                    _ => p.radius[i],
                };
            }
        }
        Ok(())
    })
}

/// Advances `dt_coupling` seconds (a whole multiple of tumble_dem_dt) holding the forces
/// `forces` (3 n doubles, id order, N) and, unless NULL, the torques `torques` (3 n, N m)
/// constant. `substeps` (unless NULL) receives the number of DEM steps taken. On an error
/// the state is unchanged if the arguments were refused (TUMBLE_STATUS_INVALID_ARGUMENT) and
/// is the failing step's if the run stopped (TUMBLE_STATUS_RUN).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_step(
    sim: *mut TumbleSimulation,
    forces: *const f64,
    torques: *const f64,
    n: usize,
    dt_coupling: f64,
    substeps: *mut u64,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation_mut(sim) }?;
        check_count(sim, n, "forces")?;
        let force = vectors(unsafe { slice(forces, 3 * n, "forces") }?);
        let torque = if torques.is_null() {
            None
        } else {
            Some(vectors(unsafe { slice(torques, 3 * n, "torques") }?))
        };
        let report = sim
            .engine
            .coupled_mut()
            .step_with_external_forces(&ExternalLoads { force, torque }, dt_coupling)
            .map_err(|e| {
                use tumble::api::CouplingError as E;
                let status = match e {
                    E::WrongLength { .. }
                    | E::NonFinite { .. }
                    | E::NotAMultiple { .. }
                    | E::TorquesIgnored => TumbleStatus::InvalidArgument,
                    E::Run(_) => TumbleStatus::Run,
                };
                (status, e.to_string())
            })?;
        if !substeps.is_null() {
            // SAFETY: non-null, points to a u64 (header).
            unsafe { *substeps = report.substeps };
        }
        Ok(())
    })
}

/// Copies each wall's load of the last force evaluation, in case-file order: the force the
/// particles exert on it (N) into `forces` and its moment about the wall's load axis point
/// (N m) into `moments` (either may be NULL); each 3 * walls doubles, walls =
/// tumble_wall_count.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_wall_loads(
    sim: *const TumbleSimulation,
    forces: *mut f64,
    moments: *mut f64,
    walls: usize,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation(sim) }?;
        let loads = sim.engine.sim().wall_loads();
        if walls != loads.len() {
            return Err(invalid(format!(
                "sized for {walls} walls, the simulation has {}",
                loads.len()
            )));
        }
        for (p, pick) in [(forces, 0), (moments, 1)] {
            if p.is_null() {
                continue;
            }
            let out = unsafe { slice_mut(p, 3 * walls, "wall loads") }?;
            for (o, l) in out.chunks_exact_mut(3).zip(loads) {
                let v = if pick == 0 { l.force } else { l.moment };
                o.copy_from_slice(&v.to_array());
            }
        }
        Ok(())
    })
}

/// Writes the simulation's complete state to the checkpoint file `path` (atomically: a
/// temporary file, flushed and renamed). On a split simulation a collective call: rank 0
/// gathers the state and writes it, the same file as one rank would write.
/// `tumble_restore_checkpoint` on a simulation created from the same case continues from it
/// bit for bit.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_write_checkpoint(
    sim: *mut TumbleSimulation,
    path: *const c_char,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation_mut(sim) }?;
        let path = unsafe { c_str(path, "path") }?;
        let Some(simulation) = sim.engine.save_state()? else {
            return Ok(());
        };
        let checkpoint = Checkpoint {
            simulation,
            plugins: SavedState::default(),
        };
        checkpoint::write(Path::new(path), &checkpoint).map_err(checkpoint_error)
    })
}

/// Replaces the simulation's state with the checkpoint at `path` (on a split simulation a
/// collective call: every rank reads the file, and it may have been written on any number
/// of ranks), written by
/// `tumble_write_checkpoint` (or `tumble run`) for the same case: the same time step,
/// integrator, models and walls, else TUMBLE_STATUS_CASE and nothing changes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_restore_checkpoint(
    sim: *mut TumbleSimulation,
    path: *const c_char,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation_mut(sim) }?;
        let path = unsafe { c_str(path, "path") }?;
        let checkpoint = checkpoint::read(Path::new(path)).map_err(checkpoint_error)?;
        sim.engine.restore_state(checkpoint.simulation)
    })
}

fn checkpoint_error(e: checkpoint::CheckpointError) -> (TumbleStatus, String) {
    let status = match e {
        checkpoint::CheckpointError::Io { .. } => TumbleStatus::Io,
        _ => TumbleStatus::Case,
    };
    (status, e.to_string())
}

/// Adds `n` particles between coupling steps: `positions` (3 n doubles, m), `radii` (n, m),
/// and unless NULL `velocities` and `angular_velocities` (3 n each; NULL: at rest), all of
/// material `material` (an index of the case's particle materials, case-file order) and tag
/// `tag`. Unless NULL, `ids` (n values) receives their new ids, each above every earlier one.
/// All or none are added; the other particles keep their ids, order and histories.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn tumble_add_particles(
    sim: *mut TumbleSimulation,
    n: usize,
    positions: *const f64,
    radii: *const f64,
    velocities: *const f64,
    angular_velocities: *const f64,
    material: u16,
    tag: u32,
    ids: *mut u64,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation_mut(sim) }?;
        let x = vectors(unsafe { slice(positions, 3 * n, "positions") }?);
        let r = unsafe { slice(radii, n, "radii") }?;
        let or_rest =
            |p: *const f64, what: &str| -> Result<Vec<Vector3<f64>>, (TumbleStatus, String)> {
                if p.is_null() {
                    Ok(vec![Vector3::zeros(); n])
                } else {
                    Ok(vectors(unsafe { slice(p, 3 * n, what) }?))
                }
            };
        let (v, w) = (
            or_rest(velocities, "velocities")?,
            or_rest(angular_velocities, "angular_velocities")?,
        );
        let new: Vec<tumble::api::NewParticle> = (0..n)
            .map(|k| tumble::api::NewParticle {
                position: x[k],
                velocity: v[k],
                angular_velocity: w[k],
                radius: r[k],
                material,
                tag,
            })
            .collect();
        let added = sim
            .engine
            .coupled_mut()
            .add_particles(&new)
            .map_err(|e| invalid(e.to_string()))?;
        if !ids.is_null() {
            unsafe { slice_mut(ids, n, "ids") }?.copy_from_slice(&added);
        }
        Ok(())
    })
}

/// Removes the `n` particles whose ids are in `ids`, between coupling steps (all or none).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_remove_particles(
    sim: *mut TumbleSimulation,
    ids: *const u64,
    n: usize,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation_mut(sim) }?;
        let ids = unsafe { slice(ids, n, "ids") }?;
        sim.engine
            .coupled_mut()
            .remove_particles(ids)
            .map_err(|e| invalid(e.to_string()))
    })
}

/// Deposits the particles' volume on the grid of `dims[0] x dims[1] x dims[2]` cells of size
/// `cell` (3 doubles, m) from the corner `origin` (3 doubles): `solid_fraction` (`len` =
/// dims[0] dims[1] dims[2] doubles) receives each cell's particle volume over its volume,
/// cell (i, j, k) at index i + dims[0] (j + dims[1] k) (x fastest). Each sphere's volume is
/// split exactly between the cells it overlaps (docs/coupling.md).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_solid_fraction(
    sim: *const TumbleSimulation,
    origin: *const f64,
    cell: *const f64,
    dims: *const usize,
    solid_fraction: *mut f64,
    len: usize,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation(sim) }?;
        let origin = unsafe { slice(origin, 3, "origin") }?;
        let cell = unsafe { slice(cell, 3, "cell") }?;
        let dims = unsafe { slice(dims, 3, "dims") }?;
        let grid = tumble::api::Grid::new(
            [origin[0], origin[1], origin[2]],
            [cell[0], cell[1], cell[2]],
            [dims[0], dims[1], dims[2]],
        )
        .map_err(|e| invalid(e.to_string()))?;
        if len != grid.len() {
            return Err(invalid(format!(
                "solid_fraction: {len} values for {} cells",
                grid.len()
            )));
        }
        let out = unsafe { slice_mut(solid_fraction, len, "solid_fraction") }?;
        out.copy_from_slice(
            &grid
                .deposit(&sim.engine.coupled().particle_state())
                .solid_fraction,
        );
        Ok(())
    })
}

/// Sets the number of threads stepping uses (at least 1; results do not depend on it).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_set_threads(
    sim: *mut TumbleSimulation,
    threads: usize,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation_mut(sim) }?;
        if threads == 0 {
            return Err(invalid("threads must be at least 1"));
        }
        sim.engine.set_threads(threads)
    })
}

/// Writes the particles' state to `path` as `tumble run` writes `final.csv` (a case file's
/// `[[particles]] file` group starts from it).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_write_state(
    sim: *const TumbleSimulation,
    path: *const c_char,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation(sim) }?;
        let path = unsafe { c_str(path, "path") }?;
        let whole = sim.engine.whole("tumble_write_state")?;
        tumble::api::write_particles(Path::new(path), whole.particles(), &sim.materials)
            .map_err(|e| (TumbleStatus::Io, format!("{path}: {e}")))
    })
}

/// Creates (replaces) `dir/timeseries.csv` and `dir/timeseries_columns.csv`, the time series
/// of a `tumble run` (SPEC section 9 observables and each wall's load), for the rows
/// `tumble_write_timeseries` appends. `dir` must exist.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_open_timeseries(
    sim: *mut TumbleSimulation,
    dir: *const c_char,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation_mut(sim) }?;
        let dir = unsafe { c_str(dir, "dir") }?;
        let whole = sim.engine.whole("tumble_open_timeseries")?;
        let series = tumble::api::Series::create(Path::new(dir), whole, sim.roles.clone())
            .map_err(|e| (TumbleStatus::Io, e.to_string()))?;
        sim.series = Some(series);
        Ok(())
    })
}

/// Appends the current state's row (time, contacts, the loads of the last force evaluation)
/// to the series `tumble_open_timeseries` opened, flushed at once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_write_timeseries(sim: *mut TumbleSimulation) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation_mut(sim) }?;
        match sim.series.as_mut() {
            Some(s) => s
                .write(sim.engine.whole("tumble_write_timeseries")?)
                .map_err(|e| (TumbleStatus::Io, e.to_string())),
            None => Err((
                TumbleStatus::InvalidArgument,
                "no time series is open. Fix: call tumble_open_timeseries first".to_string(),
            )),
        }
    })
}

/// Writes a VTK PolyData snapshot of the particles to `path` (`.vtp`, as a run's `vtk/`
/// series: radius, velocity, material, resultant contact force, coordination number).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tumble_write_vtp(
    sim: *const TumbleSimulation,
    path: *const c_char,
) -> TumbleStatus {
    guard(|| {
        let sim = unsafe { simulation(sim) }?;
        let path = unsafe { c_str(path, "path") }?;
        let whole = sim.engine.whole("tumble_write_vtp")?;
        let p = whole.particles();
        let contacts = tumble::api::ParticleContacts::new(p, whole.contacts().as_deref());
        tumble::api::write_vtp(Path::new(path), p, &contacts)
            .map_err(|e| (TumbleStatus::Io, format!("{path}: {e}")))
    })
}
