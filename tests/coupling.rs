//! The coupling interface against a known answer: a sphere settling in a quiescent viscous
//! fluid under Stokes drag and buoyancy, the fluid side computing the loads once per coupling
//! step (50 DEM steps) and tumble holding them constant.

use nalgebra::Vector3;
use tumble::api::coupling::{Coupled, CouplingError, ExternalLoads};

mod common;

const G: f64 = 9.81;

/// One glass sphere of diameter `d` in free space, symplectic Euler at dt = 1e-6 s.
fn one_sphere(d: f64, rho: f64) -> tumble::api::Simulation {
    sphere_with(d, rho, "symplectic_euler")
}

fn sphere_with(d: f64, rho: f64, integrator: &str) -> tumble::api::Simulation {
    let text = format!(
        "[simulation]\ndt = 1e-6\nduration = 1.0\nintegrator = \"{integrator}\"\ngravity = [0, -{G}, 0]\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n{}{}\
         [[particles]]\nmaterial = \"glass\"\nradius = {}\npositions = [[0, 0, 0]]\n",
        common::material("glass", 5e8, 0.25, rho),
        common::pair("glass", "glass", 0.0, 0.9),
        0.5 * d
    );
    common::scene(&text).simulation().unwrap()
}

#[test]
fn stokes_terminal_velocity() {
    // Stokes: v_t = (rho_p - rho_f) g d^2 / (18 mu). With d = 1 mm, rho_p = 2500, rho_f = 1000,
    // mu = 1 Pa s: v_t = 8.175e-4 m/s, Reynolds number 8e-4 (Stokes holds), relaxation time
    // tau = rho_p d^2 / (18 mu) = 1.39e-4 s. The coupling step is 50 DEM steps, 5e-5 s < tau:
    // the explicit coupling converges by the factor (1 - dt_c/tau) = 0.64 per step, so after
    // 40 tau the velocity is v_t to 1e-9 (the steady state of the coupled scheme is exactly
    // v_t: the drag at v_t cancels weight minus buoyancy). The issue asks for 0.5%.
    let (d, rho_p, rho_f, mu) = (1e-3, 2500.0, 1000.0, 1.0);
    let mut sim = one_sphere(d, rho_p);
    let v_t = (rho_p - rho_f) * G * d * d / (18.0 * mu);
    let tau = rho_p * d * d / (18.0 * mu);
    let dt_c = 50.0 * sim.dem_dt();
    let mut impulse = Vector3::zeros();
    let steps = (40.0 * tau / dt_c).ceil() as usize;
    for _ in 0..steps {
        let s = sim.particle_state();
        let drag = -3.0 * std::f64::consts::PI * mu * d * s.velocities[0];
        let buoyancy = Vector3::new(0.0, rho_f * s.volumes[0] * G, 0.0);
        let r = sim
            .step_with_external_forces(&ExternalLoads::forces(vec![drag + buoyancy]), dt_c)
            .unwrap();
        assert_eq!(r.substeps, 50);
        impulse += r.impulse;
    }
    let s = sim.particle_state();
    let v = -s.velocities[0].y;
    assert!(
        (v - v_t).abs() < 5e-3 * v_t,
        "settling at {v} m/s, Stokes {v_t} m/s"
    );
    // Momentum: m v = impulse of the fluid + impulse of gravity (no walls here). With symplectic
    // Euler each step's kick uses that step's loads, so the balance is exact to round-off.
    let t = steps as f64 * dt_c;
    let momentum = s.masses[0] * s.velocities[0];
    let expected = impulse + Vector3::new(0.0, -s.masses[0] * G * t, 0.0);
    assert!(
        (momentum - expected).norm() < 1e-12 * s.masses[0] * G * t,
        "momentum {momentum:?} against the impulses {expected:?}"
    );
}

#[test]
fn velocity_verlet_owes_half_a_step_of_the_load_change() {
    // Kick-drift-kick: the first half kick of a coupling step uses the previous step's last
    // force evaluation (its loads), and the very first step of a run evaluates its force with
    // the first loads. Summed over the run, the particle has received sum F_k dt_c minus
    // (F_last - F_first) dt / 2: exactly, since every load is constant within its step.
    let (d, rho_p, rho_f, mu) = (1e-3, 2500.0, 1000.0, 1.0);
    let mut sim = sphere_with(d, rho_p, "velocity_verlet");
    let dt = sim.dem_dt();
    let dt_c = 50.0 * dt;
    let (mut impulse, mut first, mut last) = (Vector3::zeros(), None, Vector3::zeros());
    let steps = 120;
    for _ in 0..steps {
        let s = sim.particle_state();
        last = -3.0 * std::f64::consts::PI * mu * d * s.velocities[0]
            + Vector3::new(0.0, rho_f * s.volumes[0] * G, 0.0);
        first.get_or_insert(last);
        impulse += sim
            .step_with_external_forces(&ExternalLoads::forces(vec![last]), dt_c)
            .unwrap()
            .impulse;
    }
    let s = sim.particle_state();
    let t = steps as f64 * dt_c;
    let scale = s.masses[0] * G * t;
    let received = s.masses[0] * s.velocities[0] + Vector3::new(0.0, s.masses[0] * G * t, 0.0);
    let owed = (last - first.unwrap()) * (0.5 * dt);
    assert!(
        (received - (impulse - owed)).norm() < 1e-12 * scale,
        "received {received:?}, reported {impulse:?}, owed {owed:?}"
    );
    // And the owed part is not negligible here: the check above could tell it from zero.
    assert!(owed.norm() > 1e3 * 1e-12 * scale);
}

#[test]
fn bad_coupling_steps_are_refused() {
    let mut sim = one_sphere(1e-3, 2500.0);
    let loads = ExternalLoads::forces(vec![Vector3::zeros()]);
    assert!(matches!(
        sim.step_with_external_forces(&loads, 2.5e-6),
        Err(CouplingError::NotAMultiple { .. })
    ));
    let two = ExternalLoads::forces(vec![Vector3::zeros(); 2]);
    assert!(matches!(
        sim.step_with_external_forces(&two, 1e-5),
        Err(CouplingError::WrongLength { got: 2, .. })
    ));
    let nan = ExternalLoads::forces(vec![Vector3::new(f64::NAN, 0.0, 0.0)]);
    assert!(matches!(
        sim.step_with_external_forces(&nan, 1e-5),
        Err(CouplingError::NonFinite { .. })
    ));
    // A lone sphere meets nothing, so its scene integrates no rotation: a torque would be lost.
    assert!(!sim.rotation_enabled());
    let spin = ExternalLoads {
        force: vec![Vector3::zeros()],
        torque: Some(vec![Vector3::new(0.0, 0.0, 1e-9)]),
    };
    assert!(matches!(
        sim.step_with_external_forces(&spin, 1e-5),
        Err(CouplingError::TorquesIgnored)
    ));
    // Nothing moved.
    assert_eq!(sim.steps(), 0);
}

#[test]
fn loads_follow_their_ids_when_the_storage_is_reordered() {
    // 64 spheres far apart in free space, each with its own load; one simulation reorders its
    // storage by cell every 7 steps, inside the coupling steps. Without contacts every
    // particle's motion is exact arithmetic on its own load, so both must agree bit for bit
    // by id: a load applied to the wrong particle would show at once.
    let mut positions = String::new();
    for k in 0..64 {
        // A 4 x 4 x 4 lattice in scrambled order (37 is coprime to 64): far from cell order.
        let s = (k * 37) % 64;
        let (i, j, l) = (s % 4, (s / 4) % 4, s / 16);
        positions += &format!(
            "[{}, {}, {}], ",
            0.01 * i as f64,
            0.01 * j as f64,
            0.01 * l as f64
        );
    }
    let text = format!(
        "[simulation]\ndt = 1e-6\nduration = 1.0\nintegrator = \"symplectic_euler\"\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n{}{}\
         [[particles]]\nmaterial = \"glass\"\nradius = 0.001\npositions = [{positions}]\n",
        common::material("glass", 5e8, 0.25, 2500.0),
        common::pair("glass", "glass", 0.3, 0.9),
    );
    let scene = common::scene(&text);
    let mut reordering = scene.clone();
    reordering.neighbor.sort_interval = Some(7);
    let (mut a, mut b) = (
        scene.simulation().unwrap(),
        reordering.simulation().unwrap(),
    );
    for step in 0..5 {
        let loads = ExternalLoads {
            force: (0..64)
                .map(|k| Vector3::new(k as f64 * 1e-5, -(step as f64) * 1e-6, 1e-6))
                .collect(),
            torque: Some(
                (0..64)
                    .map(|k| Vector3::new(0.0, 0.0, k as f64 * 1e-9))
                    .collect(),
            ),
        };
        a.step_with_external_forces(&loads, 50e-6).unwrap();
        b.step_with_external_forces(&loads, 50e-6).unwrap();
    }
    let moved = b
        .particles()
        .id
        .iter()
        .enumerate()
        .any(|(k, &id)| id != k as u64);
    assert!(moved, "the storage must have been reordered");
    assert_eq!(a.particle_state(), b.particle_state());
}

#[test]
fn particles_added_and_removed_between_coupling_steps_keep_the_ids() {
    use tumble::api::coupling::NewParticle;
    let mut sim = one_sphere(1e-3, 2500.0);
    let dt_c = 50.0 * sim.dem_dt();
    let at = |x: f64| NewParticle {
        position: Vector3::new(x, 0.0, 0.0),
        velocity: Vector3::zeros(),
        angular_velocity: Vector3::zeros(),
        radius: 5e-4,
        material: 0,
        tag: 3,
    };
    let zero = |n| ExternalLoads::forces(vec![Vector3::zeros(); n]);
    sim.step_with_external_forces(&zero(1), dt_c).unwrap();
    let ids = Coupled::add_particles(&mut sim, &[at(0.01), at(0.02)]).unwrap();
    assert_eq!(ids, vec![1, 2]);
    // The loads now need three entries, in id order: a force on id 2 only moves id 2.
    let mut loads = zero(3);
    loads.force[2] = Vector3::new(1e-6, 0.0, 0.0);
    sim.step_with_external_forces(&loads, dt_c).unwrap();
    let s = sim.particle_state();
    assert_eq!(s.ids, vec![0, 1, 2]);
    assert!(s.velocities[2].x > 0.0 && s.velocities[0].x == 0.0 && s.velocities[1].x == 0.0);
    Coupled::remove_particles(&mut sim, &[1]).unwrap();
    assert_eq!(sim.particle_state().ids, vec![0, 2]);
    assert!(matches!(
        sim.step_with_external_forces(&zero(3), dt_c),
        Err(CouplingError::WrongLength { expected: 2, .. })
    ));
    sim.step_with_external_forces(&zero(2), dt_c).unwrap();
}
