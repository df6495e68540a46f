//! Blow-up detection (issue 8): a run that creates energy, or whose state becomes non-finite,
//! stops with a message naming the step, the likely cause and the fix.

mod common;
use common::*;
use tumble::api::RunError;

/// A glass bead dropped 2 cm onto a floor, bouncing for 0.6 s, nothing moving but the bead.
fn bouncing(integrator: &str) -> tumble::api::Scene {
    let sim =
        format!("dt = 2e-5\nduration = 0.6\nintegrator = \"{integrator}\"\noutput_every = 50");
    bead_on_floor(&sim, 5e7, 0.9, 0.025)
}

#[test]
fn energy_created_without_work_input_stops_the_run() {
    // Forward Euler gains energy in every contact (its rebound speed exceeds the restitution
    // the damping was calibrated for: SPEC's integrator section); at this accepted time step
    // the bead bounces higher each time. Velocity Verlet at the same step loses energy.
    let out = fresh_path("blowup");
    let e = tumble::api::run(&bouncing("forward_euler"), &out, 1, |_| {}).unwrap_err();
    match &e {
        RunError::EnergyGrowth { percent, step, .. } => {
            assert!(*percent > 10.0 && *step > 0, "{e}")
        }
        other => panic!("expected the energy watch, got: {other}"),
    }
    let text = e.to_string();
    assert!(
        text.contains("Fix:") && text.contains("velocity_verlet"),
        "{text}"
    );
    // The last state is kept for diagnosis.
    assert!(out.join("final.csv").exists());
    tumble::api::run(&bouncing("velocity_verlet"), &out, 1, |_| {}).unwrap();
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn an_excessive_overlap_names_the_contact() {
    // A very soft bead thrown at 3 m/s onto the floor: Hertz gives a peak overlap of about
    // (15 m v^2 / (16 E* sqrt R))^(2/5) = 1.8 radii here (E* = E / (1 - nu^2) against a rigid
    // floor), far beyond the limit.
    let sim = "dt = 2e-5\nduration = 0.05\nintegrator = \"velocity_verlet\"\noutput_every = 10\nimpact_velocity = 3.0";
    let mut s = bead_on_floor(sim, 2e4, 0.9, 0.006);
    s.particles[0].velocity = tumble::Vec3::new(0.0, -3.0, 0.0);
    let out = fresh_path("overlap");
    let e = tumble::api::run(&s, &out, 1, |_| {}).unwrap_err();
    assert!(matches!(e, RunError::Overlap { .. }), "{e}");
    let text = e.to_string();
    assert!(text.contains("between particle 0 and wall floor"), "{text}");
    let _ = std::fs::remove_dir_all(&out);
}

/// Two beads at rest that start overlapping by a tenth of their radius, which the case allows,
/// in a closed scene with nothing moving (issue 39's notes): the elastic energy of the
/// starting overlap is released as motion. The energy watch counts it instead of stopping the
/// run with a diagnosis of the time step; energy conservation bounds what is released by the
/// Hertz energy stored at the start, `U = (8/15) E* sqrt(R*) dn^(5/2)`.
#[test]
fn a_starting_overlap_the_case_allows_is_not_blamed_on_the_time_step() {
    let (e_mod, nu, rho, r) = (1e7, 0.3, 2500.0, 0.005);
    let dn = 0.1 * r;
    let text = two_sphere_case_gap(
        "ttin",
        "velocity_verlet",
        "exact",
        true,
        (e_mod, nu, rho),
        r,
        0.0,
        0.9,
        0.3,
        1e-6,
        "",
        -dn,
    )
    .replace(
        "gravity = [0, 0, 0]\n",
        "gravity = [0, 0, 0]\nallow_initial_overlap = true\nduration = 0.002\noutput_every = 100\n",
    )
    .replace("duration = 1.0\n", "")
    .replace("impact_velocity = 0\n", "impact_velocity = 0.1\n");
    let out = fresh_path("starting-overlap");
    let summary = tumble::api::run(&scene(&text), &out, 1, |_| {});
    assert!(summary.is_ok(), "{}", summary.unwrap_err());
    let _ = std::fs::remove_dir_all(&out);
    // What the overlap released, against what it stored.
    let e_star = e_mod / (2.0 * (1.0 - nu * nu));
    let stored = 8.0 / 15.0 * e_star * (0.5 * r).sqrt() * dn.powf(2.5);
    let sim = run(&text, 2000, |_| {});
    let kinetic = sim.particles().kinetic_energy();
    // Velocity Verlet's energy error over the release is far below 1e-3 of it at a step of
    // a few thousandths of the contact time; the damping only takes energy away.
    assert!(
        kinetic < stored * (1.0 + 1e-3),
        "{kinetic:e} J released of {stored:e} J stored"
    );
    assert!(
        kinetic > 0.1 * stored,
        "{kinetic:e} J released of {stored:e} J stored"
    );
}
