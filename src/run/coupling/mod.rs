//! The coupling interface: how a CFD or SPH code drives tumble.
//!
//! The other solver reads the particle state it needs, computes a force (and optionally a
//! torque) on every particle, and asks the DEM to advance one coupling step holding those loads
//! constant. Vectors at this boundary are nalgebra's `Vector3<f64>`; inside, tumble uses glam.
//!
//! **Order and identity.** Every array of a [`ParticleState`] and of [`ExternalLoads`] is in
//! ascending particle id, the order of [`ParticleState::ids`]. Ids are stable for the life of a
//! particle, whatever tumble does with its memory (it reorders particles by cell every so
//! often), so a particle keeps its id from one coupling step to the next. Particles added
//! ([`Coupled::add_particles`], new ids never reused) or removed
//! ([`Coupled::remove_particles`]) between coupling steps leave every other particle's id,
//! contact histories and order unchanged; the next `loads` must then have the new count.
//!
//! **Sub-stepping.** `dt_coupling` must be a whole multiple of the DEM step (to a relative
//! 1e-9); tumble takes `dt_coupling / dt` steps of its own `dt` with the loads held constant and
//! otherwise returns [`CouplingError::NotAMultiple`] without moving. (A shortened last step
//! would change the integrator's step between coupling steps, which the history corrections
//! and velocity Verlet's half kicks do not expect.) With the Euler integrators every kick of a
//! coupling step uses its loads, and the reported `impulse` is exactly what the particles
//! received (`tests/coupling.rs`); with velocity Verlet the first half kick of a coupling step
//! still uses the previous step's loads (its last force evaluation), so a run of coupling
//! steps with loads `F_0 .. F_last` gives the particles `sum F_k dt_coupling` less
//! `(F_last - F_0) dt / 2`: half a DEM step of the change in loads (also tested).
//!
//! ```
//! use nalgebra::Vector3;
//! use tumble::api::{Coupled, ExternalLoads};
//!
//! let case = r#"
//! [simulation]
//! dt = 1e-6
//! duration = 1.0
//! gravity = [0, -9.81, 0]
//! [model]
//! normal = "ttin"
//! tangential = "ddt"
//! [[material]]
//! name = "glass"
//! youngs_modulus = 5e8
//! poisson = 0.25
//! density = 2500
//! [[pair]]
//! materials = ["glass", "glass"]
//! friction = 0.0
//! restitution = 0.9
//! [[particles]]
//! material = "glass"
//! radius = 0.001
//! positions = [[0, 0, 0]]
//! "#;
//! let scene = tumble::api::load_str(case, "inline.toml".as_ref()).unwrap();
//! let mut sim = scene.simulation().unwrap();
//! // A constant upward force equal to the weight: the sphere stays at rest.
//! let weight = sim.particle_state().masses[0] * 9.81;
//! let loads = ExternalLoads::forces(vec![Vector3::new(0.0, weight, 0.0)]);
//! let report = sim.step_with_external_forces(&loads, 5e-5).unwrap();
//! assert_eq!(report.substeps, 50);
//! assert!(sim.particle_state().velocities[0].norm() < 1e-12);
//! ```

pub mod grid;
pub mod series;

use crate::Vec3;
use crate::base::exact::ExactSum;
use crate::engine::error::{EditError, RunError};
use crate::engine::material::sphere_volume;
use crate::engine::particles::{ParticleInit, Particles};
use crate::engine::sim::Simulation;
use nalgebra::Vector3;

/// What the other solver reads, in ascending id order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParticleState {
    pub ids: Vec<u64>,
    /// Centres, m.
    pub positions: Vec<Vector3<f64>>,
    /// m/s.
    pub velocities: Vec<Vector3<f64>>,
    /// rad/s.
    pub angular_velocities: Vec<Vector3<f64>>,
    /// m.
    pub radii: Vec<f64>,
    /// m^3.
    pub volumes: Vec<f64>,
    /// kg.
    pub masses: Vec<f64>,
}

/// Loads held constant over one coupling step, in the order of [`ParticleState::ids`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExternalLoads {
    /// Force on each particle, N.
    pub force: Vec<Vector3<f64>>,
    /// Torque on each particle, N m (`None`: no torque).
    pub torque: Option<Vec<Vector3<f64>>>,
}

impl ExternalLoads {
    /// Forces only.
    pub fn forces(force: Vec<Vector3<f64>>) -> Self {
        Self {
            force,
            torque: None,
        }
    }
}

/// A particle the other solver adds between coupling steps (for example where its inflow
/// boundary injects solids).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewParticle {
    /// Centre, m.
    pub position: Vector3<f64>,
    /// m/s.
    pub velocity: Vector3<f64>,
    /// rad/s.
    pub angular_velocity: Vector3<f64>,
    /// m.
    pub radius: f64,
    /// Index of a material that the scene's particles already use (case-file order).
    pub material: u16,
    /// Colour tag, as in the case file.
    pub tag: u32,
}

/// What one coupling step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CouplingReport {
    /// DEM steps taken.
    pub substeps: u64,
    /// Contacts at the end of the step (particle-particle plus particle-wall).
    pub contacts: usize,
    /// Momentum the loads gave the particles, `sum F dt_coupling`, N s.
    pub impulse: Vector3<f64>,
    /// Angular momentum the torques gave them, N m s.
    pub angular_impulse: Vector3<f64>,
    /// Momentum the walls gave the particles, `sum F_wall dt` over the sub-steps' force
    /// evaluations (the reaction of the walls' loads), N s. With gravity `M g dt_coupling`, the
    /// loads' `impulse` and this, the particles' momentum balances exactly with the Euler
    /// integrators (particle-particle forces cancel in pairs); velocity Verlet owes half a step
    /// of the change, as for the loads.
    pub wall_impulse: Vector3<f64>,
}

/// Why a coupling step was refused or stopped.
#[derive(Debug, thiserror::Error)]
pub enum CouplingError {
    #[error(
        "dt_coupling = {dt_coupling:e} s is not a whole multiple of the DEM step {dt:e} s. Fix: pass a multiple of {dt:e} s"
    )]
    NotAMultiple { dt_coupling: f64, dt: f64 },
    #[error("{what}: {got} values for {expected} particles. Fix: one per particle, in id order")]
    WrongLength {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{what} of particle id {id} is not finite. Fix: check the coupled solver's output")]
    NonFinite { what: &'static str, id: u64 },
    #[error(
        "torques were given, but this scene integrates no rotation (no pair of materials that \
         meet in it has friction or rolling resistance), so they would be lost. Fix: pass no \
         torques, or give the pair friction"
    )]
    TorquesIgnored,
    #[error("{0}")]
    Run(#[from] RunError),
}

/// A DEM that another solver can drive.
pub trait Coupled {
    /// The DEM's own time step, s.
    fn dem_dt(&self) -> f64;
    /// The particle state, in ascending id order.
    fn particle_state(&self) -> ParticleState;
    /// Advances `dt_coupling` holding `loads` constant (see the module's sub-stepping rule).
    fn step_with_external_forces(
        &mut self,
        loads: &ExternalLoads,
        dt_coupling: f64,
    ) -> Result<CouplingReport, CouplingError>;
    /// Adds particles between coupling steps; returns their ids (above every earlier id).
    fn add_particles(&mut self, new: &[NewParticle]) -> Result<Vec<u64>, EditError>;
    /// Removes the particles with these ids between coupling steps (all or none).
    fn remove_particles(&mut self, ids: &[u64]) -> Result<(), EditError>;
}

fn to_na(v: Vec3) -> Vector3<f64> {
    Vector3::from(v)
}

fn to_glam(v: &Vector3<f64>) -> Vec3 {
    Vec3::from(*v)
}

impl Coupled for Simulation {
    fn dem_dt(&self) -> f64 {
        self.dt()
    }

    fn particle_state(&self) -> ParticleState {
        state_of(self.particles(), &self.particles().by_id())
    }

    fn add_particles(&mut self, new: &[NewParticle]) -> Result<Vec<u64>, EditError> {
        let inits: Vec<ParticleInit> = new.iter().map(NewParticle::init).collect();
        Simulation::add_particles(self, &inits)
    }

    fn remove_particles(&mut self, ids: &[u64]) -> Result<(), EditError> {
        Simulation::remove_particles(self, ids)
    }

    fn step_with_external_forces(
        &mut self,
        loads: &ExternalLoads,
        dt_coupling: f64,
    ) -> Result<CouplingReport, CouplingError> {
        let dt = self.dt();
        let substeps = substeps(dt, dt_coupling)?;
        let state_ids = {
            let p = self.particles();
            let mut ids = p.id.clone();
            ids.sort_unstable();
            ids
        };
        let (force, torque) = checked_loads(&state_ids, loads, self.rotation_enabled())?;
        let mut wall_impulse = Vec3::ZERO;
        // Load index of each storage slot, rebuilt only when the storage order changes (tumble
        // reorders particles by cell every so often; ids stay).
        let (mut slot_ids, mut load_of): (Vec<u64>, Vec<usize>) = (Vec::new(), Vec::new());
        for _ in 0..substeps {
            self.step_with(|p| {
                if p.id != slot_ids {
                    slot_ids.clone_from(&p.id);
                    load_of =
                        p.id.iter()
                            .map(|id| state_ids.binary_search(id).unwrap_or(usize::MAX))
                            .collect();
                }
                for (i, &k) in load_of.iter().enumerate() {
                    if k != usize::MAX {
                        p.force[i] += force[k];
                        if let Some(t) = &torque {
                            p.torque[i] += t[k];
                        }
                    }
                }
            });
            wall_impulse -= self.wall_loads().iter().map(|l| l.force).sum::<Vec3>() * dt;
        }
        self.check_health()?;
        let [impulse, angular_impulse] = impulses(&force, torque.as_deref(), dt_coupling, |s| {
            s.iter().map(ExactSum::value).collect()
        });
        Ok(CouplingReport {
            substeps,
            contacts: self.contact_stats().total(),
            impulse,
            angular_impulse,
            wall_impulse: to_na(wall_impulse),
        })
    }
}

impl NewParticle {
    pub(crate) fn init(&self) -> ParticleInit {
        ParticleInit {
            position: to_glam(&self.position),
            velocity: to_glam(&self.velocity),
            angular_velocity: to_glam(&self.angular_velocity),
            radius: self.radius,
            material: self.material,
            tag: self.tag,
        }
    }
}

/// The state of the particles in slots `order` of `p`.
pub(crate) fn state_of(p: &Particles, order: &[usize]) -> ParticleState {
    let pick = |v: &[Vec3]| order.iter().map(|&i| to_na(v[i])).collect();
    ParticleState {
        ids: order.iter().map(|&i| p.id[i]).collect(),
        positions: pick(&p.position),
        velocities: pick(&p.velocity),
        angular_velocities: pick(&p.angular_velocity),
        radii: order.iter().map(|&i| p.radius[i]).collect(),
        volumes: order.iter().map(|&i| sphere_volume(p.radius[i])).collect(),
        masses: order.iter().map(|&i| p.mass[i]).collect(),
    }
}

/// The DEM steps in one coupling step, refused unless `dt_coupling` is a whole multiple of
/// `dt` (to a relative 1e-9).
pub(crate) fn substeps(dt: f64, dt_coupling: f64) -> Result<u64, CouplingError> {
    let ratio = dt_coupling / dt;
    let substeps = ratio.round();
    if !(substeps >= 1.0 && (ratio - substeps).abs() <= 1e-9 * substeps) {
        return Err(CouplingError::NotAMultiple { dt_coupling, dt });
    }
    Ok(substeps as u64)
}

/// `loads` for the particles `ids` (ascending), checked: one finite value per particle, and
/// torques only where the scene integrates rotation (`rotation`).
pub(crate) fn checked_loads(
    ids: &[u64],
    loads: &ExternalLoads,
    rotation: bool,
) -> Result<(Vec<Vec3>, Option<Vec<Vec3>>), CouplingError> {
    let n = ids.len();
    let check = |what: &'static str, v: &[Vector3<f64>]| {
        if v.len() != n {
            return Err(CouplingError::WrongLength {
                what,
                expected: n,
                got: v.len(),
            });
        }
        match v.iter().position(|x| !x.iter().all(|c| c.is_finite())) {
            Some(k) => Err(CouplingError::NonFinite { what, id: ids[k] }),
            None => Ok(()),
        }
    };
    check("force", &loads.force)?;
    if let Some(t) = &loads.torque {
        check("torque", t)?;
        if !rotation && t.iter().any(|x| *x != Vector3::zeros()) {
            return Err(CouplingError::TorquesIgnored);
        }
    }
    let force = loads.force.iter().map(to_glam).collect();
    let torque = loads
        .torque
        .as_ref()
        .map(|t| t.iter().map(to_glam).collect());
    Ok((force, torque))
}

/// The impulse and angular impulse of loads held for `dt_coupling`: each component's sum
/// rounded once (exact sums, [`ExactSum`]), so that it depends neither on the order of the
/// terms nor on how ranks share them; `finish` turns the six sums into values (on several
/// ranks, by summing them over the ranks).
pub(crate) fn impulses(
    force: &[Vec3],
    torque: Option<&[Vec3]>,
    dt_coupling: f64,
    finish: impl FnOnce(&[ExactSum]) -> Vec<f64>,
) -> [Vector3<f64>; 2] {
    let mut sums: Vec<ExactSum> = (0..6).map(|_| ExactSum::new()).collect();
    for (k, v) in [Some(force), torque].into_iter().enumerate() {
        for x in v.unwrap_or_default() {
            for (c, s) in sums[3 * k..3 * k + 3].iter_mut().enumerate() {
                s.add(x[c]);
            }
        }
    }
    let v = finish(&sums);
    let at = |k: usize| Vector3::new(v[k], v[k + 1], v[k + 2]) * dt_coupling;
    [at(0), at(3)]
}
