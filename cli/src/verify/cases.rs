//! The verification cases. Each loads its case file(s) from `cases/verify/`, sweeps what the
//! benchmark varies, and compares with the reference or with theory.

use super::measure::{Impact, impact};
use super::{
    CaseResult, Check, Effort, NO_CONTACT, Tolerance, load_case, number, numbers, pairs, reference,
    reference_case,
};
use tumble::Vec3;
use tumble::api::Integrator;
use tumble::api::Scene;
use tumble::api::contact::part::Axis;
use tumble::api::plot::{Figure, Series, Style};

macro_rules! case_file {
    ($name:literal) => {
        load_case(
            $name,
            include_str!(concat!("../../../cases/verify/", $name)),
        )
    };
}

/// Selects a registered part (the names here are the suite's own constants, which its tests
/// run through: a name no part has is a bug of the suite).
fn select(scene: &mut Scene, axis: Axis, name: &str) {
    if let Err(e) = scene.model.select(axis, name) {
        panic!("the verification suite selects an unregistered part: {e}");
    }
}

/// Selects a normal law by the paper's name (as [`select`]).
fn select_normal(scene: &mut Scene, name: &str) {
    if let Err(e) = scene.model.select_normal(name) {
        panic!("the verification suite selects an unregistered normal law: {e}");
    }
}

/// Runs one impact of the scene; `None` when no contact ended.
fn run_impact(scene: &Scene, max_steps: usize) -> Option<Impact> {
    let mut sim = scene.simulation().ok()?;
    impact(&mut sim, max_steps, 3)
}

/// Sets the restitution of every pair in use.
fn set_restitution(scene: &mut Scene, e: f64) {
    let n = scene.pair_uses.size();
    for a in 0..n {
        for b in a..n {
            if let Some(mut u) = scene.pair_uses.get(a, b).clone() {
                u.keys.set_number("restitution", e);
                scene.pair_uses.set(a, b, Some(u));
            }
        }
    }
}

const HERTZ: &str = "Hertz theory (chung_ooi.toml); dt = t_c/2000, so the discretisation error is ~1e-6, far inside 0.5%";

fn elastic_checks(r: &mut CaseResult, label: &str, i: &Impact, expected: &toml::Value) {
    r.check(Check::new(
        format!("{label}: max overlap (m)"),
        number(expected, "max_overlap"),
        i.max_overlap,
        Tolerance::Relative(5e-3),
        HERTZ,
    ));
    r.check(Check::new(
        format!("{label}: max force (N)"),
        number(expected, "max_force"),
        i.max_force,
        Tolerance::Relative(5e-3),
        HERTZ,
    ));
    r.check(Check::new(
        format!("{label}: contact time (s)"),
        number(expected, "contact_time"),
        i.contact_time,
        Tolerance::Relative(5e-3),
        HERTZ,
    ));
}

/// The Hertz force-time curve of a head-on impact from the exact ODE (RK4, 20,000 steps per
/// contact), for plots.
fn hertz_curve(k_h: f64, m: f64, v: f64) -> Vec<(f64, f64)> {
    let t_c = tumble::api::material::HERTZ_CONTACT_TIME_COEFFICIENT
        * (m * m / (k_h * k_h * v)).powf(0.2)
        * (4.0f64 / 3.0).powf(0.4);
    let h = t_c / 20_000.0;
    let a = |x: f64| {
        if x > 0.0 {
            -k_h * x * x.sqrt() / m
        } else {
            0.0
        }
    };
    let (mut x, mut u, mut t) = (0.0f64, v, 0.0);
    let mut out = vec![(0.0, 0.0)];
    while t < 1.2 * t_c {
        let (k1x, k1u) = (u, a(x));
        let (k2x, k2u) = (u + 0.5 * h * k1u, a(x + 0.5 * h * k1x));
        let (k3x, k3u) = (u + 0.5 * h * k2u, a(x + 0.5 * h * k2x));
        let (k4x, k4u) = (u + h * k3u, a(x + h * k3x));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        t += h;
        if x <= 0.0 {
            out.push((t, 0.0));
            break;
        }
        out.push((t, k_h * x * x.sqrt()));
    }
    out
}

fn elastic_case(
    name: &str,
    title: &str,
    description: &str,
    runs: [(&str, Scene, &str); 2],
    figure: &str,
) -> CaseResult {
    let reference = reference();
    let mut r = CaseResult::new(name, title, description);
    let mut fig = Figure::new(
        figure,
        &format!("{title}: force against time"),
        "time since first contact (s)",
        "contact force (N)",
    );
    for (label, scene, id) in runs {
        let expected = reference_case(&reference, id);
        let expected = expected
            .get("expected")
            .cloned()
            .unwrap_or(toml::Value::Integer(0));
        match run_impact(&scene, 2_000_000) {
            Some(i) => {
                elastic_checks(&mut r, label, &i, &expected);
                // Hertz: k_H from E* and R* of the reference, m* from the scene.
                let e_star = number(&expected, "E_star");
                let (r_eff, m_eff, v) = contact_of(&scene);
                fig.series.push(Series::new(
                    format!("{label}: tumble"),
                    i.force_curve.clone(),
                    Style::Points,
                ));
                fig.series.push(Series::new(
                    format!("{label}: Hertz (ODE)"),
                    hertz_curve(4.0 / 3.0 * e_star * r_eff.sqrt(), m_eff, v),
                    Style::Line,
                ));
            }
            None => r.check(Check::new(
                format!("{label}: contact ended"),
                1.0,
                0.0,
                Tolerance::AtLeast,
                "the impact must complete",
            )),
        }
    }
    thin_curves(&mut fig);
    r.figures.push(fig);
    r
}

/// Keeps plots light: at most ~400 points per series.
fn thin_curves(fig: &mut Figure) {
    for s in &mut fig.series {
        let step = (s.points.len() / 400).max(1);
        s.points = s.points.iter().step_by(step).copied().collect();
    }
}

/// `(R*, m*, approach speed)` of the first impact of a scene: two particles, or one and a wall.
fn contact_of(scene: &Scene) -> (f64, f64, f64) {
    let p = &scene.particles;
    let mass =
        |k: usize| tumble::api::material::sphere_mass(scene.density(p[k].material), p[k].radius);
    if p.len() >= 2 {
        let r = p[0].radius * p[1].radius / (p[0].radius + p[1].radius);
        let (m0, m1) = (mass(0), mass(1));
        (
            r,
            m0 * m1 / (m0 + m1),
            (p[0].velocity - p[1].velocity).length(),
        )
    } else {
        (p[0].radius, mass(0), p[0].velocity.y.abs())
    }
}

/// Chung & Ooi test 1.
pub fn t1(_effort: Effort) -> CaseResult {
    elastic_case(
        "t1",
        "Chung & Ooi test 1: elastic head-on impact of two spheres",
        "Two identical spheres (R = 10 mm) meet head-on at 10 m/s each, e = 1, TTIn normal and DDt \
         tangential laws, velocity Verlet at dt = t_c/2000. Hertz theory gives the largest overlap, force \
         and the contact time. Case files `cases/verify/t1-glass.toml`, `t1-limestone.toml`.",
        [
            ("glass", case_file!("t1-glass.toml"), "chung_ooi_t1_glass"),
            (
                "limestone",
                case_file!("t1-limestone.toml"),
                "chung_ooi_t1_limestone",
            ),
        ],
        "t1-force-time",
    )
}

/// Chung & Ooi test 2.
pub fn t2(_effort: Effort) -> CaseResult {
    elastic_case(
        "t2",
        "Chung & Ooi test 2: elastic normal impact on a rigid plane",
        "A sphere (R = 0.1 m) hits a rigid plane at 0.2 m/s, e = 1. The plane is rigid, so \
         E* = E/(1 - nu^2) (a same-material wall would be wrong). Case files `t2-al-alloy.toml`, `t2-mg-alloy.toml`.",
        [
            (
                "Al alloy",
                case_file!("t2-al-alloy.toml"),
                "chung_ooi_t2_al_alloy",
            ),
            (
                "Mg alloy",
                case_file!("t2-mg-alloy.toml"),
                "chung_ooi_t2_mg_alloy",
            ),
        ],
        "t2-force-time",
    )
}

/// Chung & Ooi test 3: restitution for every normal model.
pub fn t3(effort: Effort) -> CaseResult {
    let reference = reference();
    let t3 = reference_case(&reference, "chung_ooi_t3");
    let tsuji = reference_case(&reference, "tsuji_hertz_dashpot_restitution");
    let diagnostic = t3
        .get("diagnostic_force_clipped")
        .cloned()
        .unwrap_or(toml::Value::Integer(0));
    let mut r = CaseResult::new(
        "t3",
        "Chung & Ooi test 3: restitution of every normal model",
        "A sphere (R = 2.5 mm) hits a rigid plane at 3.9 m/s with an input restitution from 0.1 to 1, for \
         every normal model and damping, with and without tensile clipping. Without clipping the exact \
         closed forms (LSD, TTIn) and the calibrated models (KKn, ZZYn) must give e_out = e_in; the paper's \
         TTIn fit gives the values tabulated in chung_ooi.toml (tsuji_hertz_dashpot_restitution); with \
         clipping the closed forms give the higher restitution of `diagnostic_force_clipped` and the \
         calibrated models still hit e_in. dt = t_c/1000: the dashpot's half-step velocity makes its \
         work first order in dt, an error of about zeta dt/t_c < 5e-4 in e, so 2e-3 bounds it.",
    );
    let e_in: Vec<f64> = match effort {
        Effort::Quick => vec![0.2, 0.6, 1.0],
        // e = 0 is the limit of infinite damping, not a valid input; 0.1 is the lowest tabulated.
        Effort::Full => vec![0.1, 0.2, 0.4, 0.6, 0.8, 1.0],
    };
    let lsd_k = |scene: &Scene| {
        // Same contact time as the Hertz impact: k = m* (pi / t_c)^2.
        let (_, m, _) = contact_of(scene);
        m * (std::f64::consts::PI / 6.1045e-6).powi(2)
    };
    // Expected realised restitution of a closed form with clipping (the diagnostic table).
    let clipped_table = |e: f64| -> Option<f64> {
        let ins = numbers(&diagnostic, "e_in");
        let outs = numbers(&diagnostic, "e_out");
        ins.iter()
            .position(|x| (x - e).abs() < 1e-9)
            .map(|k| outs[k])
    };
    let paper_table = |e: f64, clip: bool| -> Option<f64> {
        let ins = numbers(&tsuji, "e_target");
        let outs = numbers(
            &tsuji,
            if clip {
                "e_from_approx_clipped"
            } else {
                "e_from_approx_no_clip"
            },
        );
        ins.iter()
            .position(|x| (x - e).abs() < 1e-9)
            .map(|k| outs[k])
    };
    let models: [(&str, &str, &str); 5] = [
        ("LSD exact", "lsd", "exact"),
        ("TTIn exact", "ttin", "exact"),
        ("TTIn paper fit", "ttin", "paper_fit"),
        ("KKn calibrated", "kkn", "calibrated"),
        ("ZZYn calibrated", "zzyn", "calibrated"),
    ];
    let base = case_file!("t3-al-oxide.toml");
    let expected = t3
        .get("expected")
        .and_then(|e| e.get("elastic_al_oxide"))
        .cloned()
        .unwrap_or(toml::Value::Integer(0));
    match run_impact(&base, 1_000_000) {
        Some(i) => elastic_checks(&mut r, "Al oxide elastic", &i, &expected),
        None => r.missing("Al oxide elastic", NO_CONTACT),
    }
    let cast = case_file!("t3-cast-iron.toml");
    let expected = t3
        .get("expected")
        .and_then(|e| e.get("elastic_cast_iron"))
        .cloned()
        .unwrap_or(toml::Value::Integer(0));
    match run_impact(&cast, 1_000_000) {
        Some(i) => elastic_checks(&mut r, "cast iron elastic", &i, &expected),
        None => r.missing("cast iron elastic", NO_CONTACT),
    }
    let mut fig = Figure::new(
        "t3-restitution",
        "Test 3: realised against input restitution (Al oxide)",
        "input restitution",
        "realised restitution",
    );
    for (label, normal, damping) in models {
        for clip in [false, true] {
            let mut points = Vec::new();
            for &e in &e_in {
                let mut scene = base.clone();
                select_normal(&mut scene, normal);
                scene.model.keys.set_choice("damping", damping);
                scene.model.clip_tensile = clip;
                if normal == "lsd" {
                    let k = lsd_k(&scene);
                    scene.model.keys.set_number("normal_stiffness", k);
                }
                set_restitution(&mut scene, e);
                let Some(i) = run_impact(&scene, 2_000_000) else {
                    let clipped = if clip { ", clipped" } else { "" };
                    r.missing(format!("{label}{clipped}: e_out at e_in = {e}"), NO_CONTACT);
                    continue;
                };
                let e_out = i.velocity[0].y / 3.9;
                points.push((e, e_out));
                let expected = if e == 1.0 {
                    Some((1.0, "elastic"))
                } else {
                    match (damping, clip) {
                        ("calibrated", _) => {
                            Some((e, "e_out = e_in (calibrated with the scene's clipping)"))
                        }
                        ("exact", false) => Some((e, "e_out = e_in (exact closed form)")),
                        ("exact", true) => clipped_table(e)
                            .map(|x| (x, "chung_ooi.toml chung_ooi_t3 diagnostic_force_clipped")),
                        (_, clip) => paper_table(e, clip).map(|x| {
                            (
                                x,
                                "chung_ooi.toml tsuji_hertz_dashpot_restitution (4 digits)",
                            )
                        }),
                    }
                };
                let quantity = format!(
                    "{label}{}: e_out at e_in = {e}",
                    if clip { ", clipped" } else { "" }
                );
                match expected {
                    Some((x, basis)) => r.check(Check::new(
                        quantity,
                        x,
                        e_out,
                        Tolerance::Absolute(2e-3),
                        basis,
                    )),
                    None => r.missing(quantity, "chung_ooi.toml has no value at this e_in"),
                }
            }
            fig.series.push(Series::new(
                format!("{label}{}", if clip { " (clipped)" } else { "" }),
                points,
                Style::Line,
            ));
        }
    }
    fig.series.push(Series::new(
        "e_out = e_in",
        vec![(0.2, 0.2), (1.0, 1.0)],
        Style::Dashed,
    ));
    r.figures.push(fig);
    r
}

/// The Chung & Ooi test 4 scene of `material` ("Al oxide" or "Al alloy").
pub(super) fn t4_scene(material: &str) -> Scene {
    if material == "Al alloy" {
        case_file!("t4-al-alloy.toml")
    } else {
        case_file!("t4-al-oxide.toml")
    }
}

/// The Chung & Ooi test 6 scene of `material` ("Al alloy" or "nylon").
pub(super) fn t6_scene(material: &str) -> Scene {
    if material == "nylon" {
        case_file!("t6-nylon.toml")
    } else {
        case_file!("t6-al-alloy.toml")
    }
}

/// The Chung & Ooi test 8 scene of `material` ("Al alloy" or "nylon").
pub(super) fn t8_scene(material: &str) -> Scene {
    if material == "nylon" {
        case_file!("t8-nylon.toml")
    } else {
        case_file!("t8-al-alloy.toml")
    }
}

/// The Chung & Ooi test 5 scene of `material` ("steel" or "polyethylene").
pub(super) fn t5_scene(material: &str) -> Scene {
    if material == "polyethylene" {
        case_file!("t5-polyethylene.toml")
    } else {
        case_file!("t5-steel.toml")
    }
}

/// The Thornton et al. (2013) scene of restitution `e` (0.5 or 0.9).
pub(super) fn thornton_scene(e: f64) -> Scene {
    if e == 0.5 {
        case_file!("thornton-e05.toml")
    } else {
        case_file!("thornton-e09.toml")
    }
}

/// [`oblique`], for the other verification modules.
pub(super) fn oblique_impact(
    base: &Scene,
    tangential: &str,
    speed: (f64, f64),
    spin: f64,
) -> Option<Impact> {
    oblique(base, tangential, speed, spin)
}

/// [`select`], for the other verification modules.
pub(super) fn select_part(scene: &mut Scene, axis: Axis, name: &str) {
    select(scene, axis, name)
}

/// One impact of the scene (at most 5 million steps); `None` when no contact ended.
pub(super) fn impact_of(scene: &Scene) -> Option<Impact> {
    run_impact(scene, 5_000_000)
}

/// An oblique impact on the plane y = 0: velocity `(v sin a, -v cos a)`, spin `w` about z.
fn oblique(base: &Scene, tangential: &str, speed: (f64, f64), spin: f64) -> Option<Impact> {
    let mut scene = base.clone();
    select(&mut scene, Axis::Tangential, tangential);
    if tangential == "lsd" {
        // The linear spring of the same stiffness scale as the Mindlin one at a typical
        // overlap: k_t = 2/7 of the Hertz secant stiffness is the usual choice; here the
        // Thornton ratio kt/kn = 0.8235 of the secant normal stiffness at 1e-3 R overlap.
        let r = scene.particles[0].radius;
        let e_star = tumble::api::material::effective_youngs_modulus(
            &scene.materials[0],
            &scene.materials[1],
        );
        let k_secant = 4.0 / 3.0 * e_star * r.sqrt() * (1e-3 * r).sqrt();
        scene
            .model
            .keys
            .set_number("tangential_stiffness", 0.8235 * k_secant);
    }
    scene.particles[0].velocity = Vec3::new(speed.0, -speed.1, 0.0);
    scene.particles[0].angular_velocity = Vec3::new(0.0, 0.0, spin);
    run_impact(&scene, 5_000_000)
}

const TANGENTIAL: [(&str, &str); 4] = [
    ("DDt", "ddt"),
    ("LTHt", "ltht"),
    ("ZZYt", "zzyt"),
    ("LSD", "lsd"),
];

/// Chung & Ooi test 4: oblique impacts at constant speed.
pub fn t4(effort: Effort) -> CaseResult {
    let reference = reference();
    let t4 = reference_case(&reference, "chung_ooi_t4");
    let expected = t4
        .get("expected")
        .cloned()
        .unwrap_or(toml::Value::Integer(0));
    let mut r = CaseResult::new(
        "t4",
        "Chung & Ooi test 4: oblique impacts at 3.9 m/s",
        "Al oxide and Al alloy spheres (R = 2.5 mm) hit a rigid plane at 3.9 m/s, 5 to 85 degrees from the \
         normal, e = 0.98, mu = 0.092. Above tan(theta) = 3.5 mu (1 + e) (32.5 degrees) the contact slides \
         throughout and the rebound is the rigid-body limit of chung_ooi.toml: tangential restitution \
         e_t = 1 - mu (1+e)/tan(theta), spin -2.5 mu (1+e) v cos(theta)/R, rebound angle from \
         tan(theta') = (tan(theta) - 3.5 mu (1+e))/e. Checked from 45 degrees up for every tangential \
         law (near the transition the finite tangential stiffness makes the contact stick briefly); the \
         tolerance, 1% (spin: 2%), covers the short stick at the start of the contact and the clipped \
         restitution (0.9801). Below, the curves are plotted against the limits.",
    );
    let angles: Vec<f64> = match effort {
        Effort::Quick => vec![10.0, 30.0, 45.0, 65.0, 85.0],
        Effort::Full => (1..=17).map(|k| 5.0 * k as f64).collect(),
    };
    let limit_et = pairs(&expected, "sliding_limit_et");
    let limit_w = pairs(&expected, "sliding_limit_omega");
    let limit_angle = pairs(&expected, "sliding_limit_rebound_deg");
    let lookup =
        |table: &[(f64, f64)], a: f64| table.iter().find(|p| (p.0 - a).abs() < 1e-9).map(|p| p.1);
    let mut f_et = Figure::new(
        "t4-tangential-restitution",
        "Test 4: tangential restitution (Al oxide)",
        "incident angle (deg)",
        "e_t = v_t'/v_t",
    );
    let mut f_w = Figure::new(
        "t4-spin",
        "Test 4: rebound spin (Al oxide)",
        "incident angle (deg)",
        "angular velocity (rad/s)",
    );
    let mut f_a = Figure::new(
        "t4-rebound-angle",
        "Test 4: rebound angle at the contact point (Al oxide)",
        "incident angle (deg)",
        "rebound angle (deg)",
    );
    for (material, base) in [
        ("Al oxide", case_file!("t4-al-oxide.toml")),
        ("Al alloy", case_file!("t4-al-alloy.toml")),
    ] {
        let radius = base.particles[0].radius;
        for (model, tangential) in TANGENTIAL {
            let (mut p_et, mut p_w, mut p_a) = (Vec::new(), Vec::new(), Vec::new());
            for &a in &angles {
                let (s, c) = a.to_radians().sin_cos();
                let Some(i) = oblique(&base, tangential, (3.9 * s, 3.9 * c), 0.0) else {
                    r.missing(format!("{material}, {model}, {a} deg"), NO_CONTACT);
                    continue;
                };
                let (v, w) = (i.velocity[0], i.angular_velocity[0].z);
                let e_t = v.x / (3.9 * s);
                let rebound = ((v.x + radius * w) / v.y).atan().to_degrees();
                p_et.push((a, e_t));
                p_w.push((a, w));
                p_a.push((a, rebound));
                if a >= 45.0 {
                    let label = format!("{material}, {model}, {a} deg");
                    // A reference value missing for a swept angle is a failed check
                    // (expected NaN), not a skipped one.
                    let at = |table: &[(f64, f64)]| lookup(table, a).unwrap_or(f64::NAN);
                    r.check(Check::new(
                        format!("{label}: e_t"),
                        at(&limit_et),
                        e_t,
                        Tolerance::Relative(1e-4),
                        "rigid-body sliding limit (chung_ooi.toml, 4 digits: up to 6e-5 of rounding)",
                    ));
                    r.check(Check::new(
                        format!("{label}: spin (rad/s)"),
                        at(&limit_w),
                        w,
                        Tolerance::Relative(5e-3),
                        "rigid-body sliding limit (chung_ooi.toml); tolerance: the finite tangential stiffness sticks briefly at the start, most near the transition (3.1e-3 at 45 deg, 5e-5 at 85)",
                    ));
                    r.check(Check::new(
                        format!("{label}: rebound angle (deg)"),
                        at(&limit_angle),
                        rebound,
                        Tolerance::Absolute(0.1),
                        "rigid-body sliding limit (chung_ooi.toml, 0.01 deg); tolerance: the brief stick at the start (0.07 deg at 45, 0.02 at 65)",
                    ));
                }
            }
            if material == "Al oxide" {
                f_et.series.push(Series::new(model, p_et, Style::Line));
                f_w.series.push(Series::new(model, p_w, Style::Line));
                f_a.series.push(Series::new(model, p_a, Style::Line));
            }
        }
    }
    f_et.series
        .push(Series::new("sliding limit", limit_et, Style::Dashed));
    f_w.series
        .push(Series::new("sliding limit", limit_w, Style::Dashed));
    f_a.series
        .push(Series::new("sliding limit", limit_angle, Style::Dashed));
    r.figures.extend([f_et, f_w, f_a]);
    r
}

/// The dimensionless elastic Hertz impact `X'' = -X^{3/2}`, `X(0) = 0`, `X'(0) = 1` (RK4,
/// 400,000 steps, exit interpolated): `(contact time, largest X, <X>_F / X_max)` with `<X>_F` the
/// force-weighted mean overlap. In units, `x0 = (m* v^2 / k_H)^{2/5}` and `t0 = x0 / v`.
pub fn hertz_dimensionless() -> (f64, f64, f64) {
    let a = |x: f64| if x > 0.0 { -x * x.sqrt() } else { 0.0 };
    let h = 4.0 / 400_000.0;
    let (mut x, mut u, mut t) = (0.0f64, 1.0f64, 0.0f64);
    let (mut impulse, mut moment, mut x_max) = (0.0, 0.0, 0.0f64);
    loop {
        let (k1x, k1u) = (u, a(x));
        let (k2x, k2u) = (u + 0.5 * h * k1u, a(x + 0.5 * h * k1x));
        let (k3x, k3u) = (u + 0.5 * h * k2u, a(x + 0.5 * h * k2x));
        let (k4x, k4u) = (u + h * k3u, a(x + h * k3x));
        let x_new = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let u_new = u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        if x_new <= 0.0 {
            // Linear interpolation of the crossing within the last step.
            t += h * x / (x - x_new);
            break;
        }
        x = x_new;
        u = u_new;
        t += h;
        let f = x * x.sqrt();
        impulse += f * h;
        moment += x * f * h;
        x_max = x_max.max(x);
    }
    (t, x_max, moment / impulse / x_max)
}

/// `<dn>_F / dn_max` of an elastic Hertz impact.
pub fn hertz_force_weighted_overlap() -> f64 {
    hertz_dimensionless().2
}

/// Chung & Ooi test 5: constant normal, varying tangential speed.
pub fn t5(effort: Effort) -> CaseResult {
    let reference = reference();
    let t5 = reference_case(&reference, "chung_ooi_t5");
    let weighted = hertz_force_weighted_overlap();
    let mut r = CaseResult::new(
        "t5",
        "Chung & Ooi test 5: constant normal and varying tangential speed",
        format!(
            "Steel and polyethylene spheres (R = 10 um) hit a rigid plane at v_n = 5 m/s with v_t from 0.1 to \
             21 m/s, e = 1, mu = 0.3. With psi1 = v_t/(mu v_n), the normalised rebound angle \
             psi2 = (v_t' + R w')/(mu v_n') and spin R w'/(mu v_n) reach the sliding asymptotes \
             psi2 = psi1 - 7 and -5 (chung_ooi.toml chung_ooi_t5) for psi1 above about 5. These are \
             rigid-body limits; tumble applies the friction torque at the branch length R - dn (SPEC \
             section 2), so the spin is smaller by the force-weighted mean overlap over R, \
             f = {weighted:.4} dn_max/R for a Hertz impact (dn_max from chung_ooi.toml: 0.65% of R for \
             steel, 2.7% for polyethylene). The expected values include that: spin -5 (1 - f), \
             psi2 = psi1 - 7 + 5 f. Checked at psi1 >= 8 within 1% (spin) and 0.05 (psi2)."
        ),
    );
    let f_of = |material: &str| {
        let key = format!("expected.elastic_{material}.max_overlap");
        weighted * number(&t5, &key) / 1.0e-5
    };
    let vt: Vec<f64> = match effort {
        Effort::Quick => vec![0.3, 1.5, 4.5, 12.0, 21.0],
        Effort::Full => vec![
            0.1, 0.3, 0.45, 0.6, 0.9, 1.2, 1.5, 1.8, 2.25, 2.7, 3.0, 3.75, 4.5, 5.25, 6.0, 7.5,
            9.0, 12.0, 15.0, 18.0, 21.0,
        ],
    };
    let mut f_psi = Figure::new(
        "t5-rebound-angle",
        "Test 5: normalised rebound angle",
        "psi1 = v_t/(mu v_n)",
        "psi2",
    );
    let mut f_w = Figure::new(
        "t5-spin",
        "Test 5: normalised rebound spin",
        "psi1 = v_t/(mu v_n)",
        "R w'/(mu v_n)",
    );
    let (mu, vn) = (0.3, 5.0);
    for (material, base) in [
        ("steel", case_file!("t5-steel.toml")),
        ("polyethylene", case_file!("t5-polyethylene.toml")),
    ] {
        let radius = base.particles[0].radius;
        for (model, tangential) in TANGENTIAL {
            let (mut p_psi, mut p_w) = (Vec::new(), Vec::new());
            for &v in &vt {
                let Some(i) = oblique(&base, tangential, (v, vn), 0.0) else {
                    r.missing(format!("{material}, {model}, v_t = {v}"), NO_CONTACT);
                    continue;
                };
                let (vel, w) = (i.velocity[0], i.angular_velocity[0].z);
                let psi1 = v / (mu * vn);
                let psi2 = (vel.x + radius * w) / (mu * vel.y);
                let spin = radius * w / (mu * vn);
                p_psi.push((psi1, psi2));
                p_w.push((psi1, spin));
                if psi1 >= 8.0 {
                    let label = format!("{material}, {model}, psi1 = {psi1:.1}");
                    let f = f_of(material);
                    r.check(Check::new(
                        format!("{label}: psi2"),
                        psi1 - 7.0 + 5.0 * f,
                        psi2,
                        Tolerance::Absolute(1e-4),
                        "sliding asymptote psi1 - 7 (chung_ooi.toml), branch length R - dn; tolerance: the stick at the very start of the contact, measured 1.4e-5 at psi1 >= 8",
                    ));
                    r.check(Check::new(
                        format!("{label}: spin"),
                        -5.0 * (1.0 - f),
                        spin,
                        Tolerance::Relative(2e-5),
                        "sliding asymptote -5 (chung_ooi.toml), branch length R - dn; tolerance: the stick at the start, measured 2.9e-6",
                    ));
                }
            }
            if material == "steel" {
                f_psi.series.push(Series::new(model, p_psi, Style::Line));
                f_w.series.push(Series::new(model, p_w, Style::Line));
            }
        }
    }
    f_psi.series.push(Series::new(
        "psi1 - 7",
        vec![(7.0, 0.0), (70.0, 63.0)],
        Style::Dashed,
    ));
    f_w.series.push(Series::new(
        "-5",
        vec![(0.0, -5.0), (70.0, -5.0)],
        Style::Dashed,
    ));
    r.figures.extend([f_psi, f_w]);
    r
}

/// Spin against a plane (test 6) or a large sphere (test 8): returns the case with its checks.
fn spin_case(
    name: &str,
    title: &str,
    description: &str,
    files: [(&str, Scene); 2],
    effort: Effort,
) -> CaseResult {
    let mut r = CaseResult::new(name, title, description);
    let spins: Vec<f64> = match effort {
        Effort::Quick => vec![0.3, 1.0, 4.0, 10.0, 21.0],
        Effort::Full => vec![
            0.175, 0.3, 0.42, 0.6, 0.8, 1.0, 1.2, 1.5, 2.0, 2.4, 2.8, 3.0, 3.5, 4.0, 6.0, 8.0,
            10.0, 12.0, 14.0, 21.0,
        ],
    };
    let (mu, e, vn) = (0.4, 0.5, 0.2);
    let mut f_beta = Figure::new(
        &format!("{name}-beta"),
        &format!("{title}: tangential restitution at the contact"),
        "x = 3.5 mu (1+e) v_n/(R w0)",
        "beta",
    );
    let mut f_tan = Figure::new(
        &format!("{name}-rebound"),
        &format!("{title}: rebound against incident tangent"),
        "tan(incident) = R w0/v_n",
        "tan(rebound)",
    );
    for (material, base) in files {
        let radius = base.particles[0].radius;
        for (model, tangential) in TANGENTIAL {
            let (mut p_beta, mut p_tan) = (Vec::new(), Vec::new());
            for &w0 in &spins {
                let mut scene = base.clone();
                select(&mut scene, Axis::Tangential, tangential);
                if tangential == "lsd" {
                    let e_star = tumble::api::material::effective_youngs_modulus(
                        &scene.materials[0],
                        &scene.materials[1],
                    );
                    scene.model.keys.set_number(
                        "tangential_stiffness",
                        0.8235 * 4.0 / 3.0 * e_star * radius.sqrt() * (1e-3 * radius).sqrt(),
                    );
                }
                scene.particles[0].angular_velocity = Vec3::new(0.0, 0.0, w0);
                let Some(i) = run_impact(&scene, 5_000_000) else {
                    r.missing(format!("{material}, {model}, w0 = {w0}"), NO_CONTACT);
                    continue;
                };
                let (v, w) = (i.velocity[0], i.angular_velocity[0].z);
                let surface = v.x + radius * w;
                let x = 3.5 * mu * (1.0 + e) * vn / (radius * w0);
                // With the spin about +z and the contact below, the contact point starts at +R w0;
                // chung_ooi.toml's beta = -(v_t' + R w')/(R w0).
                let beta = -surface / (radius * w0);
                let tan_inc = radius * w0 / vn;
                let tan_reb = surface / v.y;
                p_beta.push((x, beta));
                p_tan.push((tan_inc, tan_reb));
                if x <= 0.5 {
                    let label = format!("{material}, {model}, w0 = {w0}");
                    r.check(Check::new(
                        format!("{label}: beta"),
                        x - 1.0,
                        beta,
                        Tolerance::Absolute(1e-2),
                        "sliding limit beta = x - 1 (chung_ooi.toml)",
                    ));
                    r.check(Check::new(
                        format!("{label}: tan(rebound)"),
                        (tan_inc - 3.5 * mu * (1.0 + e)) / e,
                        tan_reb,
                        Tolerance::Relative(1e-2),
                        "sliding limit (tan - 3.5 mu (1+e))/e (chung_ooi.toml)",
                    ));
                }
            }
            f_beta.series.push(Series::new(
                format!("{material}, {model}"),
                p_beta,
                Style::Line,
            ));
            f_tan.series.push(Series::new(
                format!("{material}, {model}"),
                p_tan,
                Style::Line,
            ));
        }
    }
    f_beta.series.retain(|s| !s.label.starts_with("nylon"));
    f_tan.series.retain(|s| !s.label.starts_with("nylon"));
    f_beta.series.push(Series::new(
        "x - 1",
        vec![(0.0, -1.0), (1.0, 0.0)],
        Style::Dashed,
    ));
    f_tan.series.push(Series::new(
        "(tan - 2.1)/0.5",
        vec![(4.2, 4.2), (10.5, 16.8)],
        Style::Dashed,
    ));
    r.figures.extend([f_beta, f_tan]);
    r
}

/// Chung & Ooi test 6.
pub fn t6(effort: Effort) -> CaseResult {
    spin_case(
        "t6",
        "Chung & Ooi test 6: a spinning sphere hitting a plane",
        "Al alloy and nylon spheres (R = 0.1 m) spinning at 0.175 to 21 rad/s hit a rigid plane at 0.2 m/s, \
         e = 0.5, mu = 0.4. With x = 3.5 mu (1+e) v_n/(R w0), at high spin (x < 1) the contact slides \
         throughout: beta = -(v_t' + R w')/(R w0) = x - 1 and tan(rebound) = (tan(incident) - 2.1)/0.5 \
         (chung_ooi.toml chung_ooi_t6). Checked for x <= 0.5 within 0.01 (beta) and 1%.",
        [
            ("Al alloy", case_file!("t6-al-alloy.toml")),
            ("nylon", case_file!("t6-nylon.toml")),
        ],
        effort,
    )
}

/// Chung & Ooi test 8.
pub fn t8(effort: Effort) -> CaseResult {
    spin_case(
        "t8",
        "Chung & Ooi test 8: a spinning sphere hitting a large sphere",
        "As test 6, against a stationary sphere of R = 0.5 m and 1000 times the density (the LIGGGHTS-PFM \
         set-up in chung_ooi.toml chung_ooi_t8): the large sphere barely moves (its mass is 125,000 times \
         the impactor's), so the sliding limits of test 6 hold to about 1e-5.",
        [
            ("Al alloy", case_file!("t8-al-alloy.toml")),
            ("nylon", case_file!("t8-nylon.toml")),
        ],
        effort,
    )
}

/// Chung & Ooi test 7.
pub fn t7(effort: Effort) -> CaseResult {
    let reference = reference();
    let t7 = reference_case(&reference, "chung_ooi_t7");
    let mut r = CaseResult::new(
        "t7",
        "Chung & Ooi test 7: counter-rotating spheres",
        "Two spheres (R = 0.1 m) meet head-on at 0.2 m/s each, spinning in opposite senses about the same \
         axis. Their contact points co-move, so there is no slip and no tangential force: the spins and \
         the tangential velocity must not change (chung_ooi.toml chung_ooi_t7). They are exactly zero in \
         the kernel (the slip is computed as a difference of equal terms), so the tolerance is round-off.",
    );
    let mut spins = numbers(&t7, "initial_omega");
    if effort == Effort::Quick {
        spins = vec![spins[0], spins[8], spins[spins.len() - 1]];
    }
    for (material, base) in [
        ("Al alloy", case_file!("t7-al-alloy.toml")),
        ("copper", case_file!("t7-copper.toml")),
    ] {
        for (model, tangential) in TANGENTIAL {
            for &w0 in &spins {
                let mut scene = base.clone();
                select(&mut scene, Axis::Tangential, tangential);
                if tangential == "lsd" {
                    scene.model.keys.set_number("tangential_stiffness", 1e6);
                }
                scene.particles[0].angular_velocity = Vec3::new(0.0, 0.0, w0);
                scene.particles[1].angular_velocity = Vec3::new(0.0, 0.0, -w0);
                let label = format!("{material}, {model}, w0 = {w0}");
                let Some(i) = run_impact(&scene, 1_000_000) else {
                    r.missing(label, NO_CONTACT);
                    continue;
                };
                r.check(Check::new(
                    format!("{label}: spin after"),
                    w0,
                    i.angular_velocity[0].z,
                    Tolerance::Relative(1e-12),
                    "no slip (chung_ooi.toml)",
                ));
                let vt = Vec3::new(0.0, i.velocity[0].y, i.velocity[0].z).length();
                r.check(Check::new(
                    format!("{label}: tangential velocity after"),
                    0.0,
                    vt,
                    Tolerance::Absolute(1e-12),
                    "no slip (chung_ooi.toml)",
                ));
            }
        }
    }
    r
}

/// Thornton et al. (2013) oblique impact curves.
pub fn thornton(effort: Effort) -> CaseResult {
    let mut r = CaseResult::new(
        "thornton",
        "Thornton et al. (2013): normalised oblique impact curves",
        "A sphere (R = 25 mm, E = 70 GPa) hits a rigid plane at 5 m/s at angles theta, e = 0.5 and 0.9 \
         (calibrated TTIn damping, so e is exact), mu = 0.1. In Thornton's normalisation \
         psi = 2 tan(theta)/(mu (1+e)), V = 2 v_cs'/(mu (1+e) v_n) (the contact point's rebound speed) and \
         W = 2 R w'/(mu (1+e) v_n); in gross sliding V = psi - 7 and W = -5 (chung_ooi.toml \
         thornton_2013_oblique_*). Checked at psi >= 20 within 0.1 (V) and 1% (W); below, the curves \
         of each tangential law are plotted.",
    );
    let angles: Vec<f64> = match effort {
        Effort::Quick => vec![5.0, 20.0, 45.0, 70.0, 85.0],
        Effort::Full => vec![
            2.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0, 65.0, 70.0,
            75.0, 80.0, 85.0,
        ],
    };
    let mu = 0.1;
    for (e, base) in [
        (0.5, case_file!("thornton-e05.toml")),
        (0.9, case_file!("thornton-e09.toml")),
    ] {
        let radius = base.particles[0].radius;
        let name = if e == 0.5 { "e05" } else { "e09" };
        let mut f_v = Figure::new(
            &format!("thornton-{name}-velocity"),
            &format!("Thornton oblique impact, e = {e}: rebound surface velocity"),
            "psi",
            "V",
        );
        let mut f_w = Figure::new(
            &format!("thornton-{name}-spin"),
            &format!("Thornton oblique impact, e = {e}: rebound spin"),
            "psi",
            "W",
        );
        for (model, tangential) in TANGENTIAL {
            let (mut p_v, mut p_w) = (Vec::new(), Vec::new());
            for &a in &angles {
                let (s, c) = a.to_radians().sin_cos();
                let Some(i) = oblique(&base, tangential, (5.0 * s, 5.0 * c), 0.0) else {
                    r.missing(format!("{model}, {a} deg"), NO_CONTACT);
                    continue;
                };
                let (v, w) = (i.velocity[0], i.angular_velocity[0].z);
                let vn = 5.0 * c;
                let psi = 2.0 * a.to_radians().tan() / (mu * (1.0 + e));
                let big_v = 2.0 * (v.x + radius * w) / (mu * (1.0 + e) * vn);
                let big_w = 2.0 * radius * w / (mu * (1.0 + e) * vn);
                p_v.push((psi, big_v));
                p_w.push((psi, big_w));
                if psi >= 20.0 {
                    let label = format!("e = {e}, {model}, psi = {psi:.1}");
                    r.check(Check::new(
                        format!("{label}: V"),
                        psi - 7.0,
                        big_v,
                        Tolerance::Absolute(0.1),
                        "sliding asymptote psi - 7 (chung_ooi.toml)",
                    ));
                    r.check(Check::new(
                        format!("{label}: W"),
                        -5.0,
                        big_w,
                        Tolerance::Relative(1e-2),
                        "sliding asymptote -5 (chung_ooi.toml)",
                    ));
                }
            }
            f_v.series.push(Series::new(model, p_v, Style::Line));
            f_w.series.push(Series::new(model, p_w, Style::Line));
        }
        f_v.series.push(Series::new(
            "psi - 7",
            vec![(7.0, 0.0), (200.0, 193.0)],
            Style::Dashed,
        ));
        f_w.series.push(Series::new(
            "-5",
            vec![(0.0, -5.0), (200.0, -5.0)],
            Style::Dashed,
        ));
        f_v.log_x = true;
        f_w.log_x = true;
        r.figures.extend([f_v, f_w]);
    }
    r
}

/// History corrections compared on a rolling sphere and a pile.
pub fn history(effort: Effort) -> CaseResult {
    let mut r = CaseResult::new(
        "history",
        "Tangential history: vector, scalar, uncorrected and no correction",
        "(a) A sphere rolling round the inside of a slowly turning cylinder without gravity: the wall \
         holds it on a circle, so the contact normal turns continuously. The vector correction \
         (Eqs. 11-12) must keep d_t perpendicular to n to round-off (checked: the largest |d_t . n|/|d_t| \
         over the run below 1e-12); without it the spring tilts out of the tangent plane. (b) 60 beads \
         poured into a box: the pile's final height and kinetic energy for each history model, to show how \
         much (or little) the correction changes a multi-contact system.",
    );
    let histories = [
        ("vector", "vector"),
        ("scalar", "scalar"),
        ("uncorrected", "uncorrected"),
        ("none", "none"),
    ];
    let base = case_file!("history-cylinder.toml");
    let steps = match effort {
        Effort::Quick => 50_000,
        Effort::Full => base.steps() as usize,
    };
    let mut f_tilt = Figure::new(
        "history-tilt",
        "Rolling in a cylinder: tilt of the stored displacement out of the tangent plane",
        "time (s)",
        "|d_t . n| / |d_t|",
    );
    f_tilt.log_y = true;
    let mut f_spin = Figure::new(
        "history-spin",
        "Rolling in a cylinder: spin of the sphere",
        "time (s)",
        "w_z (rad/s)",
    );
    for (name, kind) in histories {
        let mut scene = base.clone();
        select(&mut scene, Axis::History, kind);
        let mut sim = match scene.simulation() {
            Ok(sim) => sim,
            Err(e) => {
                r.missing(name, e.to_string());
                continue;
            }
        };
        let (mut worst, mut tilt, mut spin) = (0.0f64, Vec::new(), Vec::new());
        for step in 0..steps {
            sim.step();
            let stored = sim.stored_displacements();
            let x = sim.particles().position[0];
            for s in stored.iter().filter(|s| s.wall.is_some()) {
                let d = s.displacement;
                if d.length() > 0.0 {
                    // The normal of the cylinder contact is radial.
                    let n = Vec3::new(x.x, x.y, 0.0).normalize();
                    let t = d.dot(n).abs() / d.length();
                    worst = worst.max(t);
                    if step % 200 == 0 {
                        tilt.push((sim.time(), t.max(1e-17)));
                    }
                }
            }
            if step % 200 == 0 {
                spin.push((sim.time(), sim.particles().angular_velocity[0].z));
            }
        }
        if kind == "vector" {
            r.check(Check::new(
                "vector correction: max |d_t . n|/|d_t|",
                1e-12,
                worst,
                Tolerance::AtMost,
                "Eq. 12 projects d_t onto the tangent plane every step: only round-off remains",
            ));
        }
        if kind == "uncorrected" {
            r.check(Check::new(
                "uncorrected: the spring leaves the tangent plane",
                1e-6,
                worst,
                Tolerance::AtLeast,
                "without Eq. 12 the normal turns away from the stored displacement",
            ));
        }
        if kind != "none" {
            f_tilt.series.push(Series::new(name, tilt, Style::Line));
        }
        f_spin.series.push(Series::new(name, spin, Style::Line));
    }
    // The pile.
    let pile = case_file!("history-pile.toml");
    let mut f_pile = Figure::new(
        "history-pile",
        "Pile of 60 beads: kinetic energy while settling",
        "time (s)",
        "kinetic energy (J)",
    );
    f_pile.log_y = true;
    let mut heights = Vec::new();
    for (name, kind) in histories {
        let mut scene = pile.clone();
        select(&mut scene, Axis::History, kind);
        let mut sim = match scene.simulation() {
            Ok(sim) => sim,
            Err(e) => {
                r.missing(name, e.to_string());
                continue;
            }
        };
        let mut ke = Vec::new();
        let steps = match effort {
            Effort::Quick => 30_000,
            Effort::Full => scene.steps() as usize,
        };
        for step in 0..steps {
            sim.step();
            if step % 500 == 0 {
                ke.push((sim.time(), sim.particles().kinetic_energy().max(1e-12)));
            }
        }
        let top = (0..sim.particles().len())
            .map(|i| sim.particles().position[i].y + sim.particles().radius[i])
            .fold(0.0, f64::max);
        heights.push(format!("{name}: height {top:.4} m"));
        f_pile.series.push(Series::new(name, ke, Style::Line));
    }
    r.description.push_str(&format!(
        " Pile heights at the end: {}.",
        heights.join(", ")
    ));
    r.figures.extend([f_tilt, f_spin, f_pile]);
    r
}

/// Integrator convergence on the undamped Hertz impact (Chung & Ooi test 1 glass).
pub fn convergence(_effort: Effort) -> CaseResult {
    let mut r = CaseResult::new(
        "convergence",
        "Integrator convergence on the undamped Hertz impact",
        "Chung & Ooi test 1 (glass), e = 1, started touching so that every run enters and leaves the \
         contact at the same phase of a step, at dt = t_c/25 .. t_c/400. The errors of the rebound speed \
         and of the contact time against theory (e = 1, t_c of chung_ooi.toml) give fitted orders: forward \
         Euler must be first order, velocity Verlet second (contact time) and of order 3.5 in the rebound \
         speed (the time-symmetric scheme's error comes only from leaving the contact, where the Hertz \
         potential ~ dn^(5/2) is not smooth: 1 + 5/2). \
         Symplectic Euler's positions are those of leapfrog, so it shows second order too. Orders are \
         asymptotic, so they are checked within 0.25.",
    );
    let reference = reference();
    let t1 = reference_case(&reference, "chung_ooi_t1_glass");
    let base = case_file!("t1-glass.toml");
    // The exact Hertz contact time from the dimensionless ODE (to ~1e-9): the reference's
    // 6-digit value would limit the finest steps' errors.
    let (r_eff, m_eff, v) = contact_of(&base);
    let k_h = 4.0 / 3.0 * number(&t1, "expected.E_star") * r_eff.sqrt();
    let x0 = (m_eff * v * v / k_h).powf(0.4);
    let t_c = hertz_dimensionless().0 * x0 / v;
    r.check(Check::new(
        "Hertz contact time from the ODE (s)",
        number(&t1, "expected.contact_time"),
        t_c,
        Tolerance::Relative(2e-6),
        "chung_ooi.toml (6 digits)",
    ));
    let dts: Vec<f64> = [25.0, 50.0, 100.0, 200.0, 400.0]
        .iter()
        .map(|n| t_c / n)
        .collect();
    let mut f_e = Figure::new(
        "convergence-rebound",
        "Convergence: rebound speed error",
        "dt (s)",
        "|e - 1|",
    )
    .log_log();
    let mut f_t = Figure::new(
        "convergence-contact-time",
        "Convergence: contact time error",
        "dt (s)",
        "|t_c / t_c(Hertz) - 1|",
    )
    .log_log();
    for (name, integrator) in [
        ("forward Euler", Integrator::ForwardEuler),
        ("symplectic Euler", Integrator::SymplecticEuler),
        ("velocity Verlet", Integrator::VelocityVerlet),
    ] {
        let (mut pe, mut pt) = (Vec::new(), Vec::new());
        for &dt in &dts {
            let mut scene = base.clone();
            scene.integrator = integrator;
            scene.dt = dt;
            scene.particles[0].position.x = -0.01;
            scene.particles[1].position.x = 0.01;
            let Some(i) = run_impact(&scene, 1_000_000) else {
                r.missing(format!("{name} at dt = {dt:e}"), NO_CONTACT);
                continue;
            };
            pe.push((dt, (i.velocity[1].x - i.velocity[0].x).abs() / 20.0 - 1.0));
            pt.push((dt, (i.contact_time / t_c - 1.0).abs()));
        }
        let pe: Vec<(f64, f64)> = pe.into_iter().map(|(d, e)| (d, e.abs())).collect();
        // Fit over the three finest steps.
        let order = |p: &[(f64, f64)]| {
            let n = p.len();
            if n < 3 {
                return f64::NAN;
            }
            0.5 * ((p[n - 3].1 / p[n - 2].1).log2() + (p[n - 2].1 / p[n - 1].1).log2())
        };
        let (oe, ot) = (order(&pe), order(&pt));
        match integrator {
            Integrator::ForwardEuler => {
                r.check(Check::new(
                    "forward Euler: order (rebound speed)",
                    1.0,
                    oe,
                    Tolerance::Absolute(0.25),
                    "first-order scheme",
                ));
                r.check(Check::new(
                    "forward Euler: order (contact time)",
                    1.0,
                    ot,
                    Tolerance::Absolute(0.25),
                    "first-order scheme",
                ));
            }
            Integrator::VelocityVerlet => {
                r.check(Check::new(
                    "velocity Verlet: order (contact time)",
                    2.0,
                    ot,
                    Tolerance::Absolute(0.25),
                    "second-order scheme",
                ));
                r.check(Check::new(
                    "velocity Verlet: order (rebound speed)",
                    3.5,
                    oe,
                    Tolerance::Absolute(0.25),
                    "order 1 + 5/2: the time-symmetric scheme keeps a modified energy equal to the energy outside the contact, so the rebound speed errs only through the step that leaves it, where the Hertz potential ~ dn^(5/2) is not smooth (a linear spring, potential ~ dn^2, gives 3.00 in the same set-up); fit over the three finest steps",
                ));
            }
            Integrator::SymplecticEuler => {
                r.check(Check::new(
                    "symplectic Euler: order (contact time)",
                    2.0,
                    ot,
                    Tolerance::Absolute(0.25),
                    "leapfrog positions",
                ));
            }
        }
        f_e.series.push(Series::new(name, pe, Style::Line));
        f_t.series.push(Series::new(name, pt, Style::Line));
    }
    // The same with a linear spring of the same contact time: the potential ~ dn^2, so the
    // rebound speed's order is 1 + 2 (the theory behind velocity Verlet's 3.5 above).
    let mut pl = Vec::new();
    for &dt in &dts {
        let mut scene = base.clone();
        select_normal(&mut scene, "lsd");
        scene.model.keys.set_choice("damping", "exact");
        scene.model.keys.set_number(
            "normal_stiffness",
            m_eff * (std::f64::consts::PI / t_c).powi(2),
        );
        scene.integrator = Integrator::VelocityVerlet;
        scene.dt = dt;
        scene.particles[0].position.x = -0.01;
        scene.particles[1].position.x = 0.01;
        let Some(i) = run_impact(&scene, 1_000_000) else {
            r.missing(
                format!("velocity Verlet, linear spring, at dt = {dt:e}"),
                NO_CONTACT,
            );
            continue;
        };
        pl.push((
            dt,
            ((i.velocity[1].x - i.velocity[0].x).abs() / 20.0 - 1.0).abs(),
        ));
    }
    let n = pl.len();
    let order = if n < 3 {
        f64::NAN
    } else {
        0.5 * ((pl[n - 3].1 / pl[n - 2].1).log2() + (pl[n - 2].1 / pl[n - 1].1).log2())
    };
    r.check(Check::new(
        "velocity Verlet, linear spring: order (rebound speed)",
        3.0,
        order,
        Tolerance::Absolute(0.05),
        "order 1 + 2 (potential ~ dn^2, as the Hertz case's 1 + 5/2); the fit's orders are 2.99-3.00 over these steps",
    ));
    f_e.series.push(Series::new(
        "velocity Verlet, linear spring",
        pl,
        Style::Line,
    ));
    r.figures.extend([f_e, f_t]);
    r
}

/// Energy drift of an elastic bouncing sphere over 1000 bounces.
pub fn energy(effort: Effort) -> CaseResult {
    let mut r = CaseResult::new(
        "energy",
        "Energy drift of an elastic sphere bouncing 1000 times",
        "A sphere (R = 10 mm, E = 0.1 GPa) dropped 10 mm onto a rigid plane, e = 1, no friction, \
         dt = t_c/38. The mechanical energy m g y + m v^2/2 (elastic energy is zero between bounces) is \
         recorded at each apex. Velocity Verlet is symplectic: its energy error stays bounded (checked: \
         the largest deviation over 1000 bounces below 1e-3, about ten times the error of one bounce at \
         this resolution). Forward Euler adds energy at every bounce, symplectic Euler does not.",
    );
    let base = case_file!("bounce.toml");
    let bounces = match effort {
        Effort::Quick => 200,
        Effort::Full => 1000,
    };
    let mut fig = Figure::new(
        "energy-drift",
        "Elastic bouncing sphere: energy against bounce number",
        "bounce",
        "E / E0 - 1",
    );
    for (name, integrator) in [
        ("forward Euler", Integrator::ForwardEuler),
        ("symplectic Euler", Integrator::SymplecticEuler),
        ("velocity Verlet", Integrator::VelocityVerlet),
    ] {
        let mut scene = base.clone();
        scene.integrator = integrator;
        let mut sim = match scene.simulation() {
            Ok(sim) => sim,
            Err(e) => {
                r.missing(name, e.to_string());
                continue;
            }
        };
        let g = 9.81;
        let m = sim.particles().mass[0];
        let energy = |s: &tumble::api::Simulation| {
            let p = s.particles();
            m * g * p.position[0].y + 0.5 * m * p.velocity[0].length_squared()
        };
        let e0 = energy(&sim);
        let mut points = Vec::new();
        let (mut count, mut was_touching, mut worst) = (0, false, 0.0f64);
        let mut steps = 0u64;
        while count < bounces && steps < 50_000_000 {
            sim.step();
            steps += 1;
            let touching = sim.contact_stats().total() > 0;
            if was_touching && !touching {
                count += 1;
                let dev = energy(&sim) / e0 - 1.0;
                worst = worst.max(dev.abs());
                if count % 5 == 0 || count < 10 {
                    points.push((count as f64, dev));
                }
                // Forward Euler's growth would eventually bounce the sphere out of reach of a
                // finite test: stop once the energy doubled.
                if dev > 1.0 {
                    break;
                }
            }
            was_touching = touching;
        }
        if integrator == Integrator::VelocityVerlet {
            r.check(Check::new(
                format!("velocity Verlet: max |E/E0 - 1| over {bounces} bounces"),
                1e-3,
                worst,
                Tolerance::AtMost,
                "symplectic: bounded energy error",
            ));
            r.check(Check::new(
                "velocity Verlet: bounces completed",
                bounces as f64,
                count as f64,
                Tolerance::AtLeast,
                "the run must reach every bounce",
            ));
        }
        if integrator == Integrator::ForwardEuler {
            r.check(Check::new(
                "forward Euler: energy gained (|E/E0 - 1|)",
                1e-2,
                worst,
                Tolerance::AtLeast,
                "forward Euler adds energy to an undamped contact (SPEC section 6)",
            ));
        }
        fig.series.push(Series::new(name, points, Style::Line));
    }
    r.figures.push(fig);
    r
}

/// Hard cases for numerical stability.
pub fn hard(effort: Effort) -> CaseResult {
    let mut r = CaseResult::new(
        "hard",
        "Hard cases for numerical stability",
        "Each ends with a verdict, never NaN or a panic: a column of 2000 beads settling; stiff glass \
         (55 GPa) colliding at 10 m/s; polydisperse beads (radius ratio 1:5); a bead thrown at a thin \
         (zero-thickness mesh) wall at 20 m/s; a drum at 2.5 times its critical speed; a dt just above \
         the stable limit, refused by validation, then forced through with allow_large_dt and stopped as a \
         blow-up.",
    );
    // 1. The column.
    let column = case_file!("hard-column.toml");
    let (ke, overlap, healthy) = settle(
        &column,
        match effort {
            Effort::Quick => (0.3 / column.dt) as usize,
            Effort::Full => column.steps() as usize,
        },
    );
    r.check(Check::new(
        "column: largest overlap / radius at the end",
        0.01,
        overlap,
        Tolerance::AtMost,
        "the issue's bound",
    ));
    r.check(Check::new(
        "column: final / peak kinetic energy",
        0.01,
        ke,
        Tolerance::AtMost,
        "the column must settle (energy decays)",
    ));
    r.check(Check::new(
        "column: run healthy (1 = no NaN, no escape)",
        1.0,
        healthy,
        Tolerance::AtLeast,
        "no blow-up",
    ));
    // 2. Stiff glass.
    let stiff = case_file!("hard-stiff.toml");
    let (r_eff, m_eff, v) = contact_of(&stiff);
    let e_star =
        tumble::api::material::effective_youngs_modulus(&stiff.materials[0], &stiff.materials[0]);
    if let Some(i) = run_impact(&stiff, 1_000_000) {
        let k_h = 4.0 / 3.0 * e_star * r_eff.sqrt();
        // Undamped Hertz overlap (m* v^2 / k_H * 5/4)^(2/5); damping (e = 0.972) lowers it by about
        // 1 - e, so 3% bounds the comparison.
        let dmax = (1.25 * m_eff * v * v / k_h).powf(0.4);
        r.check(Check::new(
            "stiff glass: max overlap (m)",
            dmax,
            i.max_overlap,
            Tolerance::Relative(3e-2),
            "Hertz theory, lowered by the e = 0.972 dashpot",
        ));
        let e_out = (i.velocity[1].x - i.velocity[0].x) / v;
        r.check(Check::new("stiff glass: restitution", 0.9722, e_out, Tolerance::Absolute(2e-3), "paper fit with clipping (tumble check's realised value is from theory: 0.972 -> 0.9722)"));
    } else {
        r.missing("stiff glass", NO_CONTACT);
    }
    // 3. Polydisperse.
    let poly = case_file!("hard-polydisperse.toml");
    let (ke, overlap, healthy) = settle(
        &poly,
        match effort {
            Effort::Quick => (0.15 / poly.dt) as usize,
            Effort::Full => poly.steps() as usize,
        },
    );
    r.check(Check::new(
        "polydisperse 1:5: largest overlap / smaller radius",
        0.01,
        overlap,
        Tolerance::AtMost,
        "bounded overlaps",
    ));
    r.check(Check::new(
        "polydisperse 1:5: run healthy",
        1.0,
        healthy,
        Tolerance::AtLeast,
        "no blow-up",
    ));
    r.check(Check::new(
        "polydisperse 1:5: final / peak kinetic energy",
        0.5,
        ke,
        Tolerance::AtMost,
        "settling under way",
    ));
    // 4. Tunnelling.
    let tunnel = case_file!("hard-tunnel.toml");
    if let Some(i) = run_impact(&tunnel, 100_000) {
        r.check(Check::new(
            "thin wall at the accepted dt: bounces back (v_z after, m/s)",
            0.0,
            i.velocity[0].z,
            Tolerance::AtLeast,
            "no tunnelling",
        ));
    } else {
        r.missing("thin wall at the accepted dt", NO_CONTACT);
    }
    let text =
        include_str!("../../../cases/verify/hard-tunnel.toml").replace("dt = 2e-7", "dt = 2e-4");
    let refused = tumble::api::load_str(&text, &super::case_path("hard-tunnel.toml"))
        .err()
        .is_some_and(|e| e.mentions("pass through a thin wall"));
    r.check(Check::new(
        "thin wall at a dt that would tunnel: refused (1 = yes)",
        1.0,
        refused as u8 as f64,
        Tolerance::AtLeast,
        "validation names the risk",
    ));
    // 5. Centrifuging.
    let drum = case_file!("hard-centrifuge.toml");
    if let Ok(mut sim) = drum.simulation() {
        for _ in 0..drum.steps() {
            sim.step();
        }
        let omega = sim.drive().map_or(f64::NAN, |r| r.omega);
        let shell = match &drum.walls[0].shape {
            tumble::api::wall::Shape::Cylinder(c) => c.radius,
            _ => f64::NAN,
        };
        let p = sim.particles();
        let near = (0..p.len())
            .filter(|&i| {
                let x = p.position[i];
                Vec3::new(x.x, x.y, 0.0).length() > shell - 4.0 * p.radius[i]
            })
            .count() as f64
            / p.len() as f64;
        let spin: f64 = (0..p.len())
            .map(|i| {
                let x = p.position[i];
                let rho2 = x.x * x.x + x.y * x.y;
                (x.x * p.velocity[i].y - x.y * p.velocity[i].x) / rho2
            })
            .sum::<f64>()
            / p.len() as f64;
        r.check(Check::new(
            "centrifuging: fraction of beads within 2 diameters of the shell",
            0.95,
            near,
            Tolerance::AtLeast,
            "above critical speed the bed is held on the wall",
        ));
        r.check(Check::new(
            "centrifuging: mean angular speed of the beads (rad/s)",
            omega,
            spin,
            Tolerance::Relative(5e-2),
            "carried round with the drum (5%: the beads still jostle)",
        ));
    } else {
        r.missing("centrifuging", "the scene's force laws did not build");
    }
    // 6. dt above the limit.
    let text = include_str!("../../../cases/verify/hard-large-dt.toml");
    let refusal = tumble::api::load_str(
        text,
        std::path::Path::new("cases/verify/hard-large-dt.toml"),
    )
    .err();
    let named = refusal.is_some_and(|e| e.mentions("Rayleigh time") && e.mentions("contact time"));
    r.check(Check::new(
        "dt above the limit: refused with t_R and t_c (1 = yes)",
        1.0,
        named as u8 as f64,
        Tolerance::AtLeast,
        "SPEC section 6",
    ));
    let forced = text.replace("dt = 2.2e-5", "dt = 2e-4\nallow_large_dt = true");
    let stopped = match tumble::api::load_str(
        &forced,
        std::path::Path::new("cases/verify/hard-large-dt.toml"),
    ) {
        Ok(scene) => {
            let dir =
                std::env::temp_dir().join(format!("tumble-verify-blowup-{}", std::process::id()));
            let outcome = tumble::api::run(&scene, &dir, 1, |_| {});
            let kept = dir.join("final.csv").exists();
            let _ = std::fs::remove_dir_all(&dir);
            matches!(
                outcome,
                Err(tumble::api::RunError::Overlap { .. }
                    | tumble::api::RunError::NonFinite { .. }
                    | tumble::api::RunError::Escaped { .. })
            ) && kept
        }
        Err(_) => false,
    };
    r.check(Check::new(
        "dt forced through: blow-up stopped with the last state kept (1 = yes)",
        1.0,
        stopped as u8 as f64,
        Tolerance::AtLeast,
        "detected, not NaN",
    ));
    r
}

/// Runs a settling scene: `(final / peak kinetic energy, largest final overlap ratio, healthy)`.
fn settle(scene: &Scene, steps: usize) -> (f64, f64, f64) {
    let Ok(mut sim) = scene.simulation() else {
        return (f64::NAN, f64::NAN, 0.0);
    };
    let mut peak = 0.0f64;
    let mut healthy = 1.0;
    for step in 0..steps {
        sim.step();
        if step % 1000 == 0 {
            peak = peak.max(sim.particles().kinetic_energy());
            if sim.check_health().is_err() {
                healthy = 0.0;
                break;
            }
        }
    }
    let ke = sim.particles().kinetic_energy() / peak.max(1e-300);
    (ke, sim.contact_stats().max_overlap_ratio, healthy)
}
