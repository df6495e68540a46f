//! Bad input: every validation rule rejects its case with a message that names the key, the
//! line and the fix.

mod common;
use common::*;

/// A valid small drum; each test breaks one thing in it.
const BASE: &str = include_str!("cases/small-drum.toml");

/// `BASE` with `from` replaced by `to` (which must occur exactly once).
fn edit(from: &str, to: &str) -> String {
    assert_eq!(BASE.matches(from).count(), 1, "edit target {from:?}");
    BASE.replacen(from, to, 1)
}

/// Asserts the rejection mentions every fragment, and returns its text.
fn rejected(text: &str, fragments: &[&str]) -> String {
    let message = rejection(text).to_string();
    for f in fragments {
        assert!(message.contains(f), "expected {f:?} in:\n{message}");
    }
    message
}

#[test]
fn the_base_case_is_valid() {
    let s = scene(BASE);
    assert_eq!(s.particles.len(), 40);
}

#[test]
fn unknown_keys_are_named_with_their_line() {
    rejected(
        &edit("duration = 0.05", "duration = 0.05\ntimestep = 3"),
        &["inline.toml:5", "unknown field `timestep`"],
    );
    rejected(
        &edit("poisson = 0.3", "poisson = 0.3\ncolour = 2"),
        &["unknown field `colour`"],
    );
    rejected(&edit("[model]", "[modle]"), &["unknown field `modle`"]);
    rejected(
        &edit("tangential = \"ddt\"", "tangential = \"coulomb\""),
        &[
            "inline.toml:11",
            "`model.tangential`",
            "tangential = \"coulomb\" is not a registered tangential law",
            "use one of \"none\", \"lsd\", \"ddt\"",
        ],
    );
}

#[test]
fn contact_part_keys_are_checked_against_the_parts_that_read_them() {
    // A [model] key no selected part reads, with its line.
    rejected(
        &edit("tangential = \"ddt\"", "tangential = \"ddt\"\nstiffnes = 3"),
        &[
            "inline.toml:12",
            "`model.stiffnes`",
            "unknown key `stiffnes`",
        ],
    );
    // A key of another part names that part.
    rejected(
        &edit(
            "tangential = \"ddt\"",
            "tangential = \"ddt\"\nnormal_stiffness = 1e5",
        ),
        &[
            "`model.normal_stiffness`",
            "read by normal = \"linear\", which this case does not select",
        ],
    );
    // A required pair key, with the part that needs it and an example.
    let m = rejected(
        &edit("friction = 0.3\n", ""),
        &[
            "`pair[0].friction`",
            "missing key: friction (tangential = \"ddt\" needs it",
            "add `friction = 0.3`",
        ],
    );
    assert_eq!(m.matches("missing key").count(), 1, "{m}");
    // A key of the wrong type.
    rejected(
        &edit("friction = 0.3", "friction = \"high\""),
        &["`pair[0].friction`", "must be a number, got \"high\""],
    );
}

#[test]
fn syntax_errors_give_the_line() {
    rejected(
        &edit("duration = 0.05", "duration = = 0.05"),
        &["inline.toml:4"],
    );
}

#[test]
fn a_missing_pair_table_is_named() {
    let text = edit(
        "[[pair]]\nmaterials = [\"beads\", \"liner\"]\nfriction = 0.5\nrestitution = 0.7\n",
        "",
    );
    let m = rejected(
        &text,
        &[
            "no [[pair]] for materials \"beads\" and \"liner\"",
            "particle-wall",
            "add [[pair]] materials = [\"beads\", \"liner\"]",
        ],
    );
    // Three walls of the same material: one problem, not three.
    assert_eq!(m.matches("no [[pair]]").count(), 1, "{m}");
}

#[test]
fn negative_radii_are_rejected() {
    rejected(
        &edit("radius = 0.004", "radius = -0.004"),
        &["`particles[0].radius`", "must be a positive number"],
    );
    let list = "[[particles]]\nmaterial = \"beads\"\nradii = [0.004, -0.001]\npositions = [[0, 0, 0], [0.02, 0, 0]]\n";
    rejected(
        &format!("{BASE}\n{list}"),
        &["`particles[1].radii[1]`", "radius must be positive"],
    );
}

#[test]
fn a_time_step_above_the_stable_limit_prints_the_rayleigh_contact_and_critical_times() {
    let m = rejected(
        &edit("dt = 1e-5", "dt = 1e-3"),
        &[
            "`simulation.dt`",
            "inline.toml:3",
            "Rayleigh time t_R =",
            "elastic contact time t_c =",
            "shortest critical step of a part h_c =",
            "set dt <=",
        ],
    );
    assert!(m.contains("allow_large_dt"));
    // Accepted when the user insists.
    scene(&edit("dt = 1e-5", "dt = 1e-3\nallow_large_dt = true"));
}

#[test]
fn particles_overlapping_walls_or_each_other_at_start_are_rejected() {
    let list =
        "[[particles]]\nmaterial = \"beads\"\nradius = 0.004\npositions = [[0, -0.058, 0]]\n";
    rejected(
        &format!("{BASE}\n{list}"),
        &[
            "`particles[1]`",
            "starts overlapping wall \"shell\"",
            "allow_initial_overlap",
        ],
    );
    let pair = "[[particles]]\nmaterial = \"beads\"\nradius = 0.004\npositions = [[0.1, 0.1, 0], [0.105, 0.1, 0]]\n";
    let plane_case = BASE.split("[[wall]]").next().unwrap_or("").to_string() + pair;
    rejected(&plane_case, &["start overlapping"]);
}

#[test]
fn references_and_names_are_checked() {
    rejected(
        &edit("material = \"beads\"\ncount", "material = \"sand\"\ncount"),
        &[
            "unknown material \"sand\"",
            "add a [[material]] named \"sand\"",
        ],
    );
    rejected(
        &edit("name = \"front\"", "name = \"back\""),
        &["wall name \"back\" is used twice"],
    );
    rejected(
        &edit("name = \"liner\"", "name = \"beads\""),
        &["material name \"beads\" is used twice"],
    );
    rejected(
        &edit("wall = \"shell\"", "wall = \"drum\""),
        &["no wall is named \"drum\""],
    );
    rejected(
        &edit("wall = \"shell\"", "wall = \"front\""),
        &["is not a cylinder"],
    );
}

#[test]
fn material_and_pair_values_are_checked() {
    rejected(
        &edit("poisson = 0.25", "poisson = 0.7"),
        &["`material[0].poisson`", "(-1, 0.5)"],
    );
    rejected(
        &edit("restitution = 0.8", "restitution = 1.3"),
        &["`pair[0].restitution`", "(0, 1]"],
    );
    rejected(
        &edit("friction = 0.3", "friction = -1"),
        &["`pair[0].friction`"],
    );
    rejected(
        &edit("youngs_modulus = 2e8\n", ""),
        &["has no youngs_modulus", "rigid = true"],
    );
    rejected(&edit("density = 2500.0\n", ""), &["has no density"]);
    let rigid_beads = edit("youngs_modulus = 5e7\n", "rigid = true\n");
    rejected(&rigid_beads, &["cannot be made of the rigid material"]);
}

#[test]
fn wall_geometry_is_checked() {
    rejected(
        &edit("radius = 0.06\nlength", "length"),
        &["`wall[0]`", "missing key `radius` in the cylinder wall"],
    );
    rejected(
        &edit("axis = [0, 0, 1]\nradius", "axis = [0, 0, 0]\nradius"),
        &["`wall[0].axis`", "non-zero length"],
    );
    rejected(
        &edit(
            "normal = [0, 0, 1]\nradius = 0.06",
            "normal = [0, 0, 1]\naxis = [0, 0, 1]\nradius = 0.06",
        ),
        &["`wall[1].axis`", "unknown key `axis` in the disc wall"],
    );
    rejected(
        &edit(
            "normal = [0, 0, 1]\nradius = 0.06\nrotation = { rpm = 30, axis = [0, 0, 1] }",
            "normal = [0, 0, 1]\nradius = 0.06\nrotation = { rpm = 30 }",
        ),
        &["`wall[1].rotation`", "needs rotation.axis"],
    );
}

#[test]
fn model_choices_are_checked() {
    rejected(
        &edit("normal = \"ttin\"", "normal = \"lsd\""),
        &["normal_stiffness"],
    );
    rejected(
        &edit(
            "normal = \"ttin\"",
            "normal = \"kkn\"\ndamping = \"paper_fit\"",
        ),
        &[
            "`model.damping`",
            "not available for normal = \"kkn\"",
            "calibrated",
        ],
    );
    rejected(
        &edit("tangential = \"ddt\"", "tangential = \"lsd\""),
        &["tangential_stiffness"],
    );
}

#[test]
fn particle_groups_are_checked() {
    // More than can fit at all (solid fraction 39.5): refused before any try.
    rejected(
        &edit("count = 40", "count = 50000"),
        &["`particles[0].count`", "would fill 39.5"],
    );
    // Half the region's volume: possible on paper, beyond random insertion (jams near 0.3).
    rejected(
        &edit("count = 40", "count = 630"),
        &["`particles[0].count`", "placed only"],
    );
    let list = "[[particles]]\nmaterial = \"beads\"\nradius = 0.004\npositions = [[0, 0, 0], [0.02, 0, 0]]\nvelocities = [[1, 0, 0]]\n";
    rejected(
        &format!("{BASE}\n{list}"),
        &[
            "`particles[1].velocities`",
            "has 1 entries but positions has 2",
        ],
    );
    let both = edit("count = 40", "count = 40\npositions = [[0, 0, 0]]");
    rejected(&both, &["exactly one of"]);
    let outside =
        "[[particles]]\nmaterial = \"beads\"\nradius = 0.004\npositions = [[1.0, 0, 0]]\n";
    rejected(&format!("{BASE}\n{outside}"), &["outside the domain"]);
    let missing = "[[particles]]\nmaterial = \"beads\"\nfile = \"no-such-file.csv\"\n";
    rejected(
        &format!("{BASE}\n{missing}"),
        &["cannot read", "no-such-file.csv"],
    );
    rejected(
        &edit(
            "region = { kind = \"inside_wall\", wall = \"shell\" }",
            "region = { kind = \"box\", min = [0, 0, 0], max = [0, 1, 1] }",
        ),
        &["max must exceed its min"],
    );
}

#[test]
fn several_problems_are_reported_together() {
    let text =
        edit("poisson = 0.25", "poisson = 0.9").replace("restitution = 0.8", "restitution = 0");
    let e = rejection(&text);
    assert!(e.problems.len() >= 2, "{e}");
    assert!(e.to_string().contains("2 problems"));
}

#[test]
fn an_integrator_that_distorts_the_restitution_is_warned_about() {
    // Forward Euler adds energy to every contact it resolves with few steps (SPEC section 6):
    // allowed, since it is the paper's scheme, but `check` and `run` say so with the numbers.
    let fe = scene(&edit(
        "dt = 1e-5",
        "dt = 1e-5\nintegrator = \"forward_euler\"",
    ));
    assert!(!fe.warnings.is_empty());
    assert!(
        fe.warnings
            .iter()
            .all(|w| w.contains("ForwardEuler") && w.contains("Fix:"))
    );
    let vv = scene(BASE);
    assert!(vv.warnings.is_empty(), "{:?}", vv.warnings);
}

/// A file that is not there: the message names the path looked at (relative to the case
/// file's folder), and the fix says to check the path, not to export the mesh again.
#[test]
fn a_missing_file_names_where_it_looked() {
    let mesh = format!(
        "{BASE}\n[[wall]]\nname = \"liner\"\nkind = \"mesh\"\nmaterial = \"steel\"\nfile = \"meshes/liner.stl\"\n"
    );
    let m = rejected(
        &mesh,
        &[
            "`wall[3].file`",
            "tests/meshes/liner.stl",
            "no file there",
            "relative to the case file's folder",
        ],
    );
    assert!(!m.contains("export the mesh again"), "{m}");
    let file = format!("{BASE}\n[[particles]]\nmaterial = \"beads\"\nfile = \"states/bed.csv\"\n");
    rejected(
        &file,
        &[
            "`particles[1].file`",
            "tests/states/bed.csv",
            "no file there",
        ],
    );
}

#[test]
fn the_removed_coplanar_angle_is_refused_with_the_fix() {
    // A case written for the rule that merged contacts below `coplanar_degrees` (issue 24,
    // item 5) is told the key is gone and why, not left to believe it still acts.
    let mesh = format!(
        "{BASE}\n[[wall]]\nname = \"liner\"\nkind = \"mesh\"\nmaterial = \"steel\"\nfile = \"meshes/liner.stl\"\ncoplanar_degrees = 10\n"
    );
    rejected(
        &mesh,
        &[
            "`wall[3].coplanar_degrees`",
            "coplanar_degrees is gone",
            "share its contact disc",
            "delete the key",
        ],
    );
}

/// The warning for a step too coarse for the contact's restitution suggests velocity Verlet
/// only to a case that does not already use it.
#[test]
fn the_restitution_warning_does_not_suggest_what_is_set() {
    let coarse = edit("dt = 1e-5", "dt = 6e-5\nallow_large_dt = true");
    let warnings = |integrator: &str| {
        let text = coarse.replacen(
            "[simulation]",
            &format!("[simulation]\nintegrator = \"{integrator}\""),
            1,
        );
        scene(&text).warnings
    };
    let euler = warnings("forward_euler");
    assert!(euler.iter().any(|w| w.contains("rebounds")), "{euler:?}");
    assert!(
        euler
            .iter()
            .all(|w| !w.contains("rebounds") || w.contains("velocity_verlet"))
    );
    let verlet = warnings("velocity_verlet");
    assert!(verlet.iter().any(|w| w.contains("rebounds")), "{verlet:?}");
    assert!(
        verlet
            .iter()
            .all(|w| !w.contains("integrator = \"velocity_verlet\"")),
        "{verlet:?}"
    );
}

/// A value of the wrong TOML type is named by its key path, with TOML's type names.
#[test]
fn type_errors_name_the_key_and_the_toml_types() {
    rejected(
        &edit("count = 40", "count = \"forty\""),
        &[
            "`particles[0].count`",
            "expected a whole number >= 0 (an integer), found a string (\"forty\")",
        ],
    );
    rejected(
        &edit("seed = 9", "seed = 9.5"),
        &["`simulation.seed`", "found a float (9.5)"],
    );
    rejected(
        &edit("duration = 0.05", "duration = \"long\""),
        &[
            "inline.toml:4",
            "`simulation.duration`",
            "expected a number, found a string",
        ],
    );
}

/// Two spheres of radius 5 mm without gravity, `gap` apart (negative: overlapping), with
/// starting overlaps allowed and the `[simulation]` lines `simulation`.
fn overlapping_pair(gap: f64, simulation: &str) -> String {
    two_sphere_case_gap(
        "ttin",
        "velocity_verlet",
        "exact",
        true,
        (1e7, 0.3, 2500.0),
        0.005,
        1.0,
        0.9,
        0.3,
        1e-6,
        "",
        gap,
    )
    .replace(
        "gravity = [0, 0, 0]\n",
        &format!("gravity = [0, 0, 0]\nallow_initial_overlap = true\n{simulation}"),
    )
}

/// Starting overlaps that the case allows but that exceed the overlap guard's limit are an
/// input error naming both keys, not a run stopped at its first step with the stiffness or the
/// time step blamed (issue 39's notes).
#[test]
fn allowed_starting_overlaps_beyond_the_guard_are_refused_naming_the_limit() {
    let text = overlapping_pair(-0.002, "");
    let e = rejection(&text).to_string();
    for says in [
        "a starting overlap exceeds [simulation] max_overlap_ratio = 0.3",
        "0.4 of the smaller radius",
        "raise [simulation] max_overlap_ratio",
    ] {
        assert!(e.contains(says), "{e}");
    }
    assert!(!e.contains("dt"), "{e}");
    // Within the limit it runs.
    scene(&text.replace("[simulation]\n", "[simulation]\nmax_overlap_ratio = 0.5\n"));
}

/// Two spheres at one centre (a repeated line of positions) have a contact without a
/// direction: refused by the case check with both particles' ids, whatever
/// `max_overlap_ratio` allows (an overlap of two radii is beyond its largest value, 1), with
/// the fix that fits, not a NaN at the first step blamed on the time step (issue 40's notes).
#[test]
fn spheres_at_one_centre_are_refused_with_their_ids() {
    let text = overlapping_pair(-0.01, "max_overlap_ratio = 1.0\n");
    let e = rejection(&text).to_string();
    for says in [
        "particle 0",
        "particle 1",
        "at the same centre",
        "(2 of the smaller radius)",
        "remove one",
    ] {
        assert!(e.contains(says), "{says} not in {e}");
    }
    assert!(!e.contains("dt"), "{e}");
}

#[test]
fn quantities_may_be_written_with_their_units() {
    // Each edit: the value with its unit, and the same value as the bare number in the key's
    // unit, computed here from the units' definitions (1 mm = 1e-3 m, 1 us = 1e-6 s, 1 MPa =
    // 1e6 Pa, 1 g/cm^3 = 1e3 kg/m^3, 1 rad/s = 60 / (2 pi) rpm).
    let rpm = 3.0 * (60.0 / (2.0 * std::f64::consts::PI));
    let edits: Vec<(&str, String, String)> = vec![
        (
            "dt = 1e-5",
            "dt = \"10 us\"".into(),
            format!("dt = {:?}", 10.0 * 1e-6),
        ),
        (
            "duration = 0.05",
            "duration = \"50ms\"".into(),
            format!("duration = {:?}", 50.0 * 1e-3),
        ),
        (
            "youngs_modulus = 5e7",
            "youngs_modulus = \"50 MPa\"".into(),
            format!("youngs_modulus = {:?}", 50.0 * 1e6),
        ),
        (
            "density = 2500.0",
            "density = \"2.5 g/cm^3\"".into(),
            format!("density = {:?}", 2.5 * 1e3),
        ),
        (
            "length = 0.03",
            "length = \"30 mm\"".into(),
            format!("length = {:?}", 30.0 * 1e-3),
        ),
        (
            "rotation = { rpm = 30 }",
            "rotation = { rpm = \"3 rad/s\" }".into(),
            format!("rotation = {{ rpm = {rpm:?} }}"),
        ),
        (
            "radius = 0.004",
            "radius = \"4 mm\"".into(),
            format!("radius = {:?}", 4.0 * 1e-3),
        ),
    ];
    let (mut with_units, mut bare) = (BASE.to_string(), BASE.to_string());
    for (from, unit, number) in &edits {
        assert_eq!(BASE.matches(from).count(), 1, "{from}");
        with_units = with_units.replacen(from, unit, 1);
        bare = bare.replacen(from, number, 1);
    }
    // A wall shape's key and a plug-in section's key.
    with_units = with_units.replacen("radius = 0.06", "radius = \"6 cm\"", 1)
        + "\n[impact_spectra]\nfrom = \"20 ms\"\n";
    bare = bare.replacen("radius = 0.06", &format!("radius = {:?}", 6.0 * 1e-2), 1)
        + &format!("\n[impact_spectra]\nfrom = {:?}\n", 20.0 * 1e-3);
    let (a, b) = (scene(&with_units), scene(&bare));
    assert_eq!(format!("{:?}", a.particles), format!("{:?}", b.particles));
    assert_eq!(format!("{:?}", a.walls), format!("{:?}", b.walls));
    assert_eq!(format!("{:?}", a.plugins), format!("{:?}", b.plugins));
    assert_eq!((a.dt, a.duration), (b.dt, b.duration));
    assert_eq!(format!("{:?}", a.materials), format!("{:?}", b.materials));
    assert_ne!(format!("{:?}", a.walls), format!("{:?}", scene(BASE).walls));
    // A unit of the wrong kind, or one not known, names the key, its line and the fix.
    rejected(
        &edit("radius = 0.004", "radius = \"4 kg\""),
        &[
            "inline.toml:",
            "`particles[0].radius`",
            "\"4 kg\" is a mass; this key is a length in m",
            "write it in one of m, cm, mm",
        ],
    );
    rejected(
        &edit("dt = 1e-5", "dt = \"1e-5 sec\""),
        &[
            "`simulation.dt`",
            "`sec` is not a unit tumble knows",
            "s, ms, us",
        ],
    );
}

#[test]
fn a_particle_size_that_looks_like_millimetres_is_named_first() {
    // 4 "m" beads in the 120 mm drum: the fill is refused, and the likely cause comes first.
    let m = rejected(
        &edit("radius = 0.004", "radius = 4"),
        &[
            "`particles[0].radius`: 4 is 4 m",
            "write \"4 mm\" (or 0.004)",
        ],
    );
    let (hint, fill) = (m.find("4 is 4 m"), m.find("would fill"));
    assert!(hint < fill && fill.is_some(), "{m}");
    // A case that holds them is warned: ten 0.5 m boulders in a 6 m drum 3 m long.
    let big = BASE
        .replace("radius = 0.06", "radius = 3")
        .replace("length = 0.03", "length = 3")
        .replace("0.015]", "1.5]")
        .replace("count = 40\nradius = 0.004", "count = 10\nradius = 0.5");
    let s = scene(&big);
    let warned: Vec<_> = s
        .warnings
        .iter()
        .filter(|w| w.contains("0.5 is 0.5 m"))
        .collect();
    assert_eq!(warned.len(), 1, "{:?}", s.warnings);
    assert!(warned[0].contains("\"0.5 mm\" (or 5e-4)"), "{}", warned[0]);
    assert!(scene(BASE).warnings.iter().all(|w| !w.contains("metres")));
}
