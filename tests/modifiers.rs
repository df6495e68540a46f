//! Modifiers (issue 39): code that changes the state at named points of a step, with its own
//! state in the checkpoint under its name; and the checkpoint's map of plug-in states.

mod common;
use common::*;
use std::path::Path;
use std::sync::{Arc, Mutex};
use tumble::Vec3;
use tumble::api::Particles;
use tumble::api::RunError;
use tumble::api::SavedState;
use tumble::api::Simulation;
use tumble::api::{Modifier, Points, Ranks};
use tumble::api::{Observer, StepInfo};
use tumble::api::{Plugins, RunOptions, default_modifiers, default_observers, run_plugged};

/// One sphere in free flight, no gravity, no walls: 1000 steps of 1e-5 s.
fn free_sphere() -> String {
    format!(
        "[simulation]\ndt = 1e-5\nduration = 0.01\ngravity = [0, 0, 0]\noutput_every = 100\n\
         domain = {{ min = [-1, -1, -1], max = [1, 1, 1] }}\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n{}{}\
         [[particles]]\nmaterial = \"bead\"\nradius = 0.005\npositions = [[0, 0, 0]]\n\
         velocities = [[0.1, 0, 0]]\n",
        material("bead", 1e8, 0.25, 2500.0),
        pair("bead", "bead", 0.3, 0.8),
    )
}

/// What the hooks saw.
#[derive(Debug, Default)]
struct Calls {
    before: u64,
    after: u64,
    end: Vec<u64>,
    saved: u64,
    begun_with: Option<u64>,
}

/// Pushes every sphere with `force` after each force evaluation, and counts its calls; its
/// state is the number of steps it ended, `begun_with` what it found in a checkpoint.
struct Push {
    force: Vec3,
    every: u64,
    calls: Arc<Mutex<Calls>>,
}

impl Modifier for Push {
    fn name(&self) -> &'static str {
        "push"
    }
    fn ranks(&self) -> Ranks {
        Ranks::Undivided {
            why: "the test modifier does not run across ranks",
        }
    }
    fn points(&self) -> Points {
        Points {
            before_forces: true,
            after_forces: true,
            end_of_step: true,
        }
    }
    fn every(&self) -> u64 {
        self.every
    }
    fn begin(&mut self, _: &Simulation, saved: Option<&SavedState>) -> Result<(), RunError> {
        let mut c = self.calls.lock().unwrap();
        c.begun_with = match saved {
            Some(s) => s.get::<u64>(self.name(), 1)?,
            None => None,
        };
        Ok(())
    }
    fn before_forces(&mut self, _: &mut Simulation) {
        self.calls.lock().unwrap().before += 1;
    }
    fn after_forces(&mut self, particles: &mut Particles) {
        self.calls.lock().unwrap().after += 1;
        for f in particles.force.iter_mut() {
            *f += self.force;
        }
    }
    fn end_of_step(&mut self, _: &mut Simulation, info: &StepInfo<'_>) -> Result<(), RunError> {
        self.calls.lock().unwrap().end.push(info.step);
        Ok(())
    }
    fn save(&mut self, state: &mut SavedState) -> Result<(), RunError> {
        let mut c = self.calls.lock().unwrap();
        c.saved += 1;
        state.put(self.name(), 1, &(c.end.len() as u64))?;
        Ok(())
    }
}

fn plugins<'a>(
    scene: &tumble::api::Scene,
    out: &Path,
    extra: Vec<Box<dyn Modifier + Send + 'a>>,
) -> Plugins<'a> {
    let mut modifiers = default_modifiers(scene, out);
    modifiers.extend(extra);
    Plugins {
        observers: default_observers(scene, out, |_| {}),
        modifiers,
    }
}

/// The particle's line of `final.csv`: its fields by column name.
fn final_state(out: &Path) -> std::collections::BTreeMap<String, f64> {
    let text = std::fs::read_to_string(out.join("final.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    header
        .iter()
        .zip(row)
        .filter_map(|(h, v)| v.parse().ok().map(|v| (h.to_string(), v)))
        .collect()
}

#[test]
fn a_force_added_after_each_evaluation_moves_a_free_sphere_as_theory_says() {
    // A constant force F on a free sphere: x(t) = x0 + v0 t + F t^2 / (2 m), which velocity
    // Verlet integrates exactly (constant acceleration), so only round-off may differ.
    let s = scene(&free_sphere());
    let out = scratch("modifiers", "push");
    let calls = Arc::new(Mutex::new(Calls::default()));
    let force = Vec3::new(0.0, 2e-3, -1e-3);
    let push = Push {
        force,
        every: 10,
        calls: calls.clone(),
    };
    run_plugged(
        &s,
        &out,
        &RunOptions::default(),
        plugins(&s, &out, vec![Box::new(push)]),
    )
    .unwrap();
    let p = final_state(&out);
    let m = tumble::api::material::sphere_mass(2500.0, 0.005);
    let t = 1000.0 * 1e-5;
    let expected = Vec3::new(0.1 * t, 0.0, 0.0) + force * (t * t / (2.0 * m));
    let got = Vec3::new(p["x"], p["y"], p["z"]);
    // final.csv prints 17 significant digits; the sums of 1000 steps round at about 1e-13
    // of the displacement.
    assert!(
        (got - expected).length() <= 1e-12 * expected.length(),
        "{got:?} against {expected:?}"
    );
    let v = Vec3::new(p["vx"], p["vy"], p["vz"]);
    let v_expected = Vec3::new(0.1, 0.0, 0.0) + force * (t / m);
    assert!(
        (v - v_expected).length() <= 1e-12 * v_expected.length(),
        "{v:?}"
    );
    let c = calls.lock().unwrap();
    // Velocity Verlet evaluates the forces twice at the first step (the start's forces, then
    // the drifted state's) and once at every step after.
    assert_eq!((c.before, c.after), (1001, 1001));
    assert_eq!(c.end, (1..=100).map(|k| 10 * k).collect::<Vec<u64>>());
}

/// A modifier that asks for every point and changes nothing.
struct Idle;

impl Modifier for Idle {
    fn name(&self) -> &'static str {
        "idle"
    }
    fn ranks(&self) -> Ranks {
        Ranks::Undivided { why: "a test" }
    }
    fn points(&self) -> Points {
        Points {
            before_forces: true,
            after_forces: true,
            end_of_step: true,
        }
    }
    fn begin(&mut self, _: &Simulation, _: Option<&SavedState>) -> Result<(), RunError> {
        Ok(())
    }
}

#[test]
fn the_hooked_step_changes_no_bit_by_itself() {
    // The step with the modifiers' hooks around its force evaluations gives the plain step's
    // bytes when the hooks do nothing (the small drum, 5000 steps, on 2 threads).
    let s = scene(include_str!("cases/small-drum.toml"));
    let (a, b) = (
        scratch("modifiers", "plain"),
        scratch("modifiers", "hooked"),
    );
    let options = RunOptions {
        threads: 2,
        ..RunOptions::default()
    };
    run_plugged(&s, &a, &options, plugins(&s, &a, vec![])).unwrap();
    run_plugged(&s, &b, &options, plugins(&s, &b, vec![Box::new(Idle)])).unwrap();
    let (x, y) = (outputs(&a), outputs(&b));
    assert!(x.len() > 5, "{} outputs", x.len());
    assert!(x == y, "the outputs differ");
}

/// An observer that saves a state under `name`.
struct Extra(&'static str);

impl Observer for Extra {
    fn name(&self) -> &'static str {
        self.0
    }
    fn begin(&mut self, _: &Simulation, _: Option<&SavedState>) -> Result<(), RunError> {
        Ok(())
    }
    fn after_step(&mut self, _: &Simulation, _: &StepInfo<'_>) -> Result<(), RunError> {
        Ok(())
    }
    fn save(&mut self, state: &mut SavedState) -> Result<(), RunError> {
        state.put(self.0, 3, &"what it had done".to_string())?;
        Ok(())
    }
}

#[test]
fn a_modifier_keeps_its_state_through_a_resume_and_unknown_states_are_refused() {
    let text = format!("{}\n[output]\ncheckpoint_every = 400\n", free_sphere());
    let s = scene(&text);
    let out = scratch("modifiers", "resume");
    let calls = Arc::new(Mutex::new(Calls::default()));
    let push = |calls: &Arc<Mutex<Calls>>| Push {
        force: Vec3::ZERO,
        every: 1,
        calls: calls.clone(),
    };
    let mut first = plugins(&s, &out, vec![Box::new(push(&calls))]);
    first.observers.push(Box::new(Extra("extra")));
    run_plugged(&s, &out, &RunOptions::default(), first).unwrap();
    assert_eq!(
        calls.lock().unwrap().saved,
        2,
        "checkpoints at steps 400 and 800"
    );
    // Resumed without the modifier that saved `push`: refused, naming it, and nothing runs.
    let resume = RunOptions {
        resume: true,
        ..RunOptions::default()
    };
    let e = run_plugged(&s, &out, &resume, plugins(&s, &out, vec![])).unwrap_err();
    let message = e.to_string();
    assert!(
        message.contains("`push`") && message.contains("Fix:"),
        "{message}"
    );
    assert!(!message.contains("`extra`"), "{message}");
    assert!(e.is_from_reading_a_checkpoint(), "{message}");
    // Without the observer that saved `extra` (an output no longer asked for), it goes on,
    // and the modifier finds its own state: 800 steps ended by the newest checkpoint.
    let again = Arc::new(Mutex::new(Calls::default()));
    let with = plugins(&s, &out, vec![Box::new(push(&again))]);
    run_plugged(&s, &out, &resume, with).unwrap();
    let c = again.lock().unwrap();
    assert_eq!(c.begun_with, Some(800));
    assert_eq!(c.end, (801..=1000).collect::<Vec<u64>>());
}

#[test]
fn saved_states_are_versioned_and_named() {
    let mut s = SavedState::default();
    s.put("liner_loads", 2, &(1.5f64, 7u64)).unwrap();
    assert_eq!(
        s.get::<(f64, u64)>("liner_loads", 2).unwrap(),
        Some((1.5, 7))
    );
    assert_eq!(s.get::<(f64, u64)>("spectra", 2).unwrap(), None);
    let e = s
        .get::<(f64, u64)>("liner_loads", 3)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`liner_loads`") && e.contains("version 2") && e.contains("reads version 3"),
        "{e}"
    );
    let e = s.put("liner_loads", 2, &0u8).unwrap_err().to_string();
    assert!(
        e.contains("two plug-ins") && e.contains("`liner_loads`"),
        "{e}"
    );
    // An observer's state the run does not read is left; a modifier's is required.
    assert!(s.check_known(["timeseries"].into_iter()).is_ok());
    s.mark_state("liner_loads");
    assert!(
        s.check_known(["timeseries", "liner_loads"].into_iter())
            .is_ok()
    );
    let e = s
        .check_known(["timeseries"].into_iter())
        .unwrap_err()
        .to_string();
    assert!(e.contains("`liner_loads`"), "{e}");
}

#[test]
fn a_modifier_that_runs_undivided_is_refused_across_ranks_with_its_reason() {
    let s = scene(&free_sphere());
    let p = Plugins {
        observers: Vec::new(),
        modifiers: vec![Box::new(Idle)],
    };
    let e = p.check_ranks().unwrap_err().to_string();
    assert!(
        e.contains("a test (modifier `idle`). Fix: run it on one rank"),
        "{e}"
    );
    let none = plugins(&s, Path::new("unused"), vec![]);
    assert!(none.check_ranks().is_ok());
}

/// The small drum (`tests/cases/small-drum.toml`: 40 beads filled at rest, the drum at 30 RPM
/// from t = 0) with a pour-and-settle stage, for `duration` s, a checkpoint at its end. The
/// bound, 1e-5 J a bead (0.17 m/s), is reached by about 0.2 s: the beads keep rolling to and
/// fro in the still drum (no rolling resistance) and take about a second to reach the default
/// m g d / 1000 (5e-8 J).
fn settling(duration: f64) -> String {
    include_str!("cases/small-drum.toml")
        .replace("duration = 0.05", &format!("duration = {duration}"))
        + "\n[settle]\nkinetic_energy = 1e-5\nat_most = 0.3\n\n[output]\ncheckpoint_every = 1000000\n"
}

#[test]
fn the_drive_waits_for_the_charge_to_settle_and_a_resume_keeps_the_wait() {
    let whole = scratch("modifiers", "settle-whole");
    let s = scene(&settling(0.4));
    tumble::api::run(&s, &whole, 1, |_| {}).unwrap();
    let settle = std::fs::read_to_string(whole.join("settle.csv")).unwrap();
    let row: Vec<&str> = settle.lines().nth(1).unwrap().split(',').collect();
    let (t_s, energy, bound): (f64, f64, f64) = (
        row[0].parse().unwrap(),
        row[1].parse().unwrap(),
        row[2].parse().unwrap(),
    );
    // It settled by the bound, after the bed's fall time sqrt(2 H / g) and before at_most.
    let heights: Vec<f64> = s.particles.iter().map(|p| p.position.y).collect();
    let h = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - heights.iter().copied().fold(f64::INFINITY, f64::min);
    let fall = (2.0 * h / 9.81).sqrt();
    assert!(row[3] == "true" && energy <= bound, "{settle}");
    assert!(
        t_s >= fall && t_s < 0.3,
        "settled at {t_s} s, fall time {fall} s"
    );
    // The drum stood still until then and turned at 30 RPM (0.5 rev/s, no ramp) after.
    let series = std::fs::read_to_string(whole.join("timeseries.csv")).unwrap();
    let mut lines = series.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (t, rev) = (0, header.iter().position(|&c| c == "revolutions").unwrap());
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    for r in rows.iter().filter(|r| r[t] <= t_s) {
        assert_eq!(r[rev], 0.0, "turning at t = {} s before it settled", r[t]);
    }
    let last = rows.last().unwrap();
    let expected = 0.5 * (last[t] - t_s);
    assert!(
        (last[rev] - expected).abs() < 1e-9,
        "{} revolutions, expected {expected}",
        last[rev]
    );
    // Resumed from a checkpoint before it settled, and from one after: the same bytes.
    for cut in [0.1, ((t_s + 0.05) * 100.0).round() / 100.0] {
        let out = scratch("modifiers", &format!("settle-cut-{cut}"));
        let ending = RunOptions {
            final_checkpoint: true,
            ..RunOptions::default()
        };
        tumble::api::run_with(&scene(&settling(cut)), &out, &ending, |_| {}).unwrap();
        let resume = RunOptions {
            resume: true,
            ..RunOptions::default()
        };
        tumble::api::run_with(&s, &out, &resume, |_| {}).unwrap();
        for file in ["timeseries.csv", "final.csv", "settle.csv"] {
            let a = std::fs::read(whole.join(file)).unwrap();
            let b = std::fs::read(out.join(file)).unwrap();
            assert!(a == b, "{file} differs after a resume from t = {cut} s");
        }
    }
}

#[test]
fn the_drive_waits_for_a_factory_s_pour_to_land() {
    // The small drum with a factory pouring 400 beads/s for 0.15 s from above its bed: the
    // charge cannot settle before a fall time after the last bead came in.
    let out = scratch("modifiers", "settle-pour");
    let text = settling(0.5).replace(
        "kinetic_energy = 1e-5\nat_most = 0.3",
        "kinetic_energy = 1e-5\nat_most = 0.45",
    ) + "\n[[factory]]\nname = \"feed\"\nmaterial = \"beads\"\nrate = 400\nend = 0.15\n\
           region = { kind = \"box\", min = [-0.02, 0.02, -0.01], max = [0.02, 0.04, 0.01] }\n\
           radius = 0.004\n";
    let s = scene(&text);
    tumble::api::run(&s, &out, 1, |_| {}).unwrap();
    let settle = std::fs::read_to_string(out.join("settle.csv")).unwrap();
    let t_s: f64 = settle
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let flow = std::fs::read_to_string(out.join("flow.csv")).unwrap();
    let mut rows = flow.lines().skip(1).map(|l| {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        (v[0], v[1])
    });
    let first = rows.next().unwrap();
    let (last_in, _) = rows.fold(first, |(t, n), (u, m)| if m > n { (u, m) } else { (t, n) });
    let heights: Vec<f64> = s.particles.iter().map(|p| p.position.y).collect();
    let h = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - heights.iter().copied().fold(f64::INFINITY, f64::min);
    let fall = (2.0 * h / 9.81).sqrt();
    assert!(last_in > 0.1, "the feed ran until {last_in} s");
    assert!(
        t_s >= last_in - 1e-3 + fall,
        "settled at {t_s} s, last bead in by {last_in} s, fall {fall} s"
    );
}
