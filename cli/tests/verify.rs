//! The verification suite (`tumble verify`), one test per case at quick effort. Each case's
//! checks carry their expected value's source and their tolerance's reason (see
//! `cli/src/verify/cases.rs` and the generated docs/verification.md); a test fails with the table of
//! the checks that failed.

use tumble_cli::verify::{ALL, Effort, report};

fn run(name: &str) {
    let (_, case) = ALL
        .iter()
        .find(|(n, _)| *n == name)
        .expect("a case of that name");
    let result = case(Effort::Quick);
    assert!(!result.checks.is_empty(), "{name} has no checks");
    let failed: Vec<_> = result
        .checks
        .iter()
        .filter(|c| !c.passed())
        .cloned()
        .collect();
    if !failed.is_empty() {
        let shown = tumble_cli::verify::CaseResult {
            checks: failed,
            ..result.clone()
        };
        panic!("{}", report::table(&[shown]));
    }
}

#[test]
fn chung_ooi_test_1_elastic_head_on() {
    run("t1");
}

#[test]
fn chung_ooi_test_2_elastic_on_rigid_plane() {
    run("t2");
}

#[test]
fn chung_ooi_test_3_restitution_of_every_normal_model() {
    run("t3");
}

#[test]
fn chung_ooi_test_4_oblique_impacts() {
    run("t4");
}

#[test]
fn chung_ooi_test_5_varying_tangential_speed() {
    run("t5");
}

#[test]
fn chung_ooi_test_6_spin_against_a_plane() {
    run("t6");
}

#[test]
fn chung_ooi_test_7_counter_rotating_spheres() {
    run("t7");
}

#[test]
fn chung_ooi_test_8_spin_against_a_large_sphere() {
    run("t8");
}

#[test]
fn thornton_oblique_impact_curves() {
    run("thornton");
}

#[test]
fn history_corrections() {
    run("history");
}

#[test]
fn integrator_convergence() {
    run("convergence");
}

#[test]
fn energy_drift_over_many_bounces() {
    run("energy");
}

#[test]
fn hard_cases_end_with_a_verdict() {
    run("hard");
}

#[test]
fn stick_and_micro_slip_against_the_second_implementation() {
    run("microslip");
}
