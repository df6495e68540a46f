//! The run loop calls its observers: a caller's own observer runs beside the outputs of every
//! run, sees every step, the shared samples, each checkpoint and the end.

mod common;
use common::*;
use std::path::Path;
use std::sync::{Arc, Mutex};
use tumble::api::RunError;
use tumble::api::SavedState;
use tumble::api::Simulation;
use tumble::api::{Observer, StepInfo};
use tumble::api::{RunOptions, default_observers, run_observed};

#[derive(Default, Debug)]
struct Seen {
    begun: usize,
    steps: Vec<u64>,
    samples: usize,
    saves: usize,
    ended: usize,
}

struct Recorder(Arc<Mutex<Seen>>);

impl Observer for Recorder {
    fn name(&self) -> &'static str {
        "recorder"
    }

    fn begin(&mut self, _: &Simulation, resumed: Option<&SavedState>) -> Result<(), RunError> {
        assert!(resumed.is_none());
        self.0.lock().unwrap().begun += 1;
        Ok(())
    }

    fn after_step(&mut self, _: &Simulation, info: &StepInfo<'_>) -> Result<(), RunError> {
        let mut s = self.0.lock().unwrap();
        s.steps.push(info.step);
        s.samples += info.sample.is_some() as usize;
        Ok(())
    }

    fn save(&mut self, _: &mut SavedState) -> Result<(), RunError> {
        self.0.lock().unwrap().saves += 1;
        Ok(())
    }

    fn end(&mut self, _: &Simulation) -> Result<(), RunError> {
        self.0.lock().unwrap().ended += 1;
        Ok(())
    }
}

#[test]
fn a_callers_observer_runs_beside_the_outputs() {
    // The small drum: 0.05 s at dt = 1e-5 is 5000 steps, a row every 100, a checkpoint every
    // 1000.
    let text = format!(
        "{}\n[output]\ncheckpoint_every = 1000\n",
        include_str!("cases/small-drum.toml")
    );
    let s = scene(&text);
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("observers");
    let _ = std::fs::remove_dir_all(&out);
    let seen = Arc::new(Mutex::new(Seen::default()));
    let mut observers = default_observers(&s, &out, |_| {});
    observers.push(Box::new(Recorder(seen.clone())));
    let summary = run_observed(&s, &out, &RunOptions::default(), observers).unwrap();
    let seen = seen.lock().unwrap();
    assert_eq!(summary.steps, 5000);
    assert_eq!(seen.begun, 1);
    assert_eq!(seen.steps, (1..=5000).collect::<Vec<u64>>());
    assert_eq!(seen.samples, 50);
    assert_eq!(seen.saves, 5);
    assert_eq!(seen.ended, 1);
    // The default outputs were written beside it.
    assert!(out.join("final.csv").is_file() && out.join("timeseries.csv").is_file());
}
