//! Wear campaigns (issue 24, item 4): the worn profile of an interval against the documented
//! vertex rule computed here from the interval's own table, a campaign restarted from an
//! interval (and from inside one) giving the bytes of one run through, and the refusal of a
//! step too large for the mesh.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use tumble::Vec3;

fn scratch(name: &str) -> PathBuf {
    common::scratch("campaign", name)
}

fn run(s: &tumble::api::Scene, out: &Path, options: &tumble::api::RunOptions<'_>) {
    tumble::api::campaign::run_campaign(s, out, options, |_, _| {}).unwrap();
}

/// Every file the comparison covers: the campaign table, and per interval the final state, the
/// liner loads and the worn liner.
fn results(out: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files = vec!["campaign.csv".to_string()];
    for k in 0..3 {
        for f in ["final.csv", "liner/drum_0.csv", "worn/drum.stl", "wear.csv"] {
            files.push(format!("interval-{k}/{f}"));
        }
    }
    files
        .into_iter()
        .map(|f| {
            let bytes = std::fs::read(out.join(&f)).unwrap_or_else(|e| panic!("{f}: {e}"));
            (f, bytes)
        })
        .collect()
}

const ACCELERATION: f64 = 1e6;

#[test]
fn a_campaign_wears_the_profile_by_the_documented_rule_and_restarts_bit_for_bit() {
    let dir = scratch("through");
    let s = scene(&campaign_case(&dir, ACCELERATION));
    let whole = dir.join("whole");
    run(&s, &whole, &Default::default());
    let expected = results(&whole);
    // The table: three intervals, each with some wear.
    let table = std::fs::read_to_string(whole.join("campaign.csv")).unwrap();
    let rows: Vec<Vec<f64>> = table
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("interval"))
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3, "{table}");
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[0], k as f64);
        assert!((r[1] - (0.1 + 0.05 * k as f64)).abs() < 1e-12, "{r:?}");
        assert!(r[5] > 0.0 && r[7] > 0.0, "interval {k} wore nothing: {r:?}");
    }

    // Interval 0's worn liner against the vertex rule of docs/liners.md, computed here from
    // its own table: d_v = sum A d / sum A over the vertex's triangles, n_v their
    // area-weighted normal into the wall, v' = v + f d_v n_v, stored in single precision.
    let tumble::api::wall::Shape::Mesh(mesh) = &s.walls[0].shape else {
        panic!("a mesh")
    };
    let text = std::fs::read_to_string(whole.join("interval-0/liner/drum_0.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let (depth, area) = (col("wear_depth"), col("area"));
    let normal =
        |r: &Vec<f64>| Vec3::new(r[col("normal_x")], r[col("normal_y")], r[col("normal_z")]);
    let force = |r: &Vec<f64>| Vec3::new(r[col("force_x")], r[col("force_y")], r[col("force_z")]);
    // The particles push the wall along +normal or -normal (one orientation for the mesh).
    let push: f64 = rows.iter().map(|r| force(r).dot(normal(r)) * r[area]).sum();
    let into = push.signum();
    let n_v = mesh.vertices().len();
    let (mut sum_a, mut sum_ad, mut sum_n) =
        (vec![0.0; n_v], vec![0.0; n_v], vec![Vec3::ZERO; n_v]);
    for (t, ids) in mesh.indices().iter().enumerate() {
        let r = &rows[t];
        for &k in ids {
            sum_a[k as usize] += r[area];
            sum_ad[k as usize] += r[area] * r[depth];
            sum_n[k as usize] += r[area] * into * normal(r);
        }
    }
    let worn = tumble::api::wall::stl::read(&whole.join("interval-0/worn/drum.stl")).unwrap();
    let mut moved = 0;
    let mut largest: f64 = 0.0;
    let mut outwards = 0;
    for (t, ids) in mesh.indices().iter().enumerate() {
        for (c, &k) in ids.iter().enumerate() {
            let k = k as usize;
            let d = if sum_ad[k] > 0.0 {
                sum_ad[k] / sum_a[k]
            } else {
                0.0
            };
            let want = mesh.vertices()[k] + ACCELERATION * d * sum_n[k].normalize_or_zero();
            // The sums' order and the STL's single precision (half an ulp at 0.05 m is 2e-9 m).
            let got = worn[t][c];
            assert!((got - want).length() < 4e-9, "vertex {k}: {got} vs {want}");
            if d > 0.0 {
                moved += 1;
                largest = largest.max(ACCELERATION * d);
                // Worn away from the charge: a vertex of the shell between the lifters (on
                // the radius; at a cap's rim, whose normal adds only along the axis) moves
                // outwards.
                let v = mesh.vertices()[k];
                let radius = |p: Vec3| p.x.hypot(p.y);
                if (radius(v) - 0.05).abs() < 1e-6 {
                    assert!(
                        radius(got) > radius(v),
                        "vertex {k} moved inwards: {v} -> {got}"
                    );
                    outwards += 1;
                }
            }
        }
    }
    assert!(moved > 100, "only {moved} vertex corners moved");
    assert!(
        outwards > 20,
        "only {outwards} shell vertex corners checked"
    );
    // Worn by more than the STL's rounding, so that the comparison above means something.
    assert!(largest > 1e-5, "the largest move is {largest} m");

    // Interval 1's snapshots start at its own start, with the worn liner.
    let pvd = std::fs::read_to_string(whole.join("interval-1/particles.pvd")).unwrap();
    let first: f64 = pvd
        .split("timestep=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .unwrap()
        .parse()
        .unwrap();
    assert!((first - 0.15).abs() < 1e-12, "{first}");

    // tumble analyze of interval 1 sees the liner it ran on: interval 0's worn one.
    let s1 = tumble::api::analysis::summary::load_scene(&whole.join("interval-1"), None).unwrap();
    let tumble::api::wall::Shape::Mesh(m1) = &s1.walls[0].shape else {
        panic!("a mesh")
    };
    for (t, ids) in m1.indices().iter().enumerate() {
        for (c, &k) in ids.iter().enumerate() {
            assert_eq!(m1.vertices()[k as usize], worn[t][c]);
        }
    }

    // tumble analyze of the campaign's folder: the table and both figures.
    let md = tumble::api::analysis::campaign::analyze(&whole, None).unwrap();
    assert_eq!(
        md.lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| interval"))
            .count(),
        3,
        "{md}"
    );
    for name in ["campaign-power.png", "campaign-profile-drum.png"] {
        let png = std::fs::read(whole.join("plots").join(name)).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{name}");
    }

    // Restarted from the end of interval 0: interval 0 kept, the rest gone.
    let restart = dir.join("restart");
    std::fs::create_dir_all(&restart).unwrap();
    copy_dir(&whole.join("interval-0"), &restart.join("interval-0"));
    let resume = tumble::api::RunOptions {
        resume: true,
        ..Default::default()
    };
    run(&s, &restart, &resume);
    assert_eq!(results(&restart), expected);

    // Stopped inside interval 1 (at its first checkpoint after step 6000) and resumed.
    let stopped = dir.join("stopped");
    let stop = std::sync::atomic::AtomicBool::new(false);
    let options = tumble::api::RunOptions {
        stop: Some(&stop),
        ..Default::default()
    };
    let summary = tumble::api::campaign::run_campaign(&s, &stopped, &options, |k, p| {
        if k == 1 && p.step >= 6000 {
            stop.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    })
    .unwrap();
    assert!(
        summary.stopped.is_some() && summary.done == 1,
        "{summary:?}"
    );
    run(&s, &stopped, &resume);
    assert_eq!(results(&stopped), expected);
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

#[test]
fn a_wear_step_too_large_for_the_mesh_is_refused_with_a_smaller_factor() {
    let dir = scratch("refused");
    let s = scene(&campaign_case(&dir, 1e13));
    let e =
        tumble::api::campaign::run_campaign(&s, &dir.join("out"), &Default::default(), |_, _| {})
            .unwrap_err()
            .to_string();
    assert!(e.contains("interval 0, wall drum"), "{e}");
    assert!(e.contains("lower [wear_campaign] acceleration to"), "{e}");
    // Nothing worn was written for the refused interval.
    assert!(!dir.join("out/interval-0/worn/drum.stl").exists());
    assert!(!dir.join("out/interval-0/wear.csv").exists());
}

#[test]
fn a_campaign_needs_wear_and_a_duration_that_is_its_end() {
    let dir = scratch("errors");
    let base = campaign_case(&dir, ACCELERATION);
    for (from, to, parts) in [
        (
            "duration = 0.25",
            "duration = 0.3",
            vec!["simulation.duration", "set duration = 0.25"],
        ),
        (
            "intervals = 3",
            "intervals = 0",
            vec!["wear_campaign.intervals"],
        ),
        (
            "[liner_loads]\n",
            "[liner_loads]\nevery = 0.01\n",
            vec!["liner_loads", "remove from, to and every"],
        ),
        (
            "acceleration = 1e6",
            "acceleration = -1",
            vec!["wear_campaign.acceleration"],
        ),
    ] {
        assert!(base.contains(from), "{from}");
        let e = rejection(&base.replace(from, to)).to_string();
        for part in parts {
            assert!(e.contains(part), "{part} not in {e}");
        }
    }
}

/// The collision spectra of a campaign's intervals classify the liner's triangles once, from
/// the unworn liner: once the shell has worn (its vertices off the radius by more than the
/// classification's tolerance), its hits still count as the shell's, not the lifters'
/// (issue 40's notes: interval 1 had counted shell 0 and lifter 13,623 hits).
#[test]
fn a_worn_shell_still_counts_as_the_shell_in_the_spectra() {
    let dir = scratch("classes");
    // Five times the other tests' factor: enough to move the shell off its radius.
    let text = campaign_case(&dir, 5.0 * ACCELERATION)
        .replace("[liner_loads]\n", "[liner_loads]\n\n[impact_spectra]\n");
    let s = scene(&text);
    let out = dir.join("out");
    run(&s, &out, &Default::default());
    // After interval 0 some shell vertex (on the radius 0.05 m) has moved off it by more than
    // the share of the radius that makes a triangle the shell's.
    let tumble::api::wall::Shape::Mesh(mesh) = &s.walls[0].shape else {
        panic!("a mesh")
    };
    let worn = tumble::api::wall::stl::read(&out.join("interval-0/worn/drum.stl")).unwrap();
    let radius = |p: Vec3| p.x.hypot(p.y);
    let mut off: f64 = 0.0;
    for (t, ids) in mesh.indices().iter().enumerate() {
        for (c, &k) in ids.iter().enumerate() {
            if (radius(mesh.vertices()[k as usize]) - 0.05).abs() < 1e-6 {
                off = off.max((radius(worn[t][c]) - 0.05).abs() / 0.05);
            }
        }
    }
    let tolerance = tumble::api::features::spectra::SHELL_TOLERANCE;
    assert!(
        off > tolerance,
        "the shell moved {off:e} of its radius only"
    );
    // Interval 1 runs on that liner: its shell hits are counted as the shell's.
    let hits = |k: u32, kind: &str| -> u64 {
        let path = out.join(format!("interval-{k}/spectra/summary.csv"));
        let text = std::fs::read_to_string(&path).unwrap();
        let line = text.lines().find(|l| l.starts_with(kind)).unwrap();
        line.split(',').nth(1).unwrap().parse().unwrap()
    };
    // A second count of interval 1's shell hits: the contacts begun per triangle of its liner
    // loads, summed over the triangles of each classification (a contact at an edge is shared
    // there, so the sums are near the spectra's, not equal).
    let text = std::fs::read_to_string(out.join("interval-1/liner/drum_0.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "contacts").unwrap();
    let begun: Vec<f64> = lines
        .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
        .collect();
    let kinds = |vertices: &[Vec3]| {
        let z = Vec3::new(0.0, 0.0, 1.0);
        tumble::api::features::spectra::triangle_kinds(vertices, mesh.indices(), Vec3::ZERO, z)
    };
    let mut worn_vertices = mesh.vertices().to_vec();
    for (t, ids) in mesh.indices().iter().enumerate() {
        for (c, &k) in ids.iter().enumerate() {
            worn_vertices[k as usize] = worn[t][c];
        }
    }
    let shell = tumble::api::features::spectra::Kind::Shell;
    let on = |kinds: &[tumble::api::features::spectra::Kind]| -> f64 {
        (0..begun.len())
            .filter(|&t| kinds[t] == shell)
            .map(|t| begun[t])
            .sum()
    };
    let (unworn, reclassified) = (on(&kinds(mesh.vertices())), on(&kinds(&worn_vertices)));
    let counted = hits(1, "particle-shell,") as f64;
    // The worn liner's own classes would move a share of the shell's hits to the lifters.
    assert!(reclassified < 0.85 * unworn, "{reclassified} vs {unworn}");
    assert!(
        (counted - unworn).abs() < (counted - reclassified).abs(),
        "interval 1 counted {counted} shell hits: the unworn classes give {unworn}, the worn \
         ones {reclassified}"
    );
}
