//! Oblique impacts in the range where the rebound depends on the tangential law: stick and
//! micro-slip (Chung & Ooi test 4 below 45 degrees), checked against a second implementation
//! of the same equations ([`super::oblique`]: an RK4 integration written apart from the
//! kernel) and, for linear springs held in stick, against the closed form of the tangential
//! oscillator.

use super::cases::{oblique_impact, select_part, t4_scene};
use super::oblique::{Impact as Reference, Law, Normal, Rebound};
use super::sphere_pair::SpherePair;
use super::{CaseResult, Check, Effort, NO_CONTACT, Tolerance};
use tumble::Vec3;
use tumble::api::Scene;
use tumble::api::contact::part::Axis;
use tumble::api::plot::{Figure, Series, Style};

/// `E*` and `G*` of spheres of `(E, nu)` (SPEC section 2: `1/E* = sum (1 - nu^2)/E`,
/// `1/G* = sum 2 (2 - nu)(1 + nu)/E`; a rigid plane adds nothing).
fn moduli(spheres: &[(f64, f64)]) -> (f64, f64) {
    let e: f64 = spheres.iter().map(|(e, nu)| (1.0 - nu * nu) / e).sum();
    let g: f64 = spheres
        .iter()
        .map(|(e, nu)| 2.0 * (2.0 - nu) * (1.0 + nu) / e)
        .sum();
    (1.0 / e, 1.0 / g)
}

/// The reference impact of the t4 scene `base` with tangential law `tangential` at the
/// incident angle `angle` (degrees) and 3.9 m/s.
fn reference(base: &Scene, tangential: &str, angle: f64) -> Reference {
    let restitution: f64 = 0.98;
    let l = restitution.ln();
    // SPEC section 3: the exact Tsuji coefficient (the case's damping = "exact").
    let beta = -(5.0f64).sqrt() * l / (l * l + std::f64::consts::PI.powi(2)).sqrt();
    let (s, c) = angle.to_radians().sin_cos();
    sphere_on_plane(
        base,
        tangential,
        (restitution, beta, 0.092),
        (3.9 * s, 3.9 * c, 0.0),
    )
}

/// `(R, m)` of each sphere of the scene.
fn spheres(base: &Scene) -> Vec<(f64, f64)> {
    base.particles
        .iter()
        .map(|p| {
            let rho = base.materials[p.material as usize]
                .density
                .unwrap_or(f64::NAN);
            (
                p.radius,
                rho * 4.0 / 3.0 * std::f64::consts::PI * p.radius.powi(3),
            )
        })
        .collect()
}

/// The reference impact of the one-sphere scene `base` on its plane with tangential law
/// `tangential`, the pair's restitution, the Tsuji coefficient `beta` of its normal law and
/// friction, at `(v_x, v_n, w_z)`. With a second sphere in the scene, its contact law: `R*`,
/// `m*` and the moduli of both.
fn sphere_on_plane(
    base: &Scene,
    tangential: &str,
    (restitution, beta, mu): (f64, f64, f64),
    (vx, vn, w): (f64, f64, f64),
) -> Reference {
    let sizes = spheres(base);
    let elastic: Vec<(f64, f64)> = base
        .particles
        .iter()
        .map(|p| &base.materials[p.material as usize])
        .map(|m| (m.youngs_modulus.unwrap_or(f64::NAN), m.poisson))
        .collect();
    let nu = elastic[0].1;
    let (e_star, g_star) = moduli(&elastic);
    let series = |x: f64, y: f64| x * y / (x + y);
    let (r_eff, m) = match sizes[..] {
        [(r1, m1), (r2, m2)] => (series(r1, r2), series(m1, m2)),
        _ => sizes[0],
    };
    let r = sizes[0].0;
    let l = restitution.ln();
    let law = match tangential {
        "ddt" => Law::DiRenzo { g_star, eta_t: 0.0 },
        "ltht" => Law::Langston { nu, eta_t: 0.0 },
        "zzyt" => Law::ZhengZhuYu { nu, tau: 0.0 },
        "mindlin" => Law::Mindlin {
            g_star,
            beta: -l / (l * l + std::f64::consts::PI.powi(2)).sqrt(),
        },
        _ => Law::Linear {
            // As the t4 case's LSD: 0.8235 of the Hertz secant stiffness at 1e-3 R.
            k_t: 0.8235 * 4.0 / 3.0 * e_star * r.sqrt() * (1e-3 * r).sqrt(),
            eta_t: 0.0,
        },
    };
    Reference {
        radius: r_eff,
        mass: m,
        normal: Normal::Tsuji {
            k_h: 4.0 / 3.0 * e_star * r_eff.sqrt(),
            beta,
        },
        law,
        mu,
        vx,
        vn,
        w,
    }
}

/// The tangential laws checked, with the names of the report.
const LAWS: [(&str, &str); 5] = [
    ("DDt", "ddt"),
    ("LTHt", "ltht"),
    ("ZZYt", "zzyt"),
    ("LSD", "lsd"),
    ("Mindlin", "mindlin"),
];

/// Chung & Ooi test 4 at 5-40 degrees against the reference ODE, and the tangential
/// oscillator.
pub fn microslip(effort: Effort) -> CaseResult {
    let mut r = CaseResult::new(
        "microslip",
        "Stick and micro-slip: oblique impacts below the sliding limit",
        "The setting of Chung & Ooi test 4 (Al oxide and Al alloy spheres, R = 2.5 mm, on a rigid \
         plane at 3.9 m/s, e = 0.98, mu = 0.092) below 45 degrees, where the contact sticks or \
         slips in part and the rebound depends on the tangential law, so that the rigid-body \
         sliding limits do not apply. Expected values: a second implementation of the same \
         equations (cli/src/verify/oblique.rs: the sphere-plane impact in its plane of motion, \
         integrated by RK4 at a tenth of the DEM step and written apart from the kernel and the \
         contact parts), for every tangential law with the vector history. The tolerance is \
         the DEM's own discretisation error: velocity Verlet is first order where the contact \
         passes from stick to slip, and the difference falls with dt (checked below). And for \
         linear springs held in stick (friction 1e6), the closed form of the tangential \
         oscillator: the contact point's tangential velocity after the contact is \
         v_t0 cos(pi sqrt((k_t/k_n)(1 + 1/kappa))), kappa = 2/5. And Chung & Ooi test 6 (Al \
         alloy and nylon, R = 0.1 m, spinning at 0.3-8 rad/s, dropped at 0.2 m/s, e = 0.5, \
         mu = 0.4) below its sliding range, x = 3.5 mu (1 + e) v_n/(R w0) > 0.5, and test 8 \
         (the same against a free sphere of R = 0.5 m, 1000 times as dense: reference \
         cli/src/verify/sphere_pair.rs, the two spheres' impact with the normal turning as they \
         roll on each other, branch lengths R - dn/2), Chung & Ooi \
         test 5 below its sliding asymptote (psi1 < 8) and Thornton et al.'s impacts below \
         theirs (psi < 20, e = 0.5 and 0.9), against the same reference for the Table 2 laws. \
         With the strong Tsuji dashpot (e = 0.5) velocity Verlet converges at first order (its \
         difference to the reference halves with dt), so these tolerances are each side's \
         Richardson error estimate. Mindlin is checked in test 5 only (e = 1: no tangential \
         dashpot): with e = 0.5 or 0.9 its dashpot acts up to the Coulomb limit, the RK4 \
         reference then switches between stick and slip within its stages and does not \
         converge (test 6 at w0 = 4 rad/s: its v_x' wanders by 1e-5 over four halvings of its \
         step while the DEM converges to the sliding value).",
    );
    let angles: Vec<f64> = match effort {
        Effort::Quick => vec![10.0, 30.0],
        Effort::Full => (1..=8).map(|k| 5.0 * k as f64).collect(),
    };
    let mut fig = Figure::new(
        "microslip-et",
        "Stick and micro-slip: tangential restitution, DEM and reference (Al oxide)",
        "incident angle (deg)",
        "e_t = v_x' / v_x",
    );
    let mut reference_points = Vec::new();
    for material in ["Al oxide", "Al alloy"] {
        let base = t4_scene(material);
        let radius = base.particles[0].radius;
        for (name, law) in LAWS {
            let (mut dem, mut refs) = (Vec::new(), Vec::new());
            for &a in &angles {
                let label = format!("{material}, {name}, {a} deg");
                let (s, c) = a.to_radians().sin_cos();
                // Touching at t = 0, as the reference starts: the contact begins on a step,
                // so that the DEM's tangential oscillation is not shifted by a fraction of one.
                let mut touching = base.clone();
                touching.particles[0].position.y = radius;
                let Some(i) = oblique_impact(&touching, law, (3.9 * s, 3.9 * c), 0.0) else {
                    r.missing(label, NO_CONTACT);
                    continue;
                };
                let Some(x) = reference(&base, law, a).rebound(base.dt / 10.0, 100_000_000) else {
                    r.missing(label, "the reference impact did not end");
                    continue;
                };
                let rebound = (i.velocity[0], i.angular_velocity[0].z);
                compare(&mut r, &label, radius, rebound, x, law == "mindlin");
                dem.push((a, i.velocity[0].x / (3.9 * s)));
                refs.push((a, x.vx / (3.9 * s)));
            }
            if material == "Al oxide" {
                fig.series
                    .push(Series::new(format!("{name} (DEM)"), dem, Style::Line));
                reference_points.extend(refs);
            }
        }
    }
    fig.series.push(Series::new(
        "reference ODE (each law)",
        reference_points,
        Style::Points,
    ));
    r.figures.push(fig);
    oscillator(&mut r);
    spin(&mut r, effort);
    constant_normal(&mut r, effort);
    thornton(&mut r, effort);
    r
}

/// A rebound `(v_x', R w')`.
type Out = (f64, f64);

/// One impact of a sweep: its label, the incident `(v_x, v_n, w_z)`, and the abscissa of the
/// figure.
struct Incidence {
    label: String,
    motion: (f64, f64, f64),
    x: f64,
}

/// A sweep of one-sphere-on-a-plane impacts against the reference: the scene, its pair's
/// restitution and friction, and the figure's ordinate from the rebound `(v_x', R w')`, the
/// incidence and `norm`.
struct Sweep<'a> {
    scene: &'a Scene,
    /// The tangential laws checked.
    laws: &'a [(&'a str, &'a str)],
    restitution: f64,
    mu: f64,
    ordinate: fn(Out, (f64, f64, f64), f64) -> f64,
    norm: f64,
}

impl Sweep<'_> {
    /// Checks the DEM's `(v_x', R w')` of each incidence against the reference for each Table 2
    /// law, and returns the figure's series (DEM lines and reference points), if `plot`.
    fn run(&self, r: &mut CaseResult, incidences: &[Incidence], plot: bool) -> Vec<Series> {
        let base = self.scene;
        // The Tsuji coefficient the case calibrated or took in closed form: the reference
        // takes the same equations with the same constants.
        let beta = base.laws.summaries[0].damping;
        let (mut series, mut reference_points) = (Vec::new(), Vec::new());
        for (name, law) in self.laws {
            let mut points = Vec::new();
            for inc in incidences {
                let label = format!("{}, {name}", inc.label);
                let Some((d, x)) = self.pair(law, inc.motion, beta) else {
                    r.missing(label, "no contact ended (DEM or reference)");
                    continue;
                };
                let scale = x[0].0.abs() + x[0].1.abs();
                // Each side's first-order error estimate (Richardson: twice its change when its
                // step is halved) and the stick-slip transitions' floor.
                let tolerance = |part: fn(Out) -> f64| {
                    2.0 * (part(d[0]) - part(d[1])).abs()
                        + 2.0 * (part(x[0]) - part(x[1])).abs()
                        + 2e-5 * scale
                };
                r.check(Check::new(
                    format!("{label}: v_x' (m/s)"),
                    x[0].0,
                    d[0].0,
                    Tolerance::Absolute(tolerance(|p| p.0)),
                    SWEEP_BASIS,
                ));
                r.check(Check::new(
                    format!("{label}: R w' (m/s)"),
                    x[0].1,
                    d[0].1,
                    Tolerance::Absolute(tolerance(|p| p.1)),
                    SWEEP_BASIS,
                ));
                points.push((inc.x, (self.ordinate)(d[0], inc.motion, self.norm)));
                reference_points.push((inc.x, (self.ordinate)(x[0], inc.motion, self.norm)));
            }
            // Undamped (the cases' eta_t = tau = 0), ZZYt is LTHt: one line for both.
            if *law != "zzyt" {
                let label = match *law {
                    "ltht" => "LTHt and ZZYt (DEM, the same undamped)".to_string(),
                    _ => format!("{name} (DEM)"),
                };
                series.push(Series::new(label, points, Style::Line));
            }
        }
        series.push(Series::new(
            "reference ODE (each law)",
            reference_points,
            Style::Points,
        ));
        if plot { series } else { Vec::new() }
    }

    /// The DEM's rebound `(v_x', R w')` at dt and dt/2 (the contact starting on a step), and
    /// the reference's at dt/10 and dt/20.
    fn pair(
        &self,
        law: &str,
        (vx, vn, w): (f64, f64, f64),
        beta: f64,
    ) -> Option<([Out; 2], [Out; 2])> {
        let base = self.scene;
        let radius = base.particles[0].radius;
        let mut touching = base.clone();
        touching.particles[0].position.y = radius;
        let mut half = touching.clone();
        half.dt /= 2.0;
        let run = |scene: &Scene| {
            oblique_impact(scene, law, (vx, vn), w)
                .map(|i| (i.velocity[0].x, radius * i.angular_velocity[0].z))
        };
        let reference = sphere_on_plane(base, law, (self.restitution, beta, self.mu), (vx, vn, w));
        // Against a second sphere of the scene: the two-sphere reference.
        let sizes = spheres(base);
        let rebound = |h: f64| {
            match sizes[..] {
                [a, b] => SpherePair {
                    contact: reference,
                    spheres: [a, b],
                    vx,
                    vn,
                    w,
                }
                .rebound(h, 100_000_000),
                _ => reference.rebound(h, 100_000_000),
            }
            .map(|x| (x.vx, radius * x.w))
        };
        Some((
            [run(&touching)?, run(&half)?],
            [rebound(base.dt / 10.0)?, rebound(base.dt / 20.0)?],
        ))
    }
}

/// Why the sweeps' checks have their tolerance.
const SWEEP_BASIS: &str = "reference ODE (cli/src/verify/oblique.rs, RK4 at dt/10); tolerance: \
     each side's first-order error estimate (Richardson: twice its change when its own step is \
     halved) plus 2e-5 of |v_x'| + R|w'| (the two discretisations of the stick-slip \
     transitions, 1.7e-5 in the test 4 sweep)";

/// Chung & Ooi tests 6 and 8 (a sphere spinning at `w0` dropped at 0.2 m/s on the plane, or on
/// a large free sphere, e = 0.5, mu = 0.4) below the sliding range,
/// `x = 3.5 mu (1 + e) v_n / (R w0) > 0.5`.
fn spin(r: &mut CaseResult, effort: Effort) {
    let spins: Vec<f64> = match effort {
        Effort::Quick => vec![1.0, 4.0],
        Effort::Full => vec![0.3, 0.6, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0],
    };
    let (mu, e, vn) = (0.4, 0.5, 0.2);
    let mut fig = Figure::new(
        "microslip-t6-beta",
        "Test 6 below the sliding range: tangential restitution at the contact (Al alloy)",
        "x = 3.5 mu (1+e) v_n/(R w0)",
        "beta = -(v_x' + R w')/(R w0)",
    );
    fig.log_x = true;
    let scenes = [
        (6, "Al alloy", super::cases::t6_scene("Al alloy")),
        (6, "nylon", super::cases::t6_scene("nylon")),
        (8, "Al alloy", super::cases::t8_scene("Al alloy")),
        (8, "nylon", super::cases::t8_scene("nylon")),
    ];
    for (test, material, scene) in scenes {
        let radius = scene.particles[0].radius;
        let incidences: Vec<Incidence> = spins
            .iter()
            .map(|&w0| Incidence {
                label: format!("test {test}, {material}, w0 = {w0} rad/s"),
                motion: (0.0, vn, w0),
                x: 3.5 * mu * (1.0 + e) * vn / (radius * w0),
            })
            .collect();
        let sweep = Sweep {
            scene: &scene,
            laws: &LAWS[..4],
            restitution: e,
            mu,
            ordinate: |(vx, rw), (_, _, w0), radius| -(vx + rw) / (radius * w0),
            norm: radius,
        };
        fig.series
            .extend(sweep.run(r, &incidences, test == 6 && material == "Al alloy"));
    }
    r.figures.push(fig);
}

/// Chung & Ooi test 5 (v_n = 5 m/s, v_t from 0.1 m/s, e = 1, mu = 0.3, R = 10 um) below the
/// sliding asymptote, `psi1 = v_t / (mu v_n) < 8`, for every law: with e = 1 Mindlin's
/// tangential dashpot is zero, and the reference converges for it too.
fn constant_normal(r: &mut CaseResult, effort: Effort) {
    let speeds: Vec<f64> = match effort {
        Effort::Quick => vec![1.5, 4.5],
        Effort::Full => vec![
            0.1, 0.3, 0.6, 0.9, 1.2, 1.5, 1.8, 2.25, 3.0, 3.75, 4.5, 5.25, 6.0, 7.5, 9.0, 10.5,
        ],
    };
    let (mu, vn) = (0.3, 5.0);
    let mut fig = Figure::new(
        "microslip-t5-psi2",
        "Test 5 below the sliding asymptote: normalised rebound angle (steel)",
        "psi1 = v_t/(mu v_n)",
        "psi2 = (v_t' + R w')/(mu v_n)",
    );
    for material in ["steel", "polyethylene"] {
        let scene = super::cases::t5_scene(material);
        let incidences: Vec<Incidence> = speeds
            .iter()
            .map(|&v| Incidence {
                label: format!("test 5, {material}, v_t = {v} m/s"),
                motion: (v, vn, 0.0),
                x: v / (mu * vn),
            })
            .collect();
        let sweep = Sweep {
            scene: &scene,
            laws: &LAWS,
            restitution: 1.0,
            mu,
            ordinate: |(vx, rw), (_, vn, _), mu| (vx + rw) / (mu * vn),
            norm: mu,
        };
        fig.series
            .extend(sweep.run(r, &incidences, material == "steel"));
    }
    r.figures.push(fig);
}

/// Thornton et al. (2013): a sphere on a plane at 5 m/s, e = 0.5 and 0.9, mu = 0.1, below the
/// sliding range, `psi = 2 tan(theta) / (mu (1 + e)) < 20`.
fn thornton(r: &mut CaseResult, effort: Effort) {
    let angles: Vec<f64> = match effort {
        Effort::Quick => vec![5.0, 20.0],
        Effort::Full => vec![
            1.0, 2.0, 3.0, 5.0, 7.5, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0,
        ],
    };
    let mu = 0.1;
    let mut fig = Figure::new(
        "microslip-thornton-v",
        "Thornton (2013) below the sliding range: rebound surface velocity (e = 0.5)",
        "psi = 2 tan(theta)/(mu (1+e))",
        "V = 2 v_cs'/(mu (1+e) v_n)",
    );
    for e in [0.5, 0.9] {
        let scene = super::cases::thornton_scene(e);
        let incidences: Vec<Incidence> = angles
            .iter()
            .map(|&a: &f64| {
                let (s, c) = a.to_radians().sin_cos();
                Incidence {
                    label: format!("Thornton, e = {e}, {a} deg"),
                    motion: (5.0 * s, 5.0 * c, 0.0),
                    x: 2.0 * a.to_radians().tan() / (mu * (1.0 + e)),
                }
            })
            .filter(|i| i.x < 20.0)
            .collect();
        let sweep = Sweep {
            scene: &scene,
            laws: &LAWS[..4],
            restitution: e,
            mu,
            ordinate: |(vx, rw), (_, vn, _), half| (vx + rw) / (half * vn),
            norm: mu * (1.0 + e) / 2.0,
        };
        fig.series.extend(sweep.run(r, &incidences, e == 0.5));
    }
    r.figures.push(fig);
}

/// The DEM's rebound against the reference: tangential velocity and spin relative to the
/// incident tangential speed (the spin as `R w`), normal velocity relative to itself.
fn compare(
    r: &mut CaseResult,
    label: &str,
    radius: f64,
    dem: (Vec3, f64),
    x: Rebound,
    dashpot: bool,
) {
    let (v, w) = dem;
    let scale = (x.vx.abs() + (radius * x.w).abs()).max(1e-300);
    // The DEM (velocity Verlet, 600 steps per contact, the contact starting on a step) and the
    // reference (RK4 at 6000 steps per contact, the Coulomb projection after each step)
    // discretise the non-smooth stick-slip transitions differently. Without a tangential
    // dashpot they agree to 1.7e-5 of the scale (at most, over 5-40 deg and both materials),
    // each moving by less than 1e-6 of it when its own step is halved: tolerance 5e-5. With
    // Mindlin's dashpot, active while the contact sticks, the DEM converges at first order
    // (the dashpot sees velocity Verlet's half-step velocity: 2.5e-5 of R w' per halving at
    // 5 deg) and the two agree to 2.3e-4 of the scale at 5 deg: tolerance 5e-4.
    let (tolerance, basis) = if dashpot {
        (
            5e-4,
            "reference ODE (cli/src/verify/oblique.rs, RK4 at dt/10); tolerance 5e-4 of |v_x'| + R|w'|: the DEM's first-order error with the dashpot in stick, and the two discretisations of the stick-slip transitions (measured 2.3e-4 at 5 deg)",
        )
    } else {
        (
            5e-5,
            "reference ODE (cli/src/verify/oblique.rs, RK4 at dt/10); tolerance 5e-5 of |v_x'| + R|w'|: the two discretisations of the stick-slip transitions agree to 1.7e-5 of it, each converged to 1e-6",
        )
    };
    r.check(Check::new(
        format!("{label}: v_x' (m/s)"),
        x.vx,
        v.x,
        Tolerance::Absolute(tolerance * scale),
        basis,
    ));
    r.check(Check::new(
        format!("{label}: R w' (m/s)"),
        radius * x.w,
        radius * w,
        Tolerance::Absolute(tolerance * scale),
        basis,
    ));
    r.check(Check::new(
        format!("{label}: v_y' (m/s)"),
        x.vy,
        v.y,
        Tolerance::Relative(1e-5),
        "reference ODE; tolerance 1e-5: the normal rebound is the same Hertz-Tsuji impact in both, measured to agree to 2.5e-6 (the DEM's contact starts between steps)",
    ));
}

/// Linear springs (normal and tangential), no damping, friction too high to slide: the
/// tangential oscillator's closed form, at three stiffness ratios.
fn oscillator(r: &mut CaseResult) {
    let base = t4_scene("Al oxide");
    let radius = base.particles[0].radius;
    let sphere = &base.materials[0];
    let m = sphere.density.unwrap_or(f64::NAN) * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    // k_n with dn_max = v_n / w_n = 5e-5 R (the lever R - dn is R to that), at 3.9 m/s.
    let k_n = m * (3.9f64 / (5e-5 * radius)).powi(2);
    for ratio in [0.2, 2.0 / 7.0, 0.8235] {
        let mut scene = base.clone();
        if let Err(e) = scene.model.select_normal("lsd") {
            r.missing(format!("oscillator, k_t/k_n = {ratio}"), e);
            continue;
        }
        select_part(&mut scene, Axis::Tangential, "lsd");
        scene.model.keys.set_number("normal_stiffness", k_n);
        scene
            .model
            .keys
            .set_number("tangential_stiffness", ratio * k_n);
        scene.model.clip_tensile = false;
        scene.model.keys.set_choice("damping", "exact");
        let n = scene.pair_uses.size();
        for (a, b) in (0..n).flat_map(|a| (0..n).map(move |b| (a, b))) {
            if let Some(mut p) = scene.pair_uses.get(a, b).clone() {
                p.keys.set_number("restitution", 1.0);
                p.keys.set_number("friction", 1e6);
                scene.pair_uses.set(a, b, Some(p));
            }
        }
        // The step: 2000 per contact, pi sqrt(m/k_n).
        scene.dt = std::f64::consts::PI * (m / k_n).sqrt() / 2000.0;
        let (vx, vn) = (0.3, 3.9);
        scene.particles[0].velocity = Vec3::new(vx, -vn, 0.0);
        let label = format!("oscillator, k_t/k_n = {ratio:.4}");
        let Some(i) = super::cases::impact_of(&scene) else {
            r.missing(label, NO_CONTACT);
            continue;
        };
        let v_t = i.velocity[0].x + radius * i.angular_velocity[0].z;
        let phase = std::f64::consts::PI * (ratio * (1.0 + 2.5)).sqrt();
        let expected = vx * phase.cos();
        // The contact begins and ends between steps: the oscillation's phase over the contact
        // is known to one step, w_t dt = phase / 2000, which moves v_t' by up to
        // vx |sin(phase)| phase / 2000; the lever R - dn differs from R by up to 5e-5, and it
        // enters the contact point's inertia squared (1/m + a^2/I): 1e-4.
        let tolerance = vx * (phase.sin().abs() * phase / 2000.0 + 1e-4);
        r.check(Check::new(
            format!("{label}: contact-point v_t' (m/s)"),
            expected,
            v_t,
            Tolerance::Absolute(tolerance),
            "closed form of the tangential oscillator v_t0 cos(pi sqrt((k_t/k_n)(1 + 1/kappa))); tolerance: one step of the oscillation's phase (the contact begins and ends between steps, 2000 per contact) and the lever R - dn (up to 5e-5 R, squared in the contact point's inertia: 1e-4)",
        ));
    }
}
