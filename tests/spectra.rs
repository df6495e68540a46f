//! Collision-energy spectra (issue 24, item 2): a known sequence of impacts, counted in the
//! bins their energies `m* v_n^2 / 2` fall in, and the shell, lifter and end-plate contacts of
//! a lifter drum told apart.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use tumble::Vec3;
use tumble::api::features::spectra::Kind;

const R: f64 = 0.005;
const RHO: f64 = 2500.0;
const T: f64 = 0.05;

fn scratch(name: &str) -> PathBuf {
    common::scratch("spectra", name)
}

fn mass() -> f64 {
    tumble::api::material::sphere_mass(RHO, R)
}

/// Rows `(kind, low, high, collisions, frequency, at_least)` of `spectra/impacts.csv`.
fn rows(dir: &Path) -> Vec<(String, f64, f64, u64, f64, f64)> {
    let text = std::fs::read_to_string(dir.join("spectra/impacts.csv")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let f = |k: usize| c[k].parse::<f64>().unwrap();
            (
                c[0].to_string(),
                f(1),
                f(2),
                c[3].parse().unwrap(),
                f(4),
                f(5),
            )
        })
        .collect()
}

/// Three beads flying at a floor at 0.3, 1 and 2.5 m/s and two flying at each other at 0.5 m/s
/// each, with no gravity: each hits once, at the speed it was given (no force acts before the
/// contact), and flies off for good.
fn known_impacts() -> String {
    format!(
        "[simulation]\ndt = 1e-5\nduration = {T}\ngravity = [0, 0, 0]\nimpact_velocity = 2.5\n\n\
         [model]\nnormal = \"hertz\"\nnormal_damping = \"tsuji\"\ntangential = \"mindlin\"\n\n{}{}{}{}\
         [[wall]]\nname = \"floor\"\nkind = \"plane\"\nmaterial = \"floor\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n\
         [[particles]]\nmaterial = \"bead\"\nradius = {R}\n\
         positions = [[0, 0.02, 0], [0.05, 0.0105, 0], [0.1, 0.03, 0], [0.192, 0.05, 0], [0.208, 0.05, 0]]\n\
         velocities = [[0, -1, 0], [0, -0.3, 0], [0, -2.5, 0], [0.5, 0, 0], [-0.5, 0, 0]]\n\n\
         [impact_spectra]\nbins_per_decade = 5\n",
        material("bead", 1e7, 0.3, RHO),
        rigid("floor", 0.3),
        pair("bead", "bead", 0.3, 0.8),
        pair("bead", "floor", 0.3, 0.8),
    )
}

#[test]
fn a_known_sequence_of_impacts_fills_the_bins_of_its_energies() {
    let dir = scratch("known");
    let s = scene(&known_impacts());
    tumble::api::run(&s, &dir, 1, |_| {}).unwrap();
    let m = mass();
    // Theory: E = m* v_n^2 / 2, m* = m/2 for two equal beads closing at 1 m/s, m on a wall.
    let pp = 0.5 * (0.5 * m) * 1.0;
    let wall = [0.3, 1.0, 2.5].map(|v| 0.5 * m * v * v);
    // Bin k holds [10^(k/5), 10^((k+1)/5)): k = floor(5 log10 E). None of these energies is
    // within 5% of a bin's edge, so the rounding of the logarithm cannot move one.
    let bin = |e: f64| (5.0 * e.log10()).floor() as i32;
    let edge = |k: i32| 10f64.powf(k as f64 / 5.0);
    let rows = rows(&dir);
    let per_second = |n: f64| n / T;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    // Particle-particle: one row, its collision.
    let pp_rows: Vec<_> = rows.iter().filter(|r| r.0 == "particle-particle").collect();
    assert_eq!(pp_rows.len(), 1, "{rows:?}");
    let r = pp_rows[0];
    assert!(
        close(r.1, edge(bin(pp))) && close(r.2, edge(bin(pp) + 1)),
        "{r:?}"
    );
    assert_eq!(r.3, 1);
    assert!(
        close(r.4, per_second(1.0)) && close(r.5, per_second(1.0)),
        "{r:?}"
    );
    // The floor is neither shell nor lifter: every bin from the softest impact to the
    // hardest, empty ones included.
    let w: Vec<_> = rows
        .iter()
        .filter(|r| r.0 == "particle-other-wall")
        .collect();
    let (lo, hi) = (bin(wall[0]), bin(wall[2]));
    assert_eq!(w.len(), (hi - lo + 1) as usize, "{w:?}");
    for (row, k) in w.iter().zip(lo..=hi) {
        let n = wall.iter().filter(|&&e| bin(e) == k).count() as u64;
        let at_least = wall.iter().filter(|&&e| bin(e) >= k).count() as f64;
        assert!(
            close(row.1, edge(k)) && close(row.2, edge(k + 1)),
            "{row:?}"
        );
        assert_eq!(row.3, n, "bin {k}: {row:?}");
        assert!(close(row.4, per_second(n as f64)) || n == 0 && row.4 == 0.0);
        assert!(close(row.5, per_second(at_least)), "bin {k}: {row:?}");
    }
    assert!(
        !rows
            .iter()
            .any(|r| r.0 == "particle-shell" || r.0 == "particle-lifter")
    );
    // The summary: counts, mean energies and impact power.
    let summary = std::fs::read_to_string(dir.join("spectra/summary.csv")).unwrap();
    let line = |kind: &str| -> Vec<f64> {
        let l = summary.lines().find(|l| l.starts_with(kind)).unwrap();
        l.split(',').skip(1).map(|v| v.parse().unwrap()).collect()
    };
    let sum: f64 = wall.iter().sum();
    let other = line("particle-other-wall");
    assert_eq!(other[0], 3.0);
    assert!(
        close(other[2], sum / 3.0) && close(other[3], sum / T),
        "{other:?}"
    );
    let pair = line("particle-particle");
    assert!(close(pair[2], pp) && close(pair[3], pp / T), "{pair:?}");
    assert_eq!(line("particle-shell")[0], 0.0);
    // tumble analyze reads the table back and draws both figures.
    let (_, bins) = tumble::api::analysis::spectra::read(&dir).unwrap().unwrap();
    assert_eq!(bins.len(), rows.len());
    assert_eq!(bins[0].collisions, rows[0].3);
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).unwrap();
    tumble::api::analysis::spectra::plots(&plots, &dir).unwrap();
    for name in ["impact-spectra.png", "impact-spectra-cumulative.png"] {
        let png = std::fs::read(plots.join(name)).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{name}");
    }
}

/// A drum of 100 mm with four lifters at 0, 90, 180 and 270 degrees, meshed with its caps, as
/// the one shell wall; not turning during the test (it starts at 100 s).
fn drum(dir: &Path) -> tumble::api::Scene {
    let file = small_lifter_drum(dir);
    // 52.5 degrees: the middle of a shell facet (45 would be a crease between two).
    let (c, d) = (52.5f64.to_radians().cos(), 52.5f64.to_radians().sin());
    scene(&format!(
        "[simulation]\ndt = 1e-5\nduration = {T}\ngravity = [0, 0, 0]\nimpact_velocity = 1\n\n\
         [model]\nnormal = \"hertz\"\nnormal_damping = \"tsuji\"\ntangential = \"mindlin\"\n\n{}{}{}{}\
         [[wall]]\nname = \"drum\"\nkind = \"mesh\"\nmaterial = \"wall\"\nfile = \"{file}\"\n\
         rotation = {{ rpm = 60, start = 100, axis = [0, 0, 1], axis_point = [0, 0, 0] }}\n\n\
         [[particles]]\nmaterial = \"bead\"\nradius = {R}\n\
         positions = [[0.02, 0, 0], [{x}, {y}, 0], [0, 0, 0]]\n\
         velocities = [[1, 0, 0], [{c}, {d}, 0], [0, 0, 1]]\n\n\
         [output]\nshell_walls = [\"drum\"]\n\n[impact_spectra]\nto = 0.03\n",
        material("bead", 1e7, 0.3, RHO),
        material("wall", 1e8, 0.3, 1000.0),
        pair("bead", "bead", 0.3, 0.8),
        pair("bead", "wall", 0.3, 0.8),
        x = 0.02 * c,
        y = 0.02 * d,
    ))
}

#[test]
fn a_drum_tells_its_shell_its_lifters_and_its_caps_apart() {
    let dir = scratch("drum");
    let s = drum(&dir);
    // The triangles: the caps face along the axis, the shell's vertices are on the radius.
    let kinds = tumble::api::features::spectra::classify(&s.walls, &s.shell_walls);
    let tumble::api::features::spectra::WallKinds::Triangles(t) = &kinds[0] else {
        panic!("a mesh shell: {kinds:?}")
    };
    let tumble::api::wall::Shape::Mesh(mesh) = &s.walls[0].shape else {
        panic!("a mesh")
    };
    for (k, tri) in mesh.indices().iter().enumerate() {
        let v = tri.map(|i| mesh.vertices()[i as usize]);
        let r = v.map(|p| p.x.hypot(p.y));
        let expected = if v.iter().all(|p| (p.z - v[0].z).abs() < 1e-9) && v[0].z.abs() > 0.01 {
            Kind::OtherWall
        } else if r.iter().all(|&r| (r - 0.05).abs() < 1e-6) {
            Kind::Shell
        } else {
            Kind::Lifter
        };
        assert_eq!(t[k], expected, "triangle {k}: {v:?}");
    }
    // Each bead strikes once in the first 30 ms (after 17, 25 and 10 ms; the cap's bead is back
    // at the other cap after 35 ms): the lifter at 0 degrees, the shell at 52.5 (mid-facet), the
    // cap at z = 15 mm.
    tumble::api::run(&s, &dir.join("run"), 1, |_| {}).unwrap();
    let rows = rows(&dir.join("run"));
    let m = mass();
    for kind in ["particle-lifter", "particle-shell", "particle-other-wall"] {
        let of: Vec<_> = rows.iter().filter(|r| r.0 == kind).collect();
        assert_eq!(of.len(), 1, "{kind}: {rows:?}");
        // Head-on at 1 m/s: E = m / 2 in its bin.
        let e = 0.5 * m;
        assert!(
            of[0].1 <= e && e < of[0].2 && of[0].3 == 1,
            "{kind}: {of:?}, E = {e}"
        );
    }
    assert!(!rows.iter().any(|r| r.0 == "particle-particle"));
}

#[test]
fn the_spectra_window_and_bins_are_checked() {
    let base = known_impacts();
    for (edit, key) in [
        ("bins_per_decade = 0", "impact_spectra.bins_per_decade"),
        ("to = 0.0", "impact_spectra.to"),
        ("from = -1.0", "impact_spectra.from"),
        ("bins = 3", "bins"),
    ] {
        let text = base.replace("bins_per_decade = 5", edit);
        let e = rejection(&text).to_string();
        assert!(e.contains(key), "{edit}: {e}");
    }
    // Starting after the run's end: a note, no spectra.
    let s = scene(&base.replace("bins_per_decade = 5", "from = 1.0"));
    assert!(s.plugins.is_empty());
    assert!(
        s.notes.iter().any(|n| n.contains("[impact_spectra]")),
        "{:?}",
        s.notes
    );
}

#[test]
fn bins_follow_their_edges_exactly() {
    let spectra = tumble::api::features::spectra::Spectra::new(Vec::new(), 5, 1e-5);
    for k in -40..10 {
        let e = spectra.edge(k);
        assert_eq!(spectra.bin(e), k, "the edge of bin {k}");
        assert_eq!(spectra.bin(e * (1.0 - 1e-15)), k - 1);
        assert_eq!(spectra.bin(e * 1.1), k);
    }
    let _ = Vec3::ZERO;
}

/// Sets `stop` after step `at`: the run then checkpoints at that step and stops.
struct StopAt<'a> {
    at: u64,
    stop: &'a std::sync::atomic::AtomicBool,
}

impl tumble::api::Observer for StopAt<'_> {
    fn name(&self) -> &'static str {
        "stop_at"
    }

    fn begin(
        &mut self,
        _: &tumble::api::Simulation,
        _: Option<&tumble::api::SavedState>,
    ) -> Result<(), tumble::api::RunError> {
        Ok(())
    }

    fn after_step(
        &mut self,
        _: &tumble::api::Simulation,
        info: &tumble::api::StepInfo<'_>,
    ) -> Result<(), tumble::api::RunError> {
        if info.step == self.at {
            self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        Ok(())
    }
}

#[test]
fn a_run_stopped_just_before_or_at_a_collision_resumes_to_the_same_spectra() {
    let dir = scratch("resume");
    let s = scene(&known_impacts());
    let whole = dir.join("whole");
    tumble::api::run(&s, &whole, 1, |_| {}).unwrap();
    let expected = std::fs::read(whole.join("spectra/impacts.csv")).unwrap();
    // The two beads closing at 1 m/s over a 6 mm gap first touch at step 600 (t = 6 ms).
    for at in 597..=602 {
        let out = dir.join(format!("stop-{at}"));
        let stop = std::sync::atomic::AtomicBool::new(false);
        let options = tumble::api::RunOptions {
            threads: 1,
            resume: false,
            stop: Some(&stop),
            ..Default::default()
        };
        let mut observers = tumble::api::default_observers(&s, &out, |_| {});
        observers.push(Box::new(StopAt { at, stop: &stop }));
        let summary = tumble::api::run_observed(&s, &out, &options, observers).unwrap();
        assert!(summary.stopped.is_some());
        let resume = tumble::api::RunOptions {
            resume: true,
            ..Default::default()
        };
        tumble::api::run_with(&s, &out, &resume, |_| {}).unwrap();
        let got = std::fs::read(out.join("spectra/impacts.csv")).unwrap();
        assert_eq!(
            String::from_utf8_lossy(&got),
            String::from_utf8_lossy(&expected),
            "stopped after step {at}"
        );
    }
}
