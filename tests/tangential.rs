//! Tangential contact laws against theory: Chung & Ooi test 7, the Coulomb limit, sliding
//! dissipation, elastic stick, momentum conservation and rolling on an incline.

mod common;
use common::*;
use tumble::Vec3;
use tumble::api::contact::axes::Tangential;
use tumble::api::contact::coulomb::slip_displacement_factor;
use tumble::api::contact::parts::*;
use tumble::api::contact::{Contact, ContactLaw, Laws, NormalLaw, State};

/// Every tangential law with the `[model]`/`[[pair]]` keys it needs for a Hertz normal law.
const TANGENTIAL: [(&str, &str); 5] = [
    ("lsd", "tangential_stiffness = 2.0e5"),
    ("ddt", ""),
    ("ltht", ""),
    ("zzyt", ""),
    ("mindlin", ""),
];

const HISTORIES: [&str; 4] = ["vector", "scalar", "uncorrected", "none"];

#[test]
fn chung_ooi_test_7_counter_spinning_spheres_keep_their_spin() {
    // chung_ooi.toml, chung_ooi_t7: the contact points co-move tangentially, so there is no
    // slip and no tangential force; spin and tangential velocity stay exactly as they were.
    let (e_mod, nu, rho) = (7.0e10, 0.33, 2700.0); // al_alloy
    let r = 0.10;
    let dt = 7.25648e-4 / 500.0;
    for omega in [0.174977, 2.0, 22.860105] {
        for (tangential, extra) in TANGENTIAL {
            let text = format!(
                "[simulation]\ndt = {dt:e}\nduration = 1\ngravity = [0, 0, 0]\n\n\
                 [model]\nnormal = \"ttin\"\ntangential = \"{tangential}\"\n{extra}\n\n{}{}\
                 [[particles]]\nmaterial = \"al\"\nradius = {r}\npositions = [[-0.1005, 0, 0], [0.1005, 0, 0]]\n\
                 velocities = [[0.2, 0, 0], [-0.2, 0, 0]]\nangular_velocities = [[0, 0, {omega}], [0, 0, {}]]\n",
                material("al", e_mod, nu, rho),
                pair("al", "al", 0.4, 0.5),
                -omega
            );
            let mut sim = scene(&text).simulation().unwrap();
            let i = measure_impact(&mut sim, 100_000);
            assert!(i.contact_time > 0.0);
            for (k, w) in i.angular_velocity_after.iter().enumerate() {
                let w0 = if k == 0 { omega } else { -omega };
                assert!(
                    (w.z - w0).abs() <= 1e-12 * omega,
                    "{tangential}: spin {w:?}"
                );
                assert_eq!((w.x, w.y), (0.0, 0.0));
            }
            let v = i.velocity_after;
            assert!(
                v.y.abs() < 1e-15 && v.z.abs() < 1e-15,
                "{tangential}: tangential velocity {v:?}"
            );
        }
    }
}

/// A sphere hitting the rigid plane y = 0 at `angle_deg` from the normal, as in Chung & Ooi
/// test 4 (al_oxide, R = 2.5 mm, 3.9 m/s, e = 0.98, mu = 0.092).
fn oblique_case(tangential: &str, extra: &str, history: &str, angle_deg: f64, dt: f64) -> String {
    let (s, c) = angle_deg.to_radians().sin_cos();
    let v = 3.9;
    format!(
        "[simulation]\ndt = {dt:e}\nduration = 1\ngravity = [0, 0, 0]\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"{tangential}\"\nhistory = \"{history}\"\n{extra}\n\n{}{}{}\
         [[wall]]\nname = \"plane\"\nkind = \"plane\"\nmaterial = \"rigid\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n\
         [[particles]]\nmaterial = \"oxide\"\nradius = 0.0025\npositions = [[0, 0.00251, 0]]\n\
         velocities = [[{}, {}, 0]]\n",
        material("oxide", 3.8e11, 0.23, 4000.0),
        rigid("rigid", 0.23),
        pair("oxide", "rigid", 0.092, 0.98),
        v * s,
        -v * c
    )
}

#[test]
fn coulomb_limit_is_never_exceeded() {
    // Eq. 7: |F_t| <= mu |F_n| at every step of every contact, for every tangential law and
    // history correction, in the micro-slip (10 deg) and gross-sliding (60 deg) ranges.
    let mu = 0.092;
    for (tangential, extra) in TANGENTIAL {
        for history in HISTORIES {
            for angle in [10.0, 60.0] {
                let mut sim = scene(&oblique_case(tangential, extra, history, angle, 2e-8))
                    .simulation()
                    .unwrap();
                let mut touched = false;
                for _ in 0..2000 {
                    sim.step();
                    let f = sim.particles().force[0];
                    if f.y != 0.0 {
                        touched = true;
                        let f_t = Vec3::new(f.x, 0.0, f.z).length();
                        assert!(
                            f_t <= mu * f.y.abs() * (1.0 + 1e-12),
                            "{tangential}/{history} at {angle} deg: |F_t| = {f_t}, mu |F_n| = {}",
                            mu * f.y.abs()
                        );
                    }
                }
                assert!(touched);
            }
        }
    }
}

#[test]
fn a_sliding_sphere_loses_two_sevenths_of_its_energy_and_rolls_at_five_sevenths() {
    // Rigid-body theory: a sphere launched sliding without spin on a plane under gravity
    // slows until it rolls; then v = 5/7 v0, w = v/R, and friction has dissipated
    // 2/7 of the initial kinetic energy (the normal contact starts at rest, at the Hertz
    // overlap). Tolerance 0.5%: the normal contact's small vertical oscillation and the
    // tangential spring's stored energy (of order (mu m g)^2 / k_t, about 1e-4 relative).
    let (r, rho, e_mod, nu) = (0.01, 2500.0, 1.0e8, 0.25);
    let m = tumble::api::material::sphere_mass(rho, r);
    let g = 9.81;
    let e_star = 1.0 / ((1.0 - nu * nu) / e_mod);
    let k_h = 4.0 / 3.0 * e_star * r.sqrt();
    let static_overlap = (m * g / k_h).powf(2.0 / 3.0);
    let v0 = 0.5;
    for (tangential, extra) in TANGENTIAL {
        let text = format!(
            "[simulation]\ndt = 2e-6\nduration = 1\ngravity = [0, -{g}, 0]\nallow_initial_overlap = true\n\n\
             [model]\nnormal = \"ttin\"\ntangential = \"{tangential}\"\n{extra}\n\n{}{}{}\
             [[wall]]\nname = \"floor\"\nkind = \"plane\"\nmaterial = \"rigid\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n\
             [[particles]]\nmaterial = \"b\"\nradius = {r}\npositions = [[0, {}, 0]]\nvelocities = [[{v0}, 0, 0]]\n",
            material("b", e_mod, nu, rho),
            rigid("rigid", 0.3),
            pair("b", "rigid", 0.3, 0.5),
            r - static_overlap
        );
        let mut sim = scene(&text).simulation().unwrap();
        // Sliding lasts 2 v0 / (7 mu g) = 0.049 s; run three times as long. Once rolling, the
        // undamped tangential spring oscillates (period about 2 ms for DDt, amplitude about 1%
        // of the slip speed scale mu m g / sqrt(k_t m)); v, w and the kinetic energy are
        // therefore averaged over the last 40 ms, about 18 periods.
        let mut last_vx = v0;
        let (mut v_sum, mut w_sum, mut ke_sum, mut n) = (0.0, 0.0, 0.0, 0.0);
        for step in 0..75_000 {
            sim.step();
            let p = sim.particles();
            let vx = p.velocity[0].x;
            if step < 20_000 {
                assert!(
                    vx <= last_vx + 1e-9,
                    "{tangential}: sliding must only slow the sphere"
                );
            }
            last_vx = vx;
            if step >= 55_000 {
                v_sum += vx;
                w_sum += p.angular_velocity[0].z;
                ke_sum += p.kinetic_energy();
                n += 1.0;
            }
        }
        let (v, w) = (v_sum / n, w_sum / n);
        assert!(
            (v / (5.0 / 7.0 * v0) - 1.0).abs() < 5e-3,
            "{tangential}: v = {v}"
        );
        assert!(
            (-w * r / v - 1.0).abs() < 5e-3,
            "{tangential}: rolling, w = {w}"
        );
        let ke0 = 0.5 * m * v0 * v0;
        let lost = 1.0 - ke_sum / n / ke0;
        assert!(
            (lost / (2.0 / 7.0) - 1.0).abs() < 5e-3,
            "{tangential}: lost {lost}"
        );
    }
}

#[test]
fn a_tangential_spring_in_stick_returns_the_energy_it_stored() {
    // A contact held at a fixed overlap is sheared to and fro along one tangent, staying
    // below the Coulomb limit: the spring is elastic, so the work done on it over a closed
    // cycle vanishes (trapezoidal rule: exact for a linear spring, O(dt^2) otherwise).
    let normal = NormalLaw {
        elastic: Hertz {
            k_factor: 4.0 / 3.0 * 1e9,
        },
        damping: TsujiDashpot { beta: 0.0 },
        clip_tensile: true,
    };
    let (dn, r_eff, m_eff, mu) = (1e-5, 0.005, 1e-3, 0.5);
    fn cycle<T: Tangential>(
        normal: NormalLaw<Hertz, TsujiDashpot>,
        tangential: T,
        dn: f64,
        r_eff: f64,
        m_eff: f64,
    ) -> (f64, f64) {
        let laws = Laws {
            normal,
            tangential,
            history: VectorCorrection,
            rolling: NoRolling,
            adhesion: NoAdhesion,
        };
        let steps = 20_000;
        let period = 1.0;
        let dt = period / steps as f64;
        let amplitude = 0.05 * dn; // micro-slip range d_t << mu dn
        let mut state = State::default();
        let (mut work, mut peak) = (0.0, 0.0);
        let mut prev_f = 0.0;
        for k in 0..steps {
            let t = (k as f64 + 0.5) * dt;
            let v = amplitude * std::f64::consts::TAU / period
                * (std::f64::consts::TAU * t / period).cos();
            let c = Contact {
                normal: Vec3::Y,
                overlap: dn,
                r_eff,
                m_eff,
                velocity: Vec3::new(v, 0.0, 0.0),
                normal_speed: 0.0,
                branch: (r_eff, r_eff),
                radii: (2.0 * r_eff, 2.0 * r_eff),
                masses: (2.0 * m_eff, 2.0 * m_eff),
                distance: 4.0 * r_eff - dn,
                spin: Vec3::ZERO,
                wall: false,
                dt,
            };
            let loads = laws.contact(&c, &mut state);
            // The spring displacement moved by v dt this step; force on the spring is -F_t.
            let f_now = -loads.force.x;
            work += 0.5 * (f_now + prev_f) * v * dt;
            prev_f = f_now;
            if k == steps / 4 {
                peak = work;
            }
        }
        (work, peak)
    }
    let micro_slip = slip_displacement_factor(0.25);
    let results = [
        (
            "lsd",
            cycle(
                normal,
                LinearTangential {
                    k_t: 2e5,
                    eta_t: 0.0,
                    mu,
                },
                dn,
                r_eff,
                m_eff,
            ),
        ),
        (
            "ddt",
            cycle(
                normal,
                DiRenzoDiMaio {
                    g_factor: 16.0 / 3.0 * 4e8,
                    eta_t: 0.0,
                    mu,
                },
                dn,
                r_eff,
                m_eff,
            ),
        ),
        (
            "ltht",
            cycle(
                normal,
                LangstonTuzunHeyes {
                    slip_factor: micro_slip,
                    eta_t: 0.0,
                    mu,
                },
                dn,
                r_eff,
                m_eff,
            ),
        ),
        (
            "zzyt",
            cycle(
                normal,
                ZhengZhuYuTangential {
                    slip_factor: micro_slip,
                    relaxation_time: 0.0,
                    mu,
                },
                dn,
                r_eff,
                m_eff,
            ),
        ),
        (
            "mindlin",
            cycle(
                normal,
                MindlinTangential {
                    g_factor: 8.0 * 4e8,
                    beta: 0.0,
                    mu,
                    liggghts: false,
                },
                dn,
                r_eff,
                m_eff,
            ),
        ),
    ];
    for (name, (work, peak)) in results {
        assert!(peak > 0.0, "{name}: the spring stores energy while loading");
        assert!(
            work.abs() < 1e-6 * peak,
            "{name}: cycle work {work} vs stored {peak}"
        );
    }
}

#[test]
fn particle_particle_contacts_conserve_momentum_to_round_off() {
    // Newton's third law in the kernel: forces are added to i and subtracted from j, so the
    // total momentum of an isolated frictional cloud changes only by round-off.
    let text = format!(
        "[simulation]\ndt = 2e-6\nduration = 1\ngravity = [0, 0, 0]\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n{}{}\
         [[particles]]\nmaterial = \"b\"\ncount = 150\nradius_range = [0.004, 0.006]\nvelocity = [0.3, -0.1, 0.2]\n\
         region = {{ kind = \"box\", min = [0, 0, 0], max = [0.1, 0.1, 0.1] }}\n\n\
         [[particles]]\nmaterial = \"b\"\ncount = 150\nradius = 0.005\nvelocity = [-0.5, 0.4, 0.0]\n\
         region = {{ kind = \"box\", min = [0, 0, 0], max = [0.1, 0.1, 0.1] }}\n",
        material("b", 1e8, 0.25, 2500.0),
        pair("b", "b", 0.5, 0.6)
    );
    let mut sim = scene(&text).simulation().unwrap();
    let p0 = sim.particles().momentum();
    let scale: f64 = (0..sim.particles().len())
        .map(|i| sim.particles().mass[i] * sim.particles().velocity[i].length())
        .sum();
    let mut contacts = 0;
    for _ in 0..20_000 {
        sim.step();
        contacts += sim.contact_stats().particle_particle;
    }
    assert!(contacts > 10_000, "the cloud must collide");
    let drift = (sim.particles().momentum() - p0).length();
    assert!(drift < 1e-13 * scale, "momentum drift {drift} of {scale}");
}

#[test]
fn a_sphere_rolls_down_a_20_degree_incline_at_five_sevenths_g_sin() {
    // Rolling without slip (mu = 0.5 > 2/7 tan 20 = 0.104): a = 5/7 g sin(20 deg). Gravity is
    // tilted instead of the plane. The tangential spring oscillates about its static load; a
    // least-squares fit of x(t) over 0.1 s (hundreds of periods) averages it out; 0.5% as the
    // issue asks.
    let theta = 20f64.to_radians();
    let g = 9.81;
    let (r, rho, e_mod, nu) = (0.01, 2500.0, 1.0e8, 0.25);
    let m = tumble::api::material::sphere_mass(rho, r);
    let k_h = 4.0 / 3.0 * (e_mod / (1.0 - nu * nu)) * r.sqrt();
    let overlap = (m * g * theta.cos() / k_h).powf(2.0 / 3.0);
    for (tangential, extra) in [
        ("ddt", ""),
        ("lsd", "tangential_stiffness = 2.0e5"),
        ("ltht", ""),
        ("zzyt", ""),
    ] {
        let text = format!(
            "[simulation]\ndt = 2e-6\nduration = 1\ngravity = [{}, {}, 0]\nallow_initial_overlap = true\n\n\
             [model]\nnormal = \"ttin\"\ntangential = \"{tangential}\"\n{extra}\n\n{}{}{}\
             [[wall]]\nname = \"incline\"\nkind = \"plane\"\nmaterial = \"rigid\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n\
             [[particles]]\nmaterial = \"b\"\nradius = {r}\npositions = [[0, {}, 0]]\n",
            g * theta.sin(),
            -g * theta.cos(),
            material("b", e_mod, nu, rho),
            rigid("rigid", 0.3),
            pair("b", "rigid", 0.5, 0.5),
            r - overlap
        );
        let mut sim = scene(&text).simulation().unwrap();
        let (mut st, mut sx, mut stt, mut stx, mut sttt, mut sttx, mut stttt, mut n) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for step in 0..60_000 {
            sim.step();
            if step >= 10_000 {
                // Fit x = c0 + c1 t + c2 t^2 by least squares (normal equations).
                let t = sim.time();
                let x = sim.particles().position[0].x;
                st += t;
                sx += x;
                stt += t * t;
                stx += t * x;
                sttt += t * t * t;
                sttx += t * t * x;
                stttt += t * t * t * t;
                n += 1.0;
            }
        }
        let a = [[n, st, stt], [st, stt, sttt], [stt, sttt, stttt]];
        let b = [sx, stx, sttx];
        let c2 = solve3(a, b)[2];
        let acc = 2.0 * c2;
        let expected = 5.0 / 7.0 * g * theta.sin();
        assert!(
            (acc / expected - 1.0).abs() < 5e-3,
            "{tangential}: a = {acc}, expected {expected}"
        );
    }
}

/// Solves a 3x3 linear system by Cramer's rule.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let mut m = a;
        for row in 0..3 {
            m[row][k] = b[row];
        }
        *o = det(m) / d;
    }
    out
}

/// A contact loaded and unloaded (`dn = A sin(pi t / T)`) while it slides fast along x: the
/// gross-sliding regime of Chung & Ooi test 6, where the normal force and (for the Mindlin
/// laws) the tangential stiffness change every step. Every step with a compressive normal
/// force must have `|F_t| = mu |F_n|` (to round-off) against the slip; without clipping, the
/// Tsuji dashpot makes the total tensile as the contact parts (`beta` = 2), and every such step
/// must have no friction (a tensile force presses nothing). Returns the number of tensile steps.
fn gross_sliding<T: Tangential>(name: &str, tangential: T, mu: f64, clip_tensile: bool) -> usize {
    let laws = Laws {
        normal: NormalLaw {
            elastic: Hertz {
                k_factor: 4.0 / 3.0 * 1e9,
            },
            damping: TsujiDashpot {
                beta: if clip_tensile { 0.5 } else { 2.0 },
            },
            clip_tensile,
        },
        tangential,
        history: VectorCorrection,
        rolling: NoRolling,
        adhesion: NoAdhesion,
    };
    let (amplitude, period, steps) = (1e-5, 1e-3, 2000);
    let dt = period / steps as f64;
    let (r_eff, m_eff, slip) = (0.005, 1e-3, 1.0);
    let mut state = State::default();
    let (mut sliding, mut tensile) = (0, 0);
    for k in 0..steps {
        let t = (k as f64 + 0.5) * dt;
        let w = std::f64::consts::PI / period;
        let dn = amplitude * (w * t).sin();
        let v_n = amplitude * w * (w * t).cos();
        let c = Contact {
            normal: Vec3::Y,
            overlap: dn,
            r_eff,
            m_eff,
            velocity: Vec3::new(slip, v_n, 0.0),
            normal_speed: v_n,
            branch: (r_eff, r_eff),
            radii: (2.0 * r_eff, 2.0 * r_eff),
            masses: (2.0 * m_eff, 2.0 * m_eff),
            distance: 4.0 * r_eff - dn,
            spin: Vec3::ZERO,
            wall: false,
            dt,
        };
        let f = laws.contact(&c, &mut state).force;
        let (f_n, f_t) = (-f.y, Vec3::new(f.x, 0.0, f.z));
        if f_n < 0.0 {
            tensile += 1;
            assert_eq!(
                f_t.length(),
                0.0,
                "{name}, step {k}: friction {f_t:?} under tension {f_n}"
            );
            continue;
        }
        if f_n == 0.0 {
            continue;
        }
        sliding += 1;
        assert!(
            (f_t.length() / (mu * f_n) - 1.0).abs() < 1e-12,
            "{name}, step {k}: |F_t| = {}, mu F_n = {}",
            f_t.length(),
            mu * f_n
        );
        assert!(
            f_t.x < 0.0 && f_t.z == 0.0,
            "{name}, step {k}: F_t = {f_t:?} is not against the slip"
        );
    }
    assert!(
        sliding > steps / 3,
        "{name}: {sliding} steps with a normal force"
    );
    tensile
}

#[test]
fn gross_sliding_friction_is_mu_fn_against_the_slip_for_every_damped_law() {
    // Clipped, and unclipped with a tensile end of the contact (no friction there).
    // (With coulomb_limit = "liggghts" the Mindlin dashpot alone is 2.46 N against
    // mu F_n = 0.018 N at the first step of this contact: LIGGGHTS limits only the spring.)
    let mu = 0.4;
    let micro_slip = slip_displacement_factor(0.25);
    for clip in [true, false] {
        let mut tensile = Vec::new();
        for eta_t in [2e3, 2e4] {
            let lsd = LinearTangential {
                k_t: 2e5,
                eta_t,
                mu,
            };
            tensile.push(gross_sliding("lsd", lsd, mu, clip));
            let ddt = DiRenzoDiMaio {
                g_factor: 16.0 / 3.0 * 4e8,
                eta_t,
                mu,
            };
            tensile.push(gross_sliding("ddt", ddt, mu, clip));
        }
        let ltht = LangstonTuzunHeyes {
            slip_factor: micro_slip,
            eta_t: 0.5,
            mu,
        };
        tensile.push(gross_sliding("ltht", ltht, mu, clip));
        let zzyt = ZhengZhuYuTangential {
            slip_factor: micro_slip,
            relaxation_time: 1e-3,
            mu,
        };
        tensile.push(gross_sliding("zzyt", zzyt, mu, clip));
        let mindlin = MindlinTangential {
            g_factor: 8.0 * 4e8,
            beta: 0.3,
            mu,
            liggghts: false,
        };
        tensile.push(gross_sliding("mindlin", mindlin, mu, clip));
        for t in tensile {
            assert_eq!(t > 0, !clip, "tensile steps: {t}");
        }
    }
}

#[test]
fn chung_ooi_test_6_gross_sliding_with_tangential_damping_keeps_the_coulomb_ratio() {
    // Chung & Ooi test 6 (cases/verify/t6-al-alloy.toml) at 21 rad/s: x = 3.5 mu (1 + e) v_n /
    // (R w0) = 0.2, so the contact slides throughout and the rigid-body impulse ratio is
    // exactly mu. With DDt and a tangential dashpot the sliding friction must still be
    // mu |F_n| against the slip (+x at the contact point) at every step, so the ratio of the
    // tangential to the normal impulse is mu to round-off. (Before the Eq. 8 fix: 0.369 at
    // 2000 kg/s and 0.269 at 2e4 kg/s, with friction along the slip in 125 of 1105 steps.)
    let base = include_str!("../cases/verify/t6-al-alloy.toml")
        .replace("[0.0, 0.0, 10.0]", "[0.0, 0.0, 21.0]");
    for eta_t in [2000.0, 2e4] {
        let text = base.replace(
            "restitution = 0.5",
            &format!("restitution = 0.5\ntangential_damping = {eta_t}"),
        );
        let mut sim = tumble::api::load_str(&text, std::path::Path::new("cases/verify/t6.toml"))
            .unwrap()
            .simulation()
            .unwrap();
        let (mut impulse_t, mut impulse_n, mut steps) = (0.0, 0.0, 0);
        for _ in 0..5000 {
            sim.step();
            let f = sim.particles().force[0];
            if f.y == 0.0 {
                if steps > 0 {
                    break;
                }
                continue;
            }
            steps += 1;
            assert!(
                f.x < 0.0 && (-f.x / (0.4 * f.y) - 1.0).abs() < 1e-12,
                "eta_t = {eta_t}, step {steps}: F = {f:?}"
            );
            impulse_t += -f.x;
            impulse_n += f.y;
        }
        assert!(steps > 800, "{steps} steps in contact");
        let ratio = impulse_t / impulse_n;
        assert!(
            (ratio / 0.4 - 1.0).abs() < 1e-12,
            "eta_t = {eta_t}: ratio {ratio}"
        );
    }
}
