//! The shipped lab ball mill (cases/ball-mill.toml) run briefly and analysed (issue 40, items
//! 2-4): the summary has the charge's shape, the cataract, the power beside Morrell's
//! C-model, and the charge-shape figure. The physics of the readings is tested in
//! src/run/analysis/charge.rs against shapes of known toe, shoulder and centroid; this test
//! checks that a real mill run gives them all, in the quadrants where a cataracting charge
//! has them, and that charge.csv has every window snapshot.

use std::path::Path;
use tumble::api::analysis::summary::{AnalyzeOptions, analyze, write_plots};

#[test]
fn the_ball_mill_summary_reads_the_charge_and_its_power() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let case = repo.join("cases/ball-mill.toml");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ball-mill");
    let _ = std::fs::remove_dir_all(&dir);
    // The drive reaches speed at 1 s; half a second of it is enough for the readings to exist.
    let text = std::fs::read_to_string(&case)
        .unwrap()
        .replace("duration = 5.0", "duration = 1.6")
        .replace("vtk_every = 1000", "vtk_every = 500");
    let scene = tumble::api::load_str(&text, &case).unwrap();
    tumble::api::run(&scene, &dir, 2, |_| {}).unwrap();
    let options = AnalyzeOptions {
        case: Some(case.clone()),
        from: Some(1.1),
        ..Default::default()
    };
    let s = analyze(&dir, &options).unwrap();
    let mill = s.mill.as_ref().expect("a mill summary");
    // A cataracting charge: the toe below the far horizontal, the shoulder above the rising
    // side's, the head above the axis, the impact toe on the far side.
    assert!((180.0..270.0).contains(&mill.toe.mean), "{mill:?}");
    assert!((0.0..90.0).contains(&mill.shoulder.mean), "{mill:?}");
    assert!(mill.head_height.mean > 0.0, "{mill:?}");
    let impact = mill.impact_toe.as_ref().expect("an impact toe");
    assert!((90.0..270.0).contains(&impact.mean), "{impact:?}");
    // The filling the case asked for, of pi R^2 L (the case's J = 0.35 is of the free volume,
    // 1.4% smaller: its lifters), and 75% of critical speed.
    assert!(
        (mill.filling - 0.35 * (1.0 - 0.014)).abs() < 0.005,
        "{}",
        mill.filling
    );
    assert!(
        (mill.speed_fraction - 0.75).abs() < 0.001,
        "{}",
        mill.speed_fraction
    );
    assert!(mill.morrell.is_some() && mill.power.is_some_and(|p| p > 0.0));
    let rows = std::fs::read_to_string(dir.join("charge.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows - 1, mill.snapshots);
    assert_eq!(mill.snapshots, s.window_snapshots);
    write_plots(&dir, &s, &options).unwrap();
    assert!(dir.join("plots/charge-shape.png").exists());
    let md = tumble::api::analysis::summary::markdown(&s);
    assert!(md.contains("Charge shape over") && md.contains("Morrell's C-model at this mill"));
}
