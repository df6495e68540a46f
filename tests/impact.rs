//! Binary impacts against theory: Hertz (Chung & Ooi 2011 test 1), the realised restitution of
//! every normal model, and the convergence order of the integrators.

mod common;
use common::*;

/// Chung & Ooi test 1, glass (../shared/reference/chung_ooi.toml, case chung_ooi_t1_glass).
const GLASS: (f64, f64, f64) = (4.8e10, 0.2, 2800.0);
const R: f64 = 0.010;
const V_REL: f64 = 20.0;
const T_C: f64 = 4.03395e-5;

fn impact(
    normal: &str,
    integrator: &str,
    damping: &str,
    clip: bool,
    e: f64,
    dt: f64,
    extra: &str,
) -> Impact {
    // Start 1% of the radius apart: the contact begins at an arbitrary phase of a step.
    let text = two_sphere_case_gap(
        normal,
        integrator,
        damping,
        clip,
        GLASS,
        R,
        V_REL,
        e,
        0.35,
        dt,
        extra,
        0.01 * R,
    );
    let mut sim = scene(&text).simulation().unwrap();
    measure_impact(&mut sim, 1_000_000)
}

/// Realised restitution of a symmetric head-on impact: v_rel' / v_rel.
fn restitution(i: &Impact) -> f64 {
    -2.0 * i.velocity_after.x / V_REL
}

#[test]
fn chung_ooi_test_1_hertz_head_on_impact() {
    // Expected values: chung_ooi.toml [case.expected] of chung_ooi_t1_glass (Hertz theory).
    // At dt = t_c/2000 the velocity Verlet error is of order (dt/t_c)^2 ~ 1e-7, far inside
    // the 0.5% the issue asks for; the bound is kept at 0.5% as specified.
    let i = impact(
        "ttin",
        "velocity_verlet",
        "exact",
        true,
        1.0,
        T_C / 2000.0,
        "",
    );
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(
        rel(i.max_overlap, 2.741127e-4) < 5e-3,
        "max overlap {}",
        i.max_overlap
    );
    assert!(
        rel(i.max_force, 10696.9) < 5e-3,
        "max force {}",
        i.max_force
    );
    assert!(
        rel(i.contact_time, T_C) < 5e-3,
        "contact time {}",
        i.contact_time
    );
    assert!(
        (restitution(&i) - 1.0).abs() < 1e-6,
        "elastic: e = {}",
        restitution(&i)
    );
}

/// LSD stiffness giving the same contact duration as the glass Hertz impact:
/// k = m* (pi / t_c)^2 (undamped linear oscillator).
fn lsd_stiffness() -> String {
    let m = tumble::api::material::sphere_mass(GLASS.2, R) / 2.0;
    format!(
        "normal_stiffness = {:e}",
        m * (std::f64::consts::PI / T_C).powi(2)
    )
}

#[test]
fn realised_restitution_of_every_normal_model() {
    // Resolution dt = t_c/4000. The dashpot sees velocity Verlet's half-step velocity, which
    // makes the damping work first order in dt: an error of about zeta * dt / t_c < 1e-4 in e
    // for these cases, so 5e-4 bounds the discretisation with margin.
    let dt = T_C / 4000.0;
    let lsd = lsd_stiffness();
    let tol = 5e-4;
    for e in [0.3, 0.5, 0.9] {
        // SPEC section 3: LSD and TTIn closed forms are exact without clipping.
        let got = restitution(&impact(
            "lsd",
            "velocity_verlet",
            "exact",
            false,
            e,
            dt,
            &lsd,
        ));
        assert!((got - e).abs() < tol, "lsd exact, e = {e}: {got}");
        let got = restitution(&impact(
            "ttin",
            "velocity_verlet",
            "exact",
            false,
            e,
            dt,
            "",
        ));
        assert!((got - e).abs() < tol, "ttin exact, e = {e}: {got}");
        // The Hertz-Mindlin dashpot is the exact Tsuji one (docs/physics.md): e without
        // clipping, to the same discretisation error.
        let got = restitution(&impact(
            "hertz",
            "velocity_verlet",
            "exact",
            false,
            e,
            dt,
            "normal_damping = \"mindlin\"",
        ));
        assert!((got - e).abs() < tol, "hertz + mindlin, e = {e}: {got}");
        // Calibrated KKn and ZZYn hit their target at the reference speed within 1e-3
        // (the bound), with and without clipping.
        for normal in ["kkn", "zzyn"] {
            for clip in [true, false] {
                let got = restitution(&impact(
                    normal,
                    "velocity_verlet",
                    "calibrated",
                    clip,
                    e,
                    dt,
                    "",
                ));
                assert!(
                    (got - e).abs() < 1e-3,
                    "{normal} calibrated clip={clip}, e = {e}: {got}"
                );
            }
        }
    }
    // The paper's TTIn fit: chung_ooi.toml tsuji_hertz_dashpot_restitution, e_from_approx_no_clip
    // and e_from_approx_clipped (4 digits given: +-5e-5 rounding, plus the discretisation).
    for (e, no_clip, clipped) in [
        (0.2, 0.1988, 0.3240),
        (0.5, 0.4997, 0.5501),
        (0.8, 0.8000, 0.8081),
    ] {
        let got = restitution(&impact(
            "ttin",
            "velocity_verlet",
            "paper_fit",
            false,
            e,
            dt,
            "",
        ));
        assert!(
            (got - no_clip).abs() < tol,
            "ttin paper fit, no clip, e = {e}: {got}"
        );
        let got = restitution(&impact(
            "ttin",
            "velocity_verlet",
            "paper_fit",
            true,
            e,
            dt,
            "",
        ));
        assert!(
            (got - clipped).abs() < tol,
            "ttin paper fit, clipped, e = {e}: {got}"
        );
    }
    // Clipped linear dashpot with the unclipped formula: linear_dashpot_restitution e_clipped
    // (Schwager & Poschel 2007), e.g. 0.1 -> 0.25273.
    for (e, clipped) in [(0.1, 0.25273), (0.5, 0.55028)] {
        let got = restitution(&impact(
            "lsd",
            "velocity_verlet",
            "exact",
            true,
            e,
            dt,
            &lsd,
        ));
        assert!(
            (got - clipped).abs() < tol,
            "lsd exact clipped, e = {e}: {got}"
        );
    }
}

/// Fitted order of convergence `log2(err(dt) / err(dt/2))`, averaged over two halvings.
fn order(errors: [f64; 3]) -> f64 {
    0.5 * ((errors[0] / errors[1]).log2() + (errors[1] / errors[2]).log2())
}

#[test]
fn integrators_converge_at_their_order_on_undamped_hertz() {
    // The undamped Hertz impact has e = 1 and t_c from chung_ooi.toml exactly; forward Euler
    // must converge at first order, velocity Verlet at second (measured from three dt). The
    // orders are asymptotic, so they are checked within +-0.25. The spheres start touching, so
    // that every run enters (and, as dt = t_c/N, leaves) the contact at the same phase of a
    // step; otherwise the phase-dependent error of the symplectic scheme scatters the ratios.
    let dts = [T_C / 50.0, T_C / 100.0, T_C / 200.0];
    // (Symplectic Euler is left out: its positions are those of leapfrog, so it shows second
    // order here although it is formally first order in the velocities.)
    for (integrator, expected) in [("forward_euler", 1.0), ("velocity_verlet", 2.0)] {
        let runs: Vec<Impact> = dts
            .iter()
            .map(|&dt| {
                let text = two_sphere_case_gap(
                    "ttin", integrator, "exact", true, GLASS, R, V_REL, 1.0, 0.35, dt, "", 0.0,
                );
                measure_impact(&mut scene(&text).simulation().unwrap(), 1_000_000)
            })
            .collect();
        let e_err = [0, 1, 2].map(|k| (restitution(&runs[k]) - 1.0).abs());
        let t_err = [0, 1, 2].map(|k| (runs[k].contact_time / T_C - 1.0).abs());
        eprintln!("{integrator}: e errors {e_err:?}, t_c errors {t_err:?}");
        let p_t = order(t_err);
        assert!(
            (p_t - expected).abs() < 0.25,
            "{integrator}: contact-time order {p_t}"
        );
        // The rebound speed of the time-symmetric Verlet scheme converges faster than its order
        // when entry and exit fall on the same phase (observed ~3.4): require at least 2.
        let p_e = order(e_err);
        if expected == 1.0 {
            assert!(
                (p_e - expected).abs() < 0.25,
                "{integrator}: rebound order {p_e}"
            );
        } else {
            assert!(p_e > expected - 0.25, "{integrator}: rebound order {p_e}");
        }
    }
    // Forward Euler adds energy to an undamped contact (SPEC section 6).
    let fe = impact("ttin", "forward_euler", "exact", true, 1.0, T_C / 50.0, "");
    assert!(restitution(&fe) > 1.0);
}
