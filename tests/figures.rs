//! The figures' geometry and labels (issue 23, item 6): the cross-section draws the walls where
//! they are, and the plots name what they show.

use std::path::Path;
use tumble::Vec3;
use tumble::api::analysis::drum::Drum;
use tumble::api::analysis::outline::section_outline;
use tumble::api::geometry::{DrumSpec, LifterProfile, Lifters};

/// Distance from `p` to the segment `a`-`b`.
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (d, q) = ([b[0] - a[0], b[1] - a[1]], [p[0] - a[0], p[1] - a[1]]);
    let f = ((q[0] * d[0] + q[1] * d[1]) / (d[0] * d[0] + d[1] * d[1])).clamp(0.0, 1.0);
    (q[0] - f * d[0]).hypot(q[1] - f * d[1])
}

#[test]
fn the_section_outline_of_the_lifter_drum_is_its_profile_turned_with_it() {
    let scene = tumble::api::load(Path::new("cases/lifter-drum.toml")).unwrap();
    let drum = Drum::of(&scene).unwrap();
    // The shell's cross-section as geometry/README.md says it was meshed: the extrusion of
    // this polygon, so the plane at mid-length cuts it in exactly the polygon.
    let spec = DrumSpec {
        diameter: 0.241,
        length: 0.064,
        segments: 180,
        lifters: Some(Lifters {
            count: 8,
            height: 0.012,
            width: 0.012,
            profile: LifterProfile::Rectangle,
        }),
    };
    let profile = spec.profile().unwrap();
    let perimeter: f64 = (0..profile.len())
        .map(|k| {
            let (a, b) = (profile[k], profile[(k + 1) % profile.len()]);
            (b[0] - a[0]).hypot(b[1] - a[1])
        })
        .sum();
    let tumble::api::Motion::Rotating(rotation) = scene.walls[0].motion else {
        panic!("the lifter drum's shell turns")
    };
    // Gravity is -y and the axis +z, so the section's axes are x (h) and y (v). At t = 0 the
    // shell has not turned; at 1.7 s (start 1 s, 0.5 s ramp) it has.
    assert_eq!(drum.section_axes(), (Vec3::X, Vec3::Y));
    for t in [0.0, 1.7] {
        let angle = rotation.angle(t);
        let (s, c) = angle.sin_cos();
        let turned: Vec<[f64; 2]> = profile
            .iter()
            .map(|p| [c * p[0] - s * p[1], s * p[0] + c * p[1]])
            .collect();
        let outline = section_outline(&scene.walls, &drum, t);
        let mut length = 0.0;
        for line in &outline {
            for w in line.windows(2) {
                length += (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
            }
            for &(h, v) in line {
                // On the turned polygon, to the rounding of the binary STL's f32 coordinates:
                // half an ulp at 0.12 m is 3.7e-9 m per coordinate, 5.3e-9 m in the plane
                // (the cut interpolates between two such corners, so it stays within that).
                let gap = (0..turned.len())
                    .map(|k| to_segment([h, v], turned[k], turned[(k + 1) % turned.len()]))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    gap < 5.3e-9,
                    "t = {t}: ({h}, {v}) is {gap} m off the profile"
                );
            }
        }
        // And all of it: the cut's length is the polygon's perimeter (the end caps, normal to
        // the axis at the drum's ends, are not cut), each segment's length off by at most its
        // two ends' rounding.
        let pieces: usize = outline.iter().map(|l| l.len() - 1).sum();
        assert!(
            (length - perimeter).abs() < 2.0 * 5.3e-9 * pieces as f64,
            "t = {t} (angle {angle}): cut {length} m, perimeter {perimeter} m"
        );
    }
}

#[test]
fn every_plotted_column_has_a_readable_name() {
    let names: Vec<String> = tumble::api::features::observe::COLUMNS
        .iter()
        .map(|c| c.0.to_string())
        .filter(|c| c != "t" && c != "revolutions")
        .chain(["wall_shell_fx".into(), "wall_front_torque".into()])
        .collect();
    for n in names {
        let d = tumble::api::analysis::plots::describe(&n);
        assert!(!d.contains('_') || d.contains("wall "), "{n}: {d}");
        assert_ne!(d, n);
    }
    assert_eq!(
        tumble::api::analysis::plots::describe("wall_shell_fx"),
        "wall shell, x force"
    );
    // The column is the charge's moment on the drum (SPEC section 9), negative while the
    // drive does work: not the drive's torque, its opposite.
    assert_eq!(
        tumble::api::analysis::plots::describe("torque"),
        "torque of the charge on the drum"
    );
}

#[test]
fn the_mixing_plot_is_drawn_from_its_points() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("figures-mixing");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let points: Vec<(f64, f64)> = (0..20)
        .map(|k| (0.1 * k as f64, 1.0 - 0.9f64.powi(k)))
        .collect();
    tumble::api::analysis::plots::mixing(&dir, &points, [1.0, 2.0]).unwrap();
    let png = std::fs::read(dir.join("mixing.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
}
