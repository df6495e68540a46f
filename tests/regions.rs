//! The region observers (issue 39, proof of the plug-in points): `[region_statistics]` and
//! `[residence_time]` against scenes whose answers follow from uniform motion and from the
//! particles' placement, their resume from a checkpoint, and their refusals.

mod common;
use common::*;
use std::collections::BTreeMap;
use std::path::Path;
use tumble::api::RunOptions;

const DT: f64 = 1e-4;

/// Three spheres in free flight along x through x in [0, 0.1], no gravity, in lanes 0.05 m
/// apart: steel at 2 and 4 m/s, glass at 1 m/s, each entering x = 0 at t = 0.01 s + dt/2 (the
/// middle of step 101), for 1000 steps (dt is far above the contacts' limit, which no contact
/// meets). `extra` is appended.
fn flight(extra: &str) -> String {
    let start = |v: f64| -v * (0.01 + 0.5 * DT);
    format!(
        "[simulation]\ndt = {DT}\nduration = 0.1\ngravity = [0, 0, 0]\noutput_every = 100\n\
         allow_large_dt = true\n\
         domain = {{ min = [-1, -1, -1], max = [1, 1, 1] }}\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n{}{}{}{}{}\
         [[particles]]\nmaterial = \"steel\"\nradius = 0.005\n\
         positions = [[{}, 0, 0], [{}, 0.05, 0]]\nvelocities = [[2, 0, 0], [4, 0, 0]]\n\n\
         [[particles]]\nmaterial = \"glass\"\nradius = 0.005\n\
         positions = [[{}, 0.1, 0]]\nvelocities = [[1, 0, 0]]\n\n{extra}",
        material("steel", 2e11, 0.3, 7800.0),
        material("glass", 6e10, 0.25, 2500.0),
        pair("steel", "steel", 0.3, 0.8),
        pair("steel", "glass", 0.3, 0.8),
        pair("glass", "glass", 0.3, 0.8),
        start(2.0),
        start(4.0),
        start(1.0),
    )
}

/// A box over the spheres' lanes from x = 0 to 0.1, and a grid of its two halves along x.
const REGIONS: &str = "regions = [\n  { name = \"box\", kind = \"box\", min = [0, -0.1, -0.1], \
    max = [0.1, 0.2, 0.1] },\n  { name = \"g\", kind = \"grid\", min = [0, -0.1, -0.1], \
    max = [0.1, 0.2, 0.1], cells = [2, 1, 1] },\n]\n";

/// [`REGIONS`] and a box no sphere enters.
const WITH_EMPTY: &str = "regions = [\n  { name = \"box\", kind = \"box\", min = [0, -0.1, -0.1], \
    max = [0.1, 0.2, 0.1] },\n  { name = \"g\", kind = \"grid\", min = [0, -0.1, -0.1], \
    max = [0.1, 0.2, 0.1], cells = [2, 1, 1] },\n  { name = \"far\", kind = \"box\", \
    min = [0, 0.5, 0], max = [0.1, 0.6, 0.1] },\n]\n";

/// The rows of a CSV file: its header's names to each row's fields.
fn csv(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|h| h.trim_matches('"').to_string())
        .collect();
    lines
        .map(|l| {
            let fields = l.split(',').map(|f| f.trim_matches('"').to_string());
            header.iter().cloned().zip(fields).collect()
        })
        .collect()
}

fn number(row: &BTreeMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap()
}

#[test]
fn each_particle_spends_in_each_region_the_time_uniform_motion_gives() {
    let s = scene(&flight(&format!("[residence_time]\nbins = 7\n{REGIONS}")));
    let out = scratch("regions", "residence");
    tumble::api::run(&s, &out, 1, |_| {}).unwrap();
    // Inside from step 101 until the step whose middle is at t = 0.01 + L / v: 0.1 m at 2 m/s
    // is 500 steps, at 4 m/s 250, at 1 m/s the 900 steps left (it leaves at t = 0.11 s). The
    // halves of the grid take half each, but the glass sphere's second half is cut at 400.
    let rows = csv(&out.join("regions/residence_particles.csv"));
    let expected = [
        ("steel", [500, 250, 250]),
        ("steel", [250, 125, 125]),
        ("glass", [900, 500, 400]),
    ];
    let ids = particle_ids(&rows);
    assert_eq!(ids.len(), 3);
    for (id, (material, steps)) in ids.iter().zip(expected) {
        let mine: Vec<_> = rows.iter().filter(|r| &r["id"] == id).collect();
        assert_eq!(
            mine.len(),
            3,
            "particle {id}: one row per region it entered"
        );
        for (region, n) in ["box", "g[0][0][0]", "g[1][0][0]"].iter().zip(steps) {
            let row = mine.iter().find(|r| r["region"] == *region).unwrap();
            assert_eq!(row["material"], material);
            // Up to round-off of steps x dt (the counts are whole steps).
            let t = number(row, "time");
            assert!(
                (t - n as f64 * DT).abs() < 1e-12,
                "{region}: {t} for {row:?}"
            );
        }
    }
    // The histograms: 7 bins of 0.1/7 s. In the box, steel at 0.05 s (bin 3) and 0.025 s
    // (bin 1), glass at 0.09 s (bin 6).
    let hist = csv(&out.join("regions/residence.csv"));
    let in_box = |material: &str| -> Vec<u64> {
        hist.iter()
            .filter(|r| r["region"] == "box" && r["material"] == material)
            .map(|r| r["particles"].parse().unwrap())
            .collect()
    };
    assert_eq!(in_box("steel"), [0, 1, 0, 1, 0, 0, 0]);
    assert_eq!(in_box("glass"), [0, 0, 0, 0, 0, 0, 1]);
    let last = hist.iter().rfind(|r| r["region"] == "box").unwrap();
    assert!((number(last, "to") - 0.1).abs() < 1e-15, "{last:?}");
    assert!(out.join("regions/residence.png").is_file());
}

/// The particles' ids in the order of `residence_particles.csv`'s rows.
fn particle_ids(rows: &[BTreeMap<String, String>]) -> Vec<String> {
    let mut ids: Vec<String> = rows.iter().map(|r| r["id"].clone()).collect();
    ids.dedup();
    ids
}

#[test]
fn a_grid_of_many_cells_keeps_only_the_cells_each_particle_entered() {
    // The box as 100 x 1000 cells (the most a grid may have): each sphere crosses the cells
    // of its lane along x, 1 mm each. Steel at 2 m/s enters each in the middle of a step and
    // stays 5 steps; steel at 4 m/s crosses all 100; glass at 1 m/s reaches x = 0.09 m by the
    // run's end: 90 cells of 10 steps. Each one's times add up to its time in the box.
    let fine = "regions = [{ name = \"fine\", kind = \"grid\", min = [0, -0.1, -0.1], \
                max = [0.1, 0.2, 0.1], cells = [100, 1000, 1] }]\n";
    let s = scene(&flight(&format!("[residence_time]\n{fine}")));
    let out = scratch("regions", "fine-grid");
    tumble::api::run(&s, &out, 1, |_| {}).unwrap();
    let rows = csv(&out.join("regions/residence_particles.csv"));
    let ids = particle_ids(&rows);
    let expected = [(100, 500, Some(5)), (100, 250, None), (90, 900, Some(10))];
    assert_eq!(ids.len(), 3);
    for (id, (cells, total, each)) in ids.iter().zip(expected) {
        let times: Vec<f64> = rows
            .iter()
            .filter(|r| &r["id"] == id)
            .map(|r| number(r, "time"))
            .collect();
        assert_eq!(times.len(), cells, "particle {id}: cells entered");
        let sum: f64 = times.iter().sum();
        // Up to round-off of the sum of 100 times, each steps x dt.
        assert!(
            (sum - total as f64 * DT).abs() < 1e-12,
            "particle {id}: {sum} s"
        );
        if let Some(n) = each {
            let off = times.iter().find(|t| (*t - n as f64 * DT).abs() > 1e-12);
            assert!(
                off.is_none(),
                "particle {id}: a cell of {off:?} s, not {n} steps"
            );
        }
    }
}

#[test]
fn region_statistics_count_weigh_and_average_what_is_in_each_region() {
    // Samples every 0.02 s (200 steps). At t = 0.04 s the steel spheres, from x = -0.0201
    // and -0.0402, are at x = 0.0599 (in the box's second half) and 0.1198 (past it), and the
    // glass one, from -0.01005, at 0.02995 (its first half).
    let text = flight(&format!("[region_statistics]\nevery = 0.02\n{WITH_EMPTY}"));
    let s = scene(&text);
    let out = scratch("regions", "statistics");
    tumble::api::run(&s, &out, 1, |_| {}).unwrap();
    let rows = csv(&out.join("regions/statistics.csv"));
    assert_eq!(rows.len(), 5 * 4, "5 samples of 4 regions");
    let at = |t: f64, region: &str| {
        rows.iter()
            .find(|r| (number(r, "time") - t).abs() < 1e-9 && r["region"] == region)
            .unwrap_or_else(|| panic!("no row at {t} for {region}"))
    };
    let steel = tumble::api::material::sphere_mass(7800.0, 0.005);
    let glass = tumble::api::material::sphere_mass(2500.0, 0.005);
    let r = at(0.04, "box");
    assert_eq!(r["count"], "2");
    assert!((number(r, "mass_steel") - steel).abs() <= 1e-15 * steel);
    assert!((number(r, "mass_glass") - glass).abs() <= 1e-15 * glass);
    // Mass-weighted: (2 m_steel + 1 m_glass) / (m_steel + m_glass) along x.
    let v = (2.0 * steel + glass) / (steel + glass);
    assert!((number(r, "velocity_x") - v).abs() < 1e-12, "{r:?}");
    assert_eq!(number(r, "velocity_y"), 0.0);
    assert_eq!(number(r, "coordination"), 0.0, "nothing touches");
    // The grid's cells: the steel sphere at x = 0.06 is in the second, glass in the first.
    assert_eq!(at(0.04, "g[0][0][0]")["count"], "1");
    assert_eq!(at(0.04, "g[1][0][0]")["mass_glass"], "0");
    // Where nothing is: no velocity or coordination.
    let empty = at(0.04, "far");
    assert_eq!(empty["count"], "0");
    assert_eq!(empty["velocity_x"], "");
    assert_eq!(empty["coordination"], "");
    for f in ["count", "speed", "coordination"] {
        assert!(out.join(format!("regions/{f}.png")).is_file(), "{f}.png");
    }
}

#[test]
fn coordination_counts_contacts_with_particles_and_walls() {
    // Two spheres just touching each other and a floor, moving into both at 1 cm/s: in
    // contact with both from the first step on (for far longer than the run's 10 steps, the
    // contact lasting about 0.3 ms), 2 contacts each; and one at rest, touching nothing.
    let text = format!(
        "[simulation]\ndt = 1e-6\nduration = 1e-5\ngravity = [0, 0, 0]\noutput_every = 10\n\
         domain = {{ min = [-1, -1, -1], max = [1, 1, 1] }}\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n{}{}{}{}\
         [[wall]]\nname = \"floor\"\nkind = \"plane\"\nmaterial = \"floor\"\npoint = [0, 0, 0]\n\
         normal = [0, 1, 0]\n\n\
         [[particles]]\nmaterial = \"bead\"\nradius = 0.005\n\
         positions = [[0, 0.005, 0], [0.01, 0.005, 0], [0.05, 0.02, 0]]\n\
         velocities = [[0.01, -0.01, 0], [-0.01, -0.01, 0], [0, 0, 0]]\n\n\
         [region_statistics]\nevery = 1e-6\nregions = [\n  {{ name = \"pair\", kind = \"box\", \
         min = [-0.01, -0.01, -0.01], max = [0.012, 0.01, 0.01] }},\n  {{ name = \"all\", kind = \
         \"box\", min = [-1, -1, -1], max = [1, 1, 1] }},\n]\n",
        material("bead", 1e7, 0.3, 2500.0),
        rigid("floor", 0.3),
        pair("bead", "bead", 0.3, 0.8),
        pair("bead", "floor", 0.3, 0.8),
    );
    let s = scene(&text);
    let out = scratch("regions", "coordination");
    tumble::api::run(&s, &out, 1, |_| {}).unwrap();
    let rows = csv(&out.join("regions/statistics.csv"));
    let first = |region: &str| rows.iter().find(|r| r["region"] == region).unwrap();
    // Each sphere touches the floor (centre 4.99 mm up, radius 5 mm) and its neighbour.
    assert_eq!(number(first("pair"), "coordination"), 2.0);
    assert_eq!(number(first("all"), "coordination"), 4.0 / 3.0);
}

#[test]
fn a_resumed_run_writes_the_uninterrupted_runs_region_files() {
    let extra = format!(
        "[output]\ncheckpoint_every = 400\n\n[residence_time]\nbins = 7\n{REGIONS}\n\
         [region_statistics]\nevery = 0.005\n{REGIONS}"
    );
    let s = scene(&flight(&extra));
    let (whole, cut) = (
        scratch("regions", "resume-whole"),
        scratch("regions", "resume-cut"),
    );
    tumble::api::run(&s, &whole, 1, |_| {}).unwrap();
    tumble::api::run(&s, &cut, 1, |_| {}).unwrap();
    // Back to the checkpoint at step 400: the later ones go, and the region files.
    for f in std::fs::read_dir(cut.join("checkpoints")).unwrap() {
        let path = f.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if name.starts_with("step-") && name != "step-000000000400.tck" {
            std::fs::remove_file(&path).unwrap();
        }
    }
    assert!(cut.join("checkpoints/step-000000000400.tck").is_file());
    std::fs::remove_dir_all(cut.join("regions")).unwrap();
    let resume = RunOptions {
        resume: true,
        ..RunOptions::default()
    };
    tumble::api::run_with(&s, &cut, &resume, |_| {}).unwrap();
    for f in ["statistics.csv", "residence.csv", "residence_particles.csv"] {
        let a = std::fs::read(whole.join("regions").join(f)).unwrap();
        let b = std::fs::read(cut.join("regions").join(f)).unwrap();
        assert!(a == b, "{f} differs after the resume");
    }
}

#[test]
fn bad_regions_are_refused_naming_the_entry_and_the_fix() {
    for (regions, key, says) in [
        (
            "[{ name = \"a\", kind = \"box\", min = [0, 0, 0], max = [1, -1, 1] }]",
            "residence_time.regions[0].max",
            "must exceed min",
        ),
        (
            "[{ name = \"a\", kind = \"cone\" }]",
            "residence_time.regions[0].kind",
            "\"box\", \"sector\" or \"grid\"",
        ),
        (
            "[{ kind = \"box\", min = [0, 0, 0], max = [1, 1, 1] }]",
            "residence_time.regions[0].name",
            "needs a name",
        ),
        (
            "[{ name = \"a\", kind = \"box\", min = [0, 0, 0], max = [1, 1, 1], radius = 1 }]",
            "residence_time.regions[0].radius",
            "no key `radius`",
        ),
        (
            "[{ name = \"s\", kind = \"sector\", centre = [0, 0, 0], axis = [0, 1, 0], \
             radius = [0, 1], angle = [0, 90], length = 1 }]",
            "residence_time.regions[0].zero",
            "gravity is along the axis",
        ),
        (
            "[{ name = \"s\", kind = \"sector\", centre = [0, 0, 0], axis = [0, 0, 1], \
             radius = [0.5, 0.2], angle = [0, 90], length = 1 }]",
            "residence_time.regions[0].radius",
            "inner < outer",
        ),
        (
            "[{ name = \"a\", kind = \"box\", min = [0, 0, 0], max = [1, 1, 1] }, \
             { name = \"a\", kind = \"box\", min = [0, 0, 0], max = [1, 1, 1] }]",
            "residence_time.regions",
            "two regions are named \"a\"",
        ),
        ("[]", "residence_time.regions", "empty"),
    ] {
        let text = flight(&format!("[residence_time]\nregions = {regions}\n"))
            .replace("gravity = [0, 0, 0]", "gravity = [0, -9.81, 0]");
        let e = rejection(&text);
        assert!(
            e.problems
                .iter()
                .any(|p| p.key == key && p.message.contains(says)),
            "{regions}: {e}"
        );
    }
}
