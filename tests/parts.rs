//! The contact parts framework: the generic path gives the same bits as the monomorphised
//! kernels, the registration list is consistent, and the key declarations are what the case
//! file, `tumble check` and `docs/case-file.md` use.

mod common;
use common::*;
use tumble::api::Scene;
use tumble::api::Simulation;
use tumble::api::contact::hot::HOT;
use tumble::api::contact::kernel::Kernel;
use tumble::api::contact::part::Axis;
use tumble::api::contact::parts;

const DRUM: &str = include_str!("cases/small-drum.toml");

/// The drum at 30 RPM from t = 0, run a little longer so the bed tumbles against the shell.
fn drum(edit: impl Fn(String) -> String) -> Scene {
    scene(&edit(DRUM.replace("duration = 0.05", "duration = 0.3")))
}

/// `steps` steps of `sim`, then every particle's state and every wall load, as bits.
fn run_bits(mut sim: Simulation, steps: usize) -> Vec<u64> {
    let (mut pairs, mut walls) = (0, 0);
    for _ in 0..steps {
        sim.step();
        pairs += sim.contact_stats().particle_particle;
        walls += sim.contact_stats().particle_wall;
    }
    assert!(
        pairs > 1000 && walls > 1000,
        "too few contacts to compare: {pairs}, {walls}"
    );
    let p = sim.particles();
    let mut bits = Vec::new();
    for i in 0..p.len() {
        for v in [p.position[i], p.velocity[i], p.angular_velocity[i]] {
            bits.extend(v.to_array().map(f64::to_bits));
        }
    }
    for l in sim.wall_loads() {
        bits.extend(l.force.to_array().map(f64::to_bits));
        bits.extend(l.moment.to_array().map(f64::to_bits));
    }
    bits
}

/// The scene run by its monomorphised kernel and by the generic path: the same bits.
fn generic_matches_monomorphised(scene: &Scene, steps: usize) {
    let laws = scene.contact_laws().unwrap();
    let (hot, monomorphised) = laws.kernel();
    assert!(
        monomorphised,
        "{} is not a hot combination",
        laws.setup.description
    );
    let generic = Box::new(Kernel::new(laws.laws.clone(), laws.setup.clone()));
    let a = run_bits(scene.simulation_with(hot), steps);
    let b = run_bits(scene.simulation_with(generic), steps);
    assert!(
        a == b,
        "{}: generic and monomorphised differ",
        laws.setup.description
    );
}

#[test]
fn the_generic_path_gives_the_monomorphised_bits() {
    // 0.2 s of a tumbling drum: particle-particle and particle-wall contacts with stick
    // and slip, a rotating shell and end walls. Forward Euler and velocity Verlet.
    generic_matches_monomorphised(&drum(|t| t), 20_000);
    generic_matches_monomorphised(
        &drum(|t| t.replace("seed = 9", "seed = 9\nintegrator = \"forward_euler\"")),
        20_000,
    );
    // Hertz-Mindlin, and with each monomorphised rolling law.
    let hm = |rolling: &'static str, keys: &'static str| {
        move |t: String| {
            t.replace(
                "normal = \"ttin\"\ntangential = \"ddt\"",
                &format!(
                    "normal = \"hertz\"\nnormal_damping = \"mindlin\"\ntangential = \"mindlin\"\nrolling = \"{rolling}\""
                ),
            )
            .replace("restitution = 0.8", &format!("restitution = 0.8\n{keys}"))
            .replace("restitution = 0.7", &format!("restitution = 0.7\n{keys}"))
        }
    };
    generic_matches_monomorphised(&drum(hm("none", "")), 20_000);
    generic_matches_monomorphised(&drum(hm("cdt", "rolling_friction = 0.1")), 20_000);
    generic_matches_monomorphised(
        &drum(hm("epsd", "rolling_friction = 0.1\nrolling_damping = 0.3")),
        20_000,
    );
}

#[test]
fn a_combination_not_listed_runs_on_the_generic_path() {
    let s = drum(|t| t.replace("tangential = \"ddt\"", "tangential = \"ltht\""));
    let laws = s.contact_laws().unwrap();
    assert!(!laws.kernel().1);
    assert_eq!(laws.setup.description, "ttin + ltht + vector");
    // And it runs.
    let mut sim = s.simulation().unwrap();
    let mut contacts = 0;
    for _ in 0..10_000 {
        sim.step();
        contacts += sim.contact_stats().total();
    }
    assert!(contacts > 1000, "{contacts}");
}

#[test]
fn zero_friction_everywhere_runs_frictionless_without_rotation() {
    let s = drum(|t| {
        t.replace("friction = 0.3", "friction = 0.0")
            .replace("friction = 0.5", "friction = 0.0")
    });
    let laws = s.contact_laws().unwrap();
    assert!(laws.frictionless);
    assert!(!laws.setup.rotation);
    assert_eq!(laws.setup.description, "ttin (frictionless)");
}

#[test]
fn every_registered_name_is_unique_on_its_axis_and_every_hot_part_is_registered() {
    for axis in Axis::ALL {
        let names: Vec<&str> = parts::infos(axis).iter().map(|p| p.name).collect();
        for (k, n) in names.iter().enumerate() {
            assert!(!names[..k].contains(n), "{axis:?}: {n} registered twice");
        }
        for p in parts::infos(axis) {
            assert_eq!(p.axis, axis, "{} is registered on the wrong axis", p.name);
        }
    }
    for combination in HOT {
        for (axis, name) in Axis::ALL.iter().zip(combination) {
            assert!(
                parts::infos(*axis).iter().any(|p| p.name == *name),
                "hot combination names unregistered {axis:?} part {name}"
            );
        }
    }
    // The defaults of the optional axes are their first parts.
    assert_eq!(parts::infos(Axis::Rolling)[0].name, "none");
    assert_eq!(parts::infos(Axis::Adhesion)[0].name, "none");
}

#[test]
fn the_paper_names_of_normal_laws_are_compositions() {
    // TTIn is Hertz with the Tsuji dashpot, written either way.
    let short = drum(|t| t);
    let long = drum(|t| {
        t.replace(
            "normal = \"ttin\"",
            "normal = \"hertz\"\nnormal_damping = \"tsuji\"",
        )
    });
    assert_eq!(short.model.parts, long.model.parts);
    assert_eq!(long.laws.setup.description, "ttin + ddt + vector");
    let m = rejection(&DRUM.replace("normal = \"ttin\"", "normal = \"hertz\""));
    assert!(m.mentions("needs a damping law"), "{m}");
    let m = rejection(&DRUM.replace(
        "normal = \"ttin\"",
        "normal = \"ttin\"\nnormal_damping = \"tsuji\"",
    ));
    assert!(m.mentions("already names its damping law"), "{m}");
}

#[test]
fn docs_case_file_lists_every_part_and_key_from_their_declarations() {
    let docs =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/case-file.md")).unwrap();
    let begin = "<!-- tumble models: begin -->\n";
    let end = "<!-- tumble models: end -->";
    let (Some(a), Some(b)) = (docs.find(begin), docs.find(end)) else {
        panic!("docs/case-file.md lacks the `tumble models` section markers");
    };
    let section = &docs[a + begin.len()..b];
    assert!(
        section == tumble::api::contact::catalog::markdown(),
        "docs/case-file.md is out of date: paste the output of `tumble models` between its markers"
    );
}
