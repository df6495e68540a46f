//! Factories and outlets (issue 23, item 1): the insertion rate, insertion clear of every
//! sphere and wall, plug-flow residence times, stable ids, determinism and resumption.

mod common;
use common::*;
use std::path::Path;

/// A chute without walls or gravity: spheres enter through a disc at x = 0 with velocity
/// 1 m/s along x, at `rate` per second for 0.5 s, and leave through an outlet box from
/// x = 0.3 m. Every sphere moves at the same velocity, so none ever touches another: plug flow.
fn chute(rate: f64, extra: &str) -> String {
    format!(
        "[simulation]\ndt = 1e-4\nduration = 0.9\ngravity = [0, 0, 0]\noutput_every = 100\nimpact_velocity = 1.0\n\n\
         [model]\nnormal = \"hertz\"\nnormal_damping = \"tsuji\"\ntangential = \"mindlin\"\n\n{}{}\
         [[factory]]\nname = \"feed\"\nmaterial = \"ball\"\nradius = 0.005\nrate = {rate}\nend = 0.5\n\
         velocity = [1.0, 0, 0]\ninterval = 0.01\n\
         region = {{ kind = \"disc\", centre = [0, 0, 0], normal = [1, 0, 0], radius = 0.05 }}\n\n\
         [[outlet]]\nname = \"out\"\ninterval = 0.001\n\
         region = {{ kind = \"box\", min = [0.3, -1, -1], max = [0.4, 1, 1] }}\n{extra}",
        material("ball", 1e6, 0.3, 2500.0),
        pair("ball", "ball", 0.5, 0.5)
    )
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The rows of a CSV file after its header, split at commas.
fn rows(path: &Path) -> Vec<Vec<String>> {
    read(path)
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn run_case(text: &str, out: &Path) -> tumble::api::RunSummary {
    let _ = std::fs::remove_dir_all(out);
    let scene = scene(text);
    tumble::api::run(&scene, out, 1, |_| {}).unwrap()
}

#[test]
fn a_factory_keeps_its_rate_and_never_overlaps() {
    // 400 spheres/s: 4 per insertion every 10 ms, in a disc that holds about 50.
    let text = chute(400.0, "");
    let scene = scene(&text);
    let mut sim = scene.simulation().unwrap();
    let mut flow = tumble::api::features::flow::of(&scene)
        .expect("the chute has a factory and an outlet")
        .clone();
    for step in 1..=scene.steps() {
        sim.step();
        let before = sim.particles().len();
        flow.apply(&mut sim, step, false).unwrap();
        let p = sim.particles();
        if p.len() > before {
            // Just inserted: nothing overlaps (the only contacts a sphere could have).
            for i in 0..p.len() {
                for j in i + 1..p.len() {
                    let d = (p.position[i] - p.position[j]).length();
                    assert!(d >= p.radius[i] + p.radius[j], "overlap at step {step}");
                }
            }
        }
        // The count inserted by t is floor(rate t) to within one insertion's worth (the
        // factory acts every 10 ms): rate (t - t_last) < 4.
        let t = sim.time();
        if t <= 0.5 {
            let inserted = flow.state.factories[0].inserted as f64;
            assert!(
                inserted <= (400.0 * t).ceil() + 1e-9 && inserted >= 400.0 * t - 4.0 - 1e-9,
                "{inserted} at t = {t}"
            );
        }
    }
    assert_eq!(flow.state.factories[0].inserted, 200);
    assert!(flow.report().is_empty(), "{:?}", flow.report());
}

#[test]
fn plug_flow_has_the_transit_time_as_its_residence_time() {
    let out = Path::new("target/test-flow/plug");
    run_case(&chute(400.0, ""), out);
    let exits = rows(&out.join("residence.csv"));
    // Every sphere inserted by 0.5 s has left by 0.9 s.
    assert_eq!(exits.len(), 200);
    // Each travels 0.3 m at 1 m/s (centres start in the disc's plane); the outlet looks every
    // 1 ms, so a residence time lies in [0.3, 0.301] s (plus rounding of t = step dt).
    let times: Vec<f64> = exits.iter().map(|r| r[7].parse().unwrap()).collect();
    for &t in &times {
        assert!((0.3 - 1e-9..=0.301 + 1e-9).contains(&t), "residence {t}");
    }
    // Ids: the factory's spheres are 0..200 in insertion order, each leaving once.
    let mut ids: Vec<u64> = exits.iter().map(|r| r[0].parse().unwrap()).collect();
    ids.sort_unstable();
    assert_eq!(ids, (0..200).collect::<Vec<u64>>());
    // The RTD analysis: mean and variance of the plug.
    let rtd = tumble::api::analysis::rtd::analyse(&out.join("residence.csv"))
        .unwrap()
        .unwrap();
    assert!(
        (0.3 - 1e-9..=0.301 + 1e-9).contains(&rtd.mean),
        "{}",
        rtd.mean
    );
    assert!(rtd.variance <= 0.001f64.powi(2), "{}", rtd.variance);
    // flow.csv: the system holds what came in and did not leave.
    let flow = rows(&out.join("flow.csv"));
    let last = flow.last().unwrap();
    assert_eq!(last[1], "200");
    assert_eq!(last[4], "200");
    assert_eq!(last[5], "0");
}

#[test]
fn a_crowded_inlet_reports_its_shortfall() {
    // 40 000 spheres/s is 400 per insertion into a disc that holds about 50.
    let summary = run_case(&chute(40_000.0, ""), Path::new("target/test-flow/crowded"));
    assert_eq!(summary.flow.len(), 1, "{:?}", summary.flow);
    let line = &summary.flow[0];
    for part in ["factory \"feed\"", "behind", "Fix:"] {
        assert!(line.contains(part), "{part} not in {line}");
    }
}

#[test]
fn flow_runs_are_deterministic_and_resume_bit_for_bit() {
    // Spheres fall into a box under gravity and pile up, so inserting means finding room
    // among moving neighbours; a floor outlet removes the lowest.
    let text = "[simulation]\ndt = 5e-5\nduration = 0.6\ngravity = [0, -9.81, 0]\noutput_every = 100\n\
                impact_velocity = 2.0\n\n\
                [model]\nnormal = \"hertz\"\nnormal_damping = \"tsuji\"\ntangential = \"mindlin\"\n\n"
        .to_string()
        + &material("ball", 1e6, 0.3, 2500.0)
        + &material("steel", 2e11, 0.3, 7800.0)
        + &pair("ball", "ball", 0.5, 0.5)
        + &pair("ball", "steel", 0.5, 0.5)
        + "[[wall]]\nname = \"floor\"\nkind = \"plane\"\nmaterial = \"steel\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n\
           [[factory]]\nname = \"feed\"\nmaterial = \"ball\"\nradius_range = [0.004, 0.006]\nmass_rate = 0.2\n\
           velocity = [0, -0.5, 0]\nvelocity_spread = 0.1\n\
           region = { kind = \"box\", min = [-0.05, 0.1, -0.05], max = [0.05, 0.15, 0.05] }\n\n\
           [[outlet]]\nname = \"drain\"\nregion = { kind = \"box\", min = [-0.02, -1, -0.02], max = [0.02, 0.012, 0.02] }\n\n\
           [output]\ncheckpoint_every = 2500\n";
    let a = Path::new("target/test-flow/det-a");
    let b = Path::new("target/test-flow/det-b");
    let _ = std::fs::remove_dir_all(a);
    let _ = std::fs::remove_dir_all(b);
    let scene = scene(&text);
    tumble::api::run(&scene, a, 1, |_| {}).unwrap();
    // Two threads, stopped after the first checkpoint and resumed.
    let stop = std::sync::atomic::AtomicBool::new(false);
    let options = tumble::api::RunOptions {
        threads: 2,
        resume: false,
        stop: Some(&stop),
        ..Default::default()
    };
    let observers = tumble::api::default_observers(&scene, b, |p| {
        if p.step >= 3000 {
            stop.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    });
    let first = tumble::api::run_observed(&scene, b, &options, observers).unwrap();
    assert!(first.stopped.is_some(), "stopped at a checkpoint");
    let resume = tumble::api::RunOptions {
        threads: 2,
        resume: true,
        stop: None,
        ..Default::default()
    };
    tumble::api::run_with(&scene, b, &resume, |_| {}).unwrap();
    for file in ["final.csv", "residence.csv", "flow.csv", "timeseries.csv"] {
        assert_eq!(read(&a.join(file)), read(&b.join(file)), "{file} differs");
    }
    // Mass in: 0.2 kg/s for 0.6 s, within one sphere's mass (the factory inserts while it is
    // behind).
    let scene_mass = |r: f64| 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let flow = rows(&a.join("flow.csv"));
    assert!(
        !rows(&a.join("residence.csv")).is_empty(),
        "the drain removed spheres"
    );
    let last = flow.last().unwrap();
    let (mass, due): (f64, f64) = (last[2].parse().unwrap(), last[3].parse().unwrap());
    assert!((due - 0.12).abs() < 1e-12, "due {due}");
    assert!(
        mass >= due && mass < due + scene_mass(0.006),
        "inserted {mass} kg"
    );
}

/// Each bad `[[factory]]` or `[[outlet]]` is refused with its key, its line and a fix, as
/// the flow's declaration and reader state them; several problems are reported at once.
#[test]
fn bad_factories_and_outlets_are_refused_with_their_keys() {
    let base = chute(400.0, "");
    let with = |from: &str, to: &str| {
        assert!(base.contains(from), "{from}");
        base.replacen(from, to, 1)
    };
    let cases: Vec<(String, Vec<&str>)> = vec![
        // An undeclared key, with the keys the section takes.
        (
            with("rate = 400", "rate = 400\nspeed = 2.0"),
            vec![
                "factory[0].speed",
                "in [[factory]] number 1",
                "\"interval\"",
            ],
        ),
        // A wrong type and a value out of range.
        (
            with("rate = 400", "rate = \"fast\""),
            vec!["factory[0].rate", "a number > 0"],
        ),
        (
            with("interval = 0.01", "interval = -1.0"),
            vec!["factory[0].interval", "> 0"],
        ),
        // Exactly one rate.
        (
            with("rate = 400", "rate = 400\nmass_rate = 1.0"),
            vec!["factory[0]", "exactly one of `rate`"],
        ),
        (
            with("rate = 400\n", ""),
            vec!["factory[0]", "exactly one of `rate`"],
        ),
        // A material it cannot make spheres of, or none.
        (
            with("material = \"ball\"", "material = \"glass\""),
            vec![
                "factory[0].material",
                "unknown material \"glass\"",
                "[\"ball\"]",
            ],
        ),
        // An empty window.
        (
            with("end = 0.5", "start = 0.6\nend = 0.5"),
            vec!["factory[0].end", "start < end"],
        ),
        // Sizes: none, two, or a bad range.
        (
            with("radius = 0.005\n", ""),
            vec!["factory[0]", "exactly one of `radius`"],
        ),
        (
            with(
                "radius = 0.005",
                "radius = 0.005\nradius_range = [0.004, 0.006]",
            ),
            vec!["factory[0]", "exactly one of `radius`"],
        ),
        (
            with("radius = 0.005", "radius_range = [0.006, 0.004]"),
            vec!["factory[0].radius_range", "min <= max"],
        ),
        // Regions: a key its kind lacks, a thin inlet for an outlet, a region that cannot
        // hold a sphere.
        (
            with(
                "normal = [1, 0, 0], radius = 0.05 }",
                "normal = [1, 0, 0] }",
            ),
            vec!["factory[0].region.radius", "radius"],
        ),
        (
            with(
                "kind = \"box\", min = [0.3",
                "kind = \"disc\", centre = [0.3, 0, 0], normal = [1, 0, 0], radius = 0.1, min = [0.3",
            ),
            vec!["outlet[0].region.kind", "a disc or rectangle is an inlet"],
        ),
        (
            with("kind = \"disc\"", "kind = \"oval\""),
            vec!["factory[0].region", "unknown variant `oval`"],
        ),
        // Names: unique and not empty.
        (
            with("name = \"out\"", "name = \"\""),
            vec!["outlet[0].name", "empty or used twice"],
        ),
        // A table written as a single table.
        (
            with("[[outlet]]", "[outlet]"),
            vec!["outlet", "must be an array of tables", "[[outlet]]"],
        ),
    ];
    for (text, parts) in &cases {
        let e = rejection(text).to_string();
        for part in parts {
            assert!(e.contains(part), "{part} not in {e}");
        }
    }
    // Two problems in two tables, both reported.
    let both = with("rate = 400", "rate = -1").replacen("interval = 0.001", "interval = 0", 1);
    let e = rejection(&both).to_string();
    assert!(
        e.contains("factory[0].rate") && e.contains("outlet[0].interval"),
        "{e}"
    );
}

/// An inlet outside the given domain is refused at its region, and the factory's spheres
/// count for the scene's set-up before they exist: the time step's contact time and the
/// neighbour search see the largest radius of the factory, which no initial particle has.
#[test]
fn a_factory_counts_before_its_spheres_exist_and_stays_in_the_domain() {
    let base = chute(400.0, "");
    let outside = base.replacen(
        "impact_velocity = 1.0\n",
        "impact_velocity = 1.0\ndomain = { min = [0.1, -1, -1], max = [1, 1, 1] }\n",
        1,
    );
    let e = rejection(&outside).to_string();
    assert!(
        e.contains("factory[0].region") && e.contains("outside the domain"),
        "{e}"
    );
    // No sphere at the start; the pair ball-ball still meets (from the factory's stand-ins),
    // and the scene's materials include the factory's density for the spheres it makes.
    let s = scene(&base);
    assert!(s.particles.is_empty());
    let sim = s.simulation().unwrap();
    assert_eq!(sim.particles().len(), 0);
    let flow = tumble::api::features::flow::of(&s).unwrap();
    assert_eq!(flow.factories[0].density, 2500.0);
    assert!(
        s.pair_uses.get(0, 0).is_some(),
        "ball meets ball through the stand-ins"
    );
}

#[test]
fn a_continuous_drum_that_nothing_has_left_says_so() {
    // The shipped continuous drum's first 0.6 s: the feed has entered, nothing has reached
    // the dam; the summary says how many are inside and since when, instead of nothing.
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let case = repo.join("cases/continuous-drum.toml");
    let text = std::fs::read_to_string(&case)
        .unwrap()
        .replace("duration = 40.0", "duration = 0.6")
        .replace("vtk_every = 33333 ", "vtk_every = 6667 ");
    let scene = tumble::api::load_str(&text, &case).unwrap();
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("continuous-early");
    let _ = std::fs::remove_dir_all(&out);
    tumble::api::run(&scene, &out, 2, |_| {}).unwrap();
    let options = tumble::api::AnalyzeOptions {
        case: Some(case),
        ..Default::default()
    };
    let s = tumble::api::analyze(&out, &options).unwrap();
    let o = s.outflow.as_ref().expect("the outflow of flow.csv");
    assert_eq!(o.removed, 0);
    assert!(o.inserted > 0 && o.in_system == o.inserted, "{o:?}");
    let md = tumble::api::analysis::summary::markdown(&s);
    assert!(
        md.contains(&format!(
            "Residence times: none of the {} spheres inserted by t = 0.6 s",
            o.inserted
        )),
        "{md}"
    );
    // The hold-up and discharge against time are plotted.
    tumble::api::analysis::summary::write_plots(&out, &s, &options).unwrap();
    assert!(out.join("plots/flow.png").exists());
}
