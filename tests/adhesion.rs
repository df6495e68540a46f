//! Adhesion against statics: a bead held on a floor by simplified JKR cohesion settles where
//! the Hertz force balances its weight and the cohesive force, and friction then bounds the
//! tangential force by the whole load, weight plus cohesion.

mod common;
use common::*;

const R: f64 = 0.01;
const G: f64 = 9.81;
const RHO: f64 = 2500.0;
const E_MOD: f64 = 1.0e8;
const NU: f64 = 0.25;
const K_C: f64 = 1.0e6;

fn k_h() -> f64 {
    4.0 / 3.0 * E_MOD / (1.0 - NU * NU) * R.sqrt()
}

/// The cohesive force on a bead at overlap `dn` with a plane: `k_c pi (R^2 - (R - dn)^2)`.
fn cohesion(dn: f64) -> f64 {
    K_C * std::f64::consts::PI * (R * R - (R - dn) * (R - dn))
}

/// The overlap at which `k_H dn^1.5 = load + cohesion(dn)`, by bisection (the force balance is
/// monotonic in `dn` above the root).
fn equilibrium(load: f64) -> f64 {
    let (mut lo, mut hi) = (1e-12, 1e-3);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if k_h() * mid * mid.sqrt() < load + cohesion(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A bead touching the floor at overlap `dn0`, moving at `vx`, with cohesion.
fn bead(gravity: f64, dn0: f64, vx: f64) -> String {
    format!(
        "[simulation]\ndt = 2e-6\nduration = 1\ngravity = [0, -{gravity}, 0]\nallow_initial_overlap = true\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\nadhesion = \"sjkr\"\n\n{}{}\
         [[pair]]\nmaterials = [\"b\", \"rigid\"]\nfriction = 0.3\nrestitution = 0.5\ncohesion_energy_density = {K_C}\n\n\
         [[wall]]\nname = \"floor\"\nkind = \"plane\"\nmaterial = \"rigid\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n\
         [[particles]]\nmaterial = \"b\"\nradius = {R}\npositions = [[0, {}, 0]]\nvelocities = [[{vx}, 0, 0]]\n",
        material("b", E_MOD, NU, RHO),
        rigid("rigid", 0.3),
        R - dn0
    )
}

#[test]
fn a_bead_held_by_cohesion_settles_where_hertz_balances_weight_and_cohesion() {
    // With and without gravity. Started at a tenth of the equilibrium overlap, the bead is
    // pulled in, oscillates (period about 3 ms) and is damped by the Tsuji dashpot (e = 0.5)
    // for 0.2 s, some 60 periods: what is left of the oscillation is far below round-off,
    // so the overlap is the balance's to 1e-9.
    let m = tumble::api::material::sphere_mass(RHO, R);
    for gravity in [0.0, G] {
        let expected = equilibrium(m * gravity);
        let mut sim = scene(&bead(gravity, 0.1 * expected, 0.0))
            .simulation()
            .unwrap();
        for _ in 0..100_000 {
            sim.step();
        }
        let dn = R - sim.particles().position[0].y;
        assert!(
            (dn / expected - 1.0).abs() < 1e-9,
            "g = {gravity}: overlap {dn}, balance {expected}"
        );
        // Cohesion holds the bead with more than its weight here, so ignoring it would fail.
        assert!(cohesion(expected) > m * G, "{} N", cohesion(expected));
    }
}

#[test]
fn friction_is_bounded_by_the_whole_load_weight_and_cohesion() {
    // A bead sliding without spin at its equilibrium overlap: the floor presses it with
    // N = m g + F_coh (the repulsive Hertz force), so sliding friction decelerates it at
    // mu N / m until it rolls (docs/physics.md: the Coulomb limit takes the compressive force
    // of the normal law, cohesion not subtracted). Slope over 0.1-1 ms of the 3.3 ms of
    // sliding (2 v0 / (7 mu N/m)), after the tangential spring has taken up mu N (7 us); the
    // normal contact stays at equilibrium while it slides and every step has F_t = mu N: the
    // slope is mu N/m to round-off (measured 8e-14), tolerance 1e-9.
    let m = tumble::api::material::sphere_mass(RHO, R);
    let dn = equilibrium(m * G);
    let load = k_h() * dn * dn.sqrt();
    let mut sim = scene(&bead(G, dn, 0.5)).simulation().unwrap();
    let (mut first, mut last) = (None, (0.0, 0.0));
    for step in 1..=500 {
        sim.step();
        if step >= 50 {
            let sample = (sim.time(), sim.particles().velocity[0].x);
            first.get_or_insert(sample);
            last = sample;
        }
    }
    let (t0, v0) = first.unwrap_or_default();
    let a = -(last.1 - v0) / (last.0 - t0);
    let expected = 0.3 * load / m;
    assert!(
        (a / expected - 1.0).abs() < 1e-9,
        "deceleration {a}, mu N/m = {expected} (mu g = {})",
        0.3 * G
    );
}
