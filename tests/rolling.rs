//! Rolling resistance against rigid-body theory: a sphere rolling on a plane decelerates at
//! `5/7 mu_r g`, and a sphere spinning in place on a frictionless plane spins down at
//! `mu_r R m g / I = 5/2 mu_r g / R`.

mod common;
use common::*;

const R: f64 = 0.01;
const G: f64 = 9.81;
const MU_R: f64 = 0.05;

const RHO: f64 = 2500.0;

fn mass() -> f64 {
    tumble::api::material::sphere_mass(RHO, R)
}

/// The Hertz overlap of the bead's weight on the floor.
fn static_overlap() -> f64 {
    let (e_mod, nu) = (1.0e8, 0.25);
    let k_h = 4.0 / 3.0 * e_mod / (1.0 - nu * nu) * R.sqrt();
    (mass() * G / k_h).powf(2.0 / 3.0)
}

/// A bead of radius `R` resting on a rigid floor (at the Hertz overlap of its weight), moving
/// at `v` with spin `w`, under gravity; `rolling` names the rolling law and `extra` its other
/// [[pair]] keys.
fn bead(rolling: &str, extra: &str, friction: f64, v: [f64; 3], w: [f64; 3]) -> String {
    let (rho, e_mod, nu) = (RHO, 1.0e8, 0.25);
    let static_overlap = static_overlap();
    format!(
        "[simulation]\ndt = 2e-6\nduration = 1\ngravity = [0, -{G}, 0]\nallow_initial_overlap = true\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\nrolling = \"{rolling}\"\n\n{}{}\
         [[pair]]\nmaterials = [\"b\", \"rigid\"]\nfriction = {friction}\nrestitution = 0.5\ntangential_damping = 1.0\nrolling_friction = {MU_R}\n{extra}\n\n\
         [[wall]]\nname = \"floor\"\nkind = \"plane\"\nmaterial = \"rigid\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n\
         [[particles]]\nmaterial = \"b\"\nradius = {R}\npositions = [[0, {}, 0]]\nvelocities = [{v:?}]\nangular_velocities = [{w:?}]\n",
        material("b", e_mod, nu, rho),
        rigid("rigid", 0.3),
        R - static_overlap
    )
}

/// The least-squares slope of `(t, y)`.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (st, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), &(t, y)| (a + t, b + y));
    let (tm, ym) = (st / n, sy / n);
    let (num, den) = points.iter().fold((0.0, 0.0), |(a, b), &(t, y)| {
        (a + (t - tm) * (y - ym), b + (t - tm) * (t - tm))
    });
    num / den
}

/// Rolling at 0.5 m/s without slip: the rolling torque `M = mu_r R m g` (fully mobilised for
/// the spring laws) decelerates the sphere, friction keeping it rolling. With the contact
/// point at `a = R - dn` below the centre (SPEC section 2, wall branch length; `dn` the static
/// overlap, 3.7e-4 R), rolling means `v = -a w`, and `m dv/dt = F`, `I dw/dt = a F + M` give
/// `dv/dt = -M / (a m + I/a)`: `5/7 mu_r g` (0.350 m/s^2) to within `dn/R`. The slope of v
/// over 0.1-0.6 s (the sphere stops at 1.43 s). The tangential spring is damped
/// (`tangential_damping` = 1 kg/s, a decay time of 20 ms) so that the jolt of the rolling law's
/// first steps (EPSD's dashpot is 90 times the limit torque until the spring mobilises) has
/// died out before 0.1 s: the measured slope is then the theory's to 3e-12 (round-off of the
/// fit); tolerance 1e-10.
fn rolling_deceleration(rolling: &str, extra: &str) {
    let v0 = 0.5;
    // Rolling exactly from the start: the contact point, a = R - dn below the centre, at rest.
    let w0 = -v0 / (R - static_overlap());
    let text = bead(rolling, extra, 0.5, [v0, 0.0, 0.0], [0.0, 0.0, w0]);
    let mut sim = scene(&text).simulation().unwrap();
    let mut samples = Vec::new();
    for step in 1..=300_000 {
        sim.step();
        if step >= 50_000 && step % 100 == 0 {
            samples.push((sim.time(), sim.particles().velocity[0].x));
        }
    }
    let a = -slope(&samples);
    let (m, arm) = (mass(), R - static_overlap());
    let inertia = 0.4 * m * R * R;
    let expected = MU_R * R * m * G / (arm * m + inertia / arm);
    assert!(
        (a / expected - 1.0).abs() < 1e-10,
        "{rolling}: deceleration {a}, theory {expected} ({:.2e} off)",
        a / expected - 1.0
    );
    // Still rolling without slip.
    let p = sim.particles();
    let slip = p.velocity[0].x + R * p.angular_velocity[0].z;
    assert!(
        slip.abs() < 1e-3 * p.velocity[0].x,
        "{rolling}: slip {slip}"
    );
}

/// Spinning at 10 rad/s about x in place on a frictionless floor: only the rolling torque
/// acts on the spin, `I dw/dt = -mu_r R m g`, so `w` falls at `5/2 mu_r g / R` (122.6 rad/s^2)
/// until it stops at 0.082 s. The slope over 0.01-0.06 s; the bead rests at its static
/// overlap and the torque is constant, so only round-off separates the two: tolerance 1e-9.
/// Rotation must be integrated although friction is zero everywhere.
fn spin_down(rolling: &str, extra: &str) {
    let text = bead(rolling, extra, 0.0, [0.0; 3], [10.0, 0.0, 0.0]);
    let s = scene(&text);
    assert!(s.laws.frictionless && s.laws.setup.rotation);
    let mut sim = s.simulation().unwrap();
    let mut samples = Vec::new();
    for step in 1..=30_000 {
        sim.step();
        if step >= 5_000 && step % 50 == 0 {
            samples.push((sim.time(), sim.particles().angular_velocity[0].x));
        }
    }
    let rate = -slope(&samples);
    let expected = 2.5 * MU_R * G / R;
    assert!(
        (rate / expected - 1.0).abs() < 1e-9,
        "{rolling}: spin-down rate {rate}, theory {expected}"
    );
}

#[test]
fn cdt_decelerates_a_rolling_sphere_at_five_sevenths_mu_r_g() {
    rolling_deceleration("cdt", "");
}

#[test]
fn cdt_spins_a_sphere_down_on_a_frictionless_floor() {
    spin_down("cdt", "");
}

#[test]
fn epsd_decelerates_a_rolling_sphere_at_five_sevenths_mu_r_g() {
    // Fully mobilised after about 0.1 ms (k_r = 2.25 k_n mu_r^2 R^2 = 0.015 N m, so mu_r R m g
    // is reached at a rolling angle of 3.4e-3 rad): the CDT torque from then on.
    rolling_deceleration("epsd", "");
    rolling_deceleration("epsd", "rolling_damping = 0.3");
}

#[test]
fn epsd_spins_a_sphere_down_on_a_frictionless_floor() {
    spin_down("epsd", "");
    spin_down("epsd", "rolling_damping = 0.3");
}

#[test]
fn epsd2_decelerates_a_rolling_sphere_at_five_sevenths_mu_r_g() {
    // k_r = k_t R^2 with the DDt stiffness: mobilised within microseconds.
    rolling_deceleration("epsd2", "");
}
