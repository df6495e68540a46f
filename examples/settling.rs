//! A coupled simulation with known answers: a toy fluid solver on the other side of
//! [`tumble::api::coupling::Coupled`] drives tumble.
//!
//! The fluid is quiescent and viscous; it gives each particle a drag force (Stokes, or
//! Schiller-Naumann's correction for finite Reynolds numbers) and buoyancy, computed once per
//! coupling step from the particle state and held constant over the DEM sub-steps. Two cases:
//!
//! - one sphere settling from rest reaches the terminal velocity of its drag law (the root of
//!   weight minus buoyancy = drag) for coupling steps of 10 and 100 DEM steps;
//! - a bed of 120 beads poured into a box settles; its contacts and height do not depend on
//!   the coupling step, and the momentum the fluid gave the particles, plus gravity's and the
//!   walls', equals the particles' momentum change.
//!
//! ```sh
//! cargo run --release --example settling
//! ```
//!
//! `tests/settling.rs` runs the same functions and checks the answers.

use nalgebra::Vector3;
use tumble::api::Simulation;
use tumble::api::coupling::grid::Grid;
use tumble::api::coupling::{Coupled, ExternalLoads, ParticleState};

/// The toy fluid module: what a CFD code would compute, reduced to a quiescent fluid.
pub mod fluid {
    use super::*;

    /// Drag law of a sphere in a quiescent fluid.
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub enum Drag {
        /// `F = 3 pi mu d v`, creeping flow (`Re << 1`).
        Stokes,
        /// `F = 3 pi mu d v (1 + 0.15 Re^0.687)`, `Re = rho_f |v| d / mu` (Schiller and
        /// Naumann 1933; `Re < 1000`).
        SchillerNaumann,
    }

    /// A fluid at rest: density, dynamic viscosity and the drag law.
    #[derive(Clone, Copy, Debug)]
    pub struct QuiescentFluid {
        pub density: f64,
        pub viscosity: f64,
        pub drag: Drag,
        pub gravity: Vector3<f64>,
    }

    impl QuiescentFluid {
        /// Drag magnitude on a sphere of diameter `d` moving at speed `v`.
        pub fn drag_force(&self, d: f64, v: f64) -> f64 {
            let stokes = 3.0 * std::f64::consts::PI * self.viscosity * d * v;
            match self.drag {
                Drag::Stokes => stokes,
                Drag::SchillerNaumann => {
                    let re = self.density * v * d / self.viscosity;
                    stokes * (1.0 + 0.15 * re.powf(0.687))
                }
            }
        }

        /// Drag plus buoyancy on every particle, in the state's (id) order.
        pub fn loads(&self, state: &ParticleState) -> ExternalLoads {
            let force = state
                .velocities
                .iter()
                .zip(&state.radii)
                .zip(&state.volumes)
                .map(|((v, &r), &volume)| {
                    let speed = v.norm();
                    let drag = if speed > 0.0 {
                        -v * (self.drag_force(2.0 * r, speed) / speed)
                    } else {
                        Vector3::zeros()
                    };
                    drag - self.density * volume * self.gravity
                })
                .collect();
            ExternalLoads::forces(force)
        }

        /// Terminal speed of a sphere (diameter `d`, density `rho_p`): the root of
        /// `drag(v) = (rho_p - rho_f) V g`, found by bisection (the drag grows with `v`).
        pub fn terminal_velocity(&self, d: f64, rho_p: f64) -> f64 {
            let volume = std::f64::consts::PI * d.powi(3) / 6.0;
            let net = (rho_p - self.density) * volume * self.gravity.norm();
            // Stokes' speed bounds it: every law here drags at least as much.
            let (mut lo, mut hi) = (0.0, net / (3.0 * std::f64::consts::PI * self.viscosity * d));
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if self.drag_force(d, mid) < net {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        }

        /// Particle Reynolds number at speed `v`.
        pub fn reynolds(&self, d: f64, v: f64) -> f64 {
            self.density * v * d / self.viscosity
        }
    }
}

use fluid::{Drag, QuiescentFluid};

/// Glass beads of 2 mm in a fluid of ten times water's viscosity: Stokes' terminal speed is
/// 0.33 m/s (`Re` = 65, where Schiller-Naumann drags 3.6 times harder); the particle
/// relaxation time is about 0.02 s, far longer than any coupling step used here (1e-3 s), so
/// explicit coupling is stable and accurate.
pub const DIAMETER: f64 = 2e-3;
pub const DENSITY: f64 = 2500.0;
pub const DEM_DT: f64 = 1e-5;

pub fn water_times_ten(drag: Drag) -> QuiescentFluid {
    QuiescentFluid {
        density: 1000.0,
        viscosity: 1e-2,
        drag,
        gravity: Vector3::new(0.0, -9.81, 0.0),
    }
}

/// The case-file text of the beads, the walls (a box of `half_width` each side of the y axis,
/// floor at y = 0, or none) and the particles.
fn case(walls: Option<f64>, particles: &str) -> String {
    let mut text = format!(
        "[simulation]\ndt = {DEM_DT}\nduration = 10.0\nintegrator = \"symplectic_euler\"\n\
         gravity = [0, -9.81, 0]\nseed = 1\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n\
         [[material]]\nname = \"glass\"\nyoungs_modulus = 5e6\npoisson = 0.25\ndensity = {DENSITY}\n\n\
         [[material]]\nname = \"wall\"\nrigid = true\npoisson = 0.3\n\n\
         [[pair]]\nmaterials = [\"glass\", \"glass\"]\nfriction = 0.5\nrestitution = 0.5\n\n\
         [[pair]]\nmaterials = [\"glass\", \"wall\"]\nfriction = 0.5\nrestitution = 0.5\n\n"
    );
    if let Some(h) = walls {
        for (name, point, normal) in [
            ("floor", [0.0, 0.0, 0.0], [0, 1, 0]),
            ("left", [-h, 0.0, 0.0], [1, 0, 0]),
            ("right", [h, 0.0, 0.0], [-1, 0, 0]),
            ("back", [0.0, 0.0, -h], [0, 0, 1]),
            ("front", [0.0, 0.0, h], [0, 0, -1]),
        ] {
            text += &format!(
                "[[wall]]\nname = \"{name}\"\nkind = \"plane\"\nmaterial = \"wall\"\n\
                 point = {point:?}\nnormal = {normal:?}\n\n"
            );
        }
    }
    text + particles
}

fn simulation(text: &str) -> Simulation {
    let scene = tumble::api::load_str(text, "examples/settling.toml".as_ref())
        .unwrap_or_else(|e| panic!("{e}"));
    scene.simulation().unwrap_or_else(|e| panic!("{e}"))
}

/// One coupling step of the toy solver: read the state, compute the loads, step.
fn couple(
    sim: &mut Simulation,
    fluid: &QuiescentFluid,
    substeps: u64,
) -> tumble::api::coupling::CouplingReport {
    let loads = fluid.loads(&sim.particle_state());
    sim.step_with_external_forces(&loads, substeps as f64 * sim.dem_dt())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// What the single sphere did.
#[derive(Clone, Copy, Debug)]
pub struct Terminal {
    /// Settling speed at the end, m/s.
    pub speed: f64,
    /// The drag law's terminal speed, m/s.
    pub theory: f64,
    pub reynolds: f64,
    /// Relaxation time `m v_t / (net weight)`, s.
    pub tau: f64,
    /// Time of the coupling step closest to `tau`, and the settling speed then, m/s.
    pub early: (f64, f64),
}

/// A sphere released from rest, coupled every `substeps` DEM steps for 30 relaxation times.
pub fn single_sphere(drag: Drag, substeps: u64) -> Terminal {
    let fluid = water_times_ten(drag);
    let particles = format!(
        "[[particles]]\nmaterial = \"glass\"\nradius = {}\npositions = [[0, 0, 0]]\n",
        0.5 * DIAMETER
    );
    let mut sim = simulation(&case(None, &particles));
    let theory = fluid.terminal_velocity(DIAMETER, DENSITY);
    // Relaxation time at the terminal speed: m v_t / (net weight).
    let net = (DENSITY - fluid.density) * 9.81;
    let tau = DENSITY * theory / net;
    let dt_c = substeps as f64 * DEM_DT;
    let steps = (30.0 * tau / dt_c).ceil() as usize;
    let early_step = (tau / dt_c).round() as usize;
    let mut early = (0.0, 0.0);
    for k in 1..=steps {
        couple(&mut sim, &fluid, substeps);
        if k == early_step {
            early = (sim.time(), -sim.particle_state().velocities[0].y);
        }
    }
    let speed = -sim.particle_state().velocities[0].y;
    Terminal {
        speed,
        theory,
        reynolds: fluid.reynolds(DIAMETER, theory),
        tau,
        early,
    }
}

/// What the settled bed looks like.
#[derive(Clone, Debug)]
pub struct Bed {
    pub particles: usize,
    /// Contacts per particle (particle-particle and particle-wall), averaged over the coupling
    /// steps of the last 0.1 s.
    pub contacts_per_particle: f64,
    /// Mean height of the bead centres at the end, m.
    pub mean_height: f64,
    /// Solid fraction of horizontal layers one diameter thick, from the floor up.
    pub layers: Vec<f64>,
    /// Momentum the particles gained, and what the fluid, the walls and gravity gave them, N s.
    pub momentum_change: Vector3<f64>,
    pub fluid_impulse: Vector3<f64>,
    pub wall_impulse: Vector3<f64>,
    pub gravity_impulse: Vector3<f64>,
}

/// Half the width of the bed's box: 12 mm square.
pub const BOX_HALF_WIDTH: f64 = 6e-3;

/// 120 beads poured from a random fill (`seed`) into the box and left to settle for 0.6 s
/// in the fluid (Schiller-Naumann drag), coupled every `substeps` DEM steps.
pub fn settling_bed(substeps: u64, seed: u64) -> Bed {
    let fluid = water_times_ten(Drag::SchillerNaumann);
    let h = BOX_HALF_WIDTH;
    let particles = format!(
        "[[particles]]\nmaterial = \"glass\"\ncount = 120\nradius = {}\n\
         region = {{ kind = \"box\", min = [{lo}, 0.0, {lo}], max = [{h}, 0.04, {h}] }}\n",
        0.5 * DIAMETER,
        lo = -h
    );
    let text = case(Some(h), &particles).replace("seed = 1", &format!("seed = {seed}"));
    let mut sim = simulation(&text);
    let start = sim.particles().momentum();
    let mass = sim.particles().total_mass();
    let dt_c = substeps as f64 * DEM_DT;
    let steps = (0.6 / dt_c).round() as usize;
    let window = (0.1 / dt_c).round() as usize;
    let (mut fluid_impulse, mut wall_impulse) = (Vector3::zeros(), Vector3::zeros());
    let (mut contacts, mut samples) = (0.0, 0.0);
    for k in 0..steps {
        let report = couple(&mut sim, &fluid, substeps);
        fluid_impulse += report.impulse;
        wall_impulse += report.wall_impulse;
        if k >= steps - window {
            contacts += report.contacts as f64;
            samples += 1.0;
        }
    }
    let n = sim.particles().len();
    let state = sim.particle_state();
    let layers = Grid {
        origin: Vector3::new(-h, 0.0, -h),
        cell: Vector3::new(2.0 * h, DIAMETER, 2.0 * h),
        dims: [1, 6, 1],
    }
    .deposit(&state)
    .solid_fraction;
    let t = steps as f64 * dt_c;
    Bed {
        particles: n,
        contacts_per_particle: contacts / samples / n as f64,
        mean_height: state.positions.iter().map(|x| x.y).sum::<f64>() / n as f64,
        layers,
        momentum_change: Vector3::from(sim.particles().momentum() - start),
        fluid_impulse,
        wall_impulse,
        gravity_impulse: Vector3::new(0.0, -9.81 * mass * t, 0.0),
    }
}

#[allow(dead_code)]
fn main() {
    for drag in [Drag::Stokes, Drag::SchillerNaumann] {
        for substeps in [10, 100] {
            let t = single_sphere(drag, substeps);
            println!(
                "{drag:?}, coupling every {substeps} DEM steps: {:.6} m/s, theory {:.6} m/s \
                 (Re {:.1}), error {:+.2e}",
                t.speed,
                t.theory,
                t.reynolds,
                t.speed / t.theory - 1.0
            );
        }
    }
    for substeps in [10, 100] {
        let bed = settling_bed(substeps, 1);
        let balance = bed.fluid_impulse + bed.wall_impulse + bed.gravity_impulse;
        println!(
            "bed, coupling every {substeps} DEM steps: {:.2} contacts per particle, mean height \
             {:.3} mm, layer solid fractions {:.3?}; momentum change {:.3e} N s, fluid + walls + \
             gravity {:.3e} N s",
            bed.contacts_per_particle,
            1e3 * bed.mean_height,
            bed.layers,
            bed.momentum_change.y,
            balance.y
        );
    }
}
