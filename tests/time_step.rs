//! The stable time step asks the contact parts (docs/physics.md, "Time step"): each declares its
//! springs and dashpots at the reference impact, and `dt` may be at most 0.3 of the shortest
//! critical step `h_c = (2/w)(sqrt(1 + z^2) - z)` besides `t_c/20` and `0.3 t_R`. The expected
//! values below are those formulas evaluated by hand for a ball on a rigid floor (a wall pair:
//! `m* = m`, `R* = R`, the rolling inertia `I + m R^2 = 1.4 m R^2`).

mod common;
use common::*;
use tumble::api::contact::part::Axis;

const RADIUS: f64 = 0.01;
const DENSITY: f64 = 2500.0;
const K_N: f64 = 1e4;

fn mass() -> f64 {
    DENSITY * 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3)
}

/// A ball resting on a rigid floor, linear springs, `model` and `pair` appended to their
/// tables.
fn case(dt: f64, model: &str, pair: &str) -> String {
    format!(
        "[simulation]\ndt = {dt:e}\nduration = 0.01\nimpact_velocity = 1.0\n\n\
         [model]\nnormal = \"lsd\"\nnormal_stiffness = {K_N:e}\n{model}\n\n\
         {}{}\
         [[pair]]\nmaterials = [\"ball\", \"rigid\"]\nfriction = 0.5\nrestitution = 1.0\n{pair}\n\n\
         [[wall]]\nname = \"floor\"\nkind = \"plane\"\nmaterial = \"rigid\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n\
         [[particles]]\nmaterial = \"ball\"\nradius = {RADIUS}\npositions = [[0, 0.02, 0]]\n",
        material("ball", 1e8, 0.25, DENSITY),
        rigid("rigid", 0.3),
    )
}

#[test]
fn a_stiff_tangential_spring_sets_the_limit_and_is_named() {
    // k_t = 100 k_n on the contact point's mass m/3.5: h_c = 2 / sqrt(3.5 k_t / m), and
    // 0.3 h_c = 0.032 sqrt(m/k_n) is below t_c/20 = 0.157 sqrt(m/k_n).
    let k_t = 100.0 * K_N;
    let model = format!("tangential = \"lsd\"\ntangential_stiffness = {k_t:e}");
    let h_c = 2.0 / (3.5 * k_t / mass()).sqrt();
    let s = scene(&case(1e-6, &model, ""));
    let ts = &s.time_step;
    let c = ts.critical.expect("a critical step");
    assert_eq!((c.axis, c.part), (Axis::Tangential, "lsd"));
    assert!((c.time / h_c - 1.0).abs() < 1e-12, "{} vs {h_c}", c.time);
    assert!((ts.limit / (0.3 * h_c) - 1.0).abs() < 1e-12);
    let t_c = std::f64::consts::PI * (mass() / K_N).sqrt();
    assert!((ts.contact_time / t_c - 1.0).abs() < 1e-12);
    assert!(ts.limit < t_c / 20.0);

    let e = rejection(&case(1.01 * 0.3 * h_c, &model, "")).to_string();
    for part in [
        "`simulation.dt`",
        "shortest critical step of a part",
        "tangential \"lsd\" of ball - rigid",
        "limit 0.3 h_c",
    ] {
        assert!(e.contains(part), "{part} not in {e}");
    }
}

#[test]
fn without_friction_the_tangential_spring_is_not_counted() {
    let model = format!(
        "tangential = \"lsd\"\ntangential_stiffness = {:e}",
        100.0 * K_N
    );
    let text = case(1e-6, &model, "").replace("friction = 0.5", "friction = 0.0");
    let ts = scene(&text).time_step;
    // Left: the undamped normal spring, h_c = 2 sqrt(m/k_n), and t_c/20 is the tighter.
    let c = ts.critical.expect("the normal spring's");
    assert_eq!(c.axis, Axis::Elastic);
    assert!((c.time / (2.0 * (mass() / K_N).sqrt()) - 1.0).abs() < 1e-12);
    let t_c = std::f64::consts::PI * (mass() / K_N).sqrt();
    assert!((ts.limit / (t_c / 20.0) - 1.0).abs() < 1e-12);
}

#[test]
fn the_normal_dashpot_shortens_the_normal_critical_step() {
    // e = 0.1: z = 0.59116 (chung_ooi.toml, linear_dashpot_restitution), so
    // h_c = (2/w)(sqrt(1 + z^2) - z), w = sqrt(k_n/m).
    let text = case(1e-6, "tangential = \"none\"", "")
        .replace("restitution = 1.0", "restitution = 0.1")
        .replace("friction = 0.5\n", "");
    let s = scene(&text);
    let steps = s.laws.summaries[0].steps;
    let z: f64 = 0.59116;
    let expected = 2.0 * (mass() / K_N).sqrt() * ((1.0 + z * z).sqrt() - z);
    let got = steps.normal.unwrap();
    // z is given to 5 digits: 1e-5 relative in h_c.
    assert!((got / expected - 1.0).abs() < 2e-5, "{got} vs {expected}");
    assert_eq!((steps.tangential, steps.rolling), (None, None));
}

#[test]
fn rolling_springs_declare_theirs_on_the_rolling_inertia() {
    // EPSD2: k_r = k_t R*^2 on I_r = 1.4 m R^2: h_c = 2 sqrt(1.4 m / k_t). CDT: no spring.
    let k_t = 2.0 / 7.0 * K_N;
    let tangential = format!("tangential = \"lsd\"\ntangential_stiffness = {k_t:e}");
    let epsd2 = format!("{tangential}\nrolling = \"epsd2\"");
    let s = scene(&case(1e-6, &epsd2, "rolling_friction = 0.1"));
    let got = s.laws.summaries[0].steps.rolling.unwrap();
    let expected = 2.0 * (1.4 * mass() / k_t).sqrt();
    assert!((got / expected - 1.0).abs() < 1e-12, "{got} vs {expected}");

    // EPSD: k_r = 2.25 k_n mu_r^2 R^2 with the dashpot 2 eta_r sqrt(I_r k_r) (z = eta_r).
    let epsd = format!("{tangential}\nrolling = \"epsd\"");
    let s = scene(&case(
        1e-6,
        &epsd,
        "rolling_friction = 0.1\nrolling_damping = 0.3",
    ));
    let i_r = 1.4 * mass() * RADIUS * RADIUS;
    let k_r = 2.25 * K_N * 0.01 * RADIUS * RADIUS;
    let z: f64 = 0.3;
    let expected = 2.0 * (i_r / k_r).sqrt() * ((1.0 + z * z).sqrt() - z);
    let got = s.laws.summaries[0].steps.rolling.unwrap();
    assert!((got / expected - 1.0).abs() < 1e-12, "{got} vs {expected}");

    let cdt = format!("{tangential}\nrolling = \"cdt\"");
    let s = scene(&case(1e-6, &cdt, "rolling_friction = 0.1"));
    assert_eq!(s.laws.summaries[0].steps.rolling, None);
}
