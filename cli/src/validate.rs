//! `tumble validate xu2010`: the paper's plain drum at 20/40/60/80 RPM, run, analysed and
//! compared with the experiment's angles of repose and the two codes of the paper's Table 6.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use tumble::api::RunError;
use tumble::api::analysis::AnalysisError;
use tumble::api::analysis::compare;
use tumble::api::analysis::summary::{self, AnalyzeOptions, Summary};

/// One row of the paper's Table 6: upper dynamic angles of repose, degrees.
#[derive(Clone, Copy, Debug)]
pub struct ReposeReference {
    pub rpm: f64,
    /// Xu et al. (2010), photographs of the drum.
    pub experiment: f64,
    pub edem: f64,
    pub cflowss: f64,
}

/// The paper's Table 6 (SPEC section 10).
pub const TABLE_6: [ReposeReference; 3] = [
    ReposeReference {
        rpm: 20.0,
        experiment: 31.75,
        edem: 33.06,
        cflowss: 32.65,
    },
    ReposeReference {
        rpm: 40.0,
        experiment: 46.41,
        edem: 48.58,
        cflowss: 43.62,
    },
    ReposeReference {
        rpm: 60.0,
        experiment: 45.5,
        edem: 46.47,
        cflowss: 46.3,
    },
];

/// The instant of the paper's Fig. 5 (the bed surfaces of the experiment and of both codes, from
/// which Table 6's angles were measured), s: each speed's `plots/section.png` draws it.
pub const FIG_5_TIME: f64 = 10.88;

/// Mean absolute difference of a code's angles to the experiment over Table 6.
pub fn table_6_error(code: impl Fn(&ReposeReference) -> f64) -> f64 {
    TABLE_6
        .iter()
        .map(|r| (code(r) - r.experiment).abs())
        .sum::<f64>()
        / TABLE_6.len() as f64
}

/// Which case files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fidelity {
    /// `cases/xu2010-<R>rpm.toml`: the paper's scheme, 12 million steps per speed.
    Paper,
    /// `cases/xu2010-fast/xu2010-fast-<R>rpm.toml`: stiffness / 100, velocity Verlet at
    /// 4e-6 s, 3 million steps per speed.
    Fast,
}

impl Fidelity {
    pub fn name(self) -> &'static str {
        match self {
            Fidelity::Paper => "paper",
            Fidelity::Fast => "fast",
        }
    }

    /// The case file for `rpm` under the `cases` folder.
    pub fn case_file(self, cases: &Path, rpm: u32) -> PathBuf {
        match self {
            Fidelity::Paper => cases.join(format!("xu2010-{rpm}rpm.toml")),
            Fidelity::Fast => cases.join(format!("xu2010-fast/xu2010-fast-{rpm}rpm.toml")),
        }
    }
}

/// Which contact law the drum runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Law {
    /// The paper's: TTIn normal with its damping fit, DDt tangential.
    Paper,
    /// Hertz-Mindlin (no slip), as LIGGGHTS `model hertz tangential history` and EDEM (the
    /// law of Table 6's EDEM column), with velocity Verlet.
    HertzMindlin,
}

impl Law {
    pub fn name(self) -> &'static str {
        match self {
            Law::Paper => "paper laws",
            Law::HertzMindlin => "Hertz-Mindlin",
        }
    }

    /// The case file for `rpm` at `fidelity` under the `cases` folder, and the run folder's
    /// name.
    pub fn case(self, fidelity: Fidelity, cases: &Path, rpm: u32) -> (PathBuf, String) {
        let f = fidelity.name();
        match self {
            Law::Paper => (
                fidelity.case_file(cases, rpm),
                format!("xu2010-{f}-{rpm}rpm"),
            ),
            Law::HertzMindlin => (
                match fidelity {
                    Fidelity::Paper => cases.join(format!("xu2010-hm-{rpm}rpm.toml")),
                    Fidelity::Fast => {
                        cases.join(format!("xu2010-fast/xu2010-hm-fast-{rpm}rpm.toml"))
                    }
                },
                format!("xu2010-hm-{f}-{rpm}rpm"),
            ),
        }
    }
}

/// Why a validation could not be completed.
#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    #[error("{0}")]
    Case(#[from] tumble::api::CaseError),
    #[error("{0}")]
    Run(#[from] RunError),
    #[error("{0}")]
    Analysis(#[from] AnalysisError),
}

/// What to run.
#[derive(Clone, Debug)]
pub struct ValidateOptions {
    pub fidelity: Fidelity,
    pub law: Law,
    /// Folder holding the shipped case files.
    pub cases: PathBuf,
    /// Output folder: one run folder per speed, and `compare/` with `validation.md`.
    pub out: PathBuf,
    pub threads: usize,
    pub speeds: Vec<u32>,
    /// Keep a speed's finished run (its `final.csv` is there) instead of running it again.
    pub reuse: bool,
}

/// Runs (or reuses), analyses and compares every speed; returns the summaries in speed order.
pub fn xu2010(
    options: &ValidateOptions,
    mut log: impl FnMut(&str) + Send,
) -> Result<Vec<Summary>, ValidateError> {
    let mut summaries = Vec::new();
    for &rpm in &options.speeds {
        let (case, name) = options.law.case(options.fidelity, &options.cases, rpm);
        let dir = options.out.join(name);
        if options.reuse && dir.join("final.csv").exists() {
            log(&format!("{rpm} RPM: reusing {}", dir.display()));
        } else {
            let scene = tumble::api::load(&case)?;
            log(&format!(
                "{rpm} RPM: running {} ({} steps) into {}",
                case.display(),
                scene.steps(),
                dir.display()
            ));
            // A rerun replaces the earlier run's outputs rather than mixing with them.
            tumble::api::folder::clear_outputs(&dir).map_err(|e| AnalysisError::io(&dir, e))?;
            let mut last = std::time::Instant::now();
            tumble::api::run(&scene, &dir, options.threads, |p| {
                if last.elapsed().as_secs_f64() > 30.0 {
                    last = std::time::Instant::now();
                    log(&format!(
                        "  t = {:.2} of {} s, {:.0} steps/s",
                        p.time,
                        p.duration,
                        p.steps_per_second()
                    ));
                }
            })?;
        }
        let analyze = AnalyzeOptions {
            case: Some(case),
            section_at: Some(FIG_5_TIME),
            ..Default::default()
        };
        let s = summary::analyze(&dir, &analyze)?;
        summary::write(&dir, &s)?;
        summary::write_plots(&dir, &s, &analyze)?;
        summaries.push(s);
    }
    let out = options.out.join("compare");
    let c = compare::compare(&summaries);
    compare::write(&out, &summaries, &c)?;
    let report = report(&summaries, options.fidelity, options.law);
    let path = out.join("validation.md");
    tumble::api::files::write_atomic(&path, report.as_bytes())
        .map_err(|e| AnalysisError::io(&path, e))?;
    Ok(summaries)
}

/// The Table 6 comparison and the measured observables at every speed, as Markdown.
pub fn report(summaries: &[Summary], fidelity: Fidelity, law: Law) -> String {
    let mut m = format!(
        "# xu2010 drum validation ({}, {} fidelity)\n\n",
        law.name(),
        fidelity.name()
    );
    m.push_str("Upper dynamic angle of repose, degrees (paper Table 6; tumble: mean over ");
    m.push_str("revolutions +- standard error; one snapshot: the spread of single snapshots' ");
    m.push_str("angles, and the difference to the experiment in units of it).\n\n");
    m.push_str(
        "| RPM | experiment | EDEM | CFLOWSS | tumble | tumble - experiment | one snapshot | ",
    );
    m.push_str("difference / one snapshot | tumble, end-wall layer |\n");
    m.push_str("|---|---|---|---|---|---|---|---|---|\n");
    let mut diffs = Vec::new();
    let mut variance = 0.0;
    let mut frames: Vec<(f64, f64, &ReposeReference)> = Vec::new();
    for s in summaries {
        let reference = TABLE_6.iter().find(|r| (r.rpm - s.rpm).abs() < 0.5);
        let ours = s.repose.as_ref();
        let show = |r: Option<&tumble::api::analysis::summary::Repose>| {
            r.map_or("-".to_string(), |r| match r.std_error_degrees {
                Some(se) => format!("{:.2} +- {se:.2}", r.mean_degrees),
                None => format!("{:.2} (one revolution: no error)", r.mean_degrees),
            })
        };
        let cell = show(ours);
        let at_ends = show(s.repose_at_end_walls.as_ref());
        let frame = ours.and_then(|o| o.snapshot_std_dev_degrees);
        let frame_cell = frame.map_or("-".into(), |f| format!("{f:.2}"));
        match reference {
            Some(r) => {
                let d = ours.map(|o| o.mean_degrees - r.experiment);
                if let (Some(d), Some(o)) = (d, ours) {
                    diffs.push(d);
                    variance += o.std_error_degrees.map_or(f64::NAN, |e| e.powi(2));
                    if let Some(f) = frame {
                        frames.push((o.mean_degrees, f, r));
                    }
                }
                let z = d
                    .zip(frame)
                    .map_or("-".into(), |(d, f)| format!("{:+.2}", d / f));
                let _ = writeln!(
                    m,
                    "| {:.0} | {} | {} | {} | {cell} | {} | {frame_cell} | {z} | {at_ends} |",
                    r.rpm,
                    r.experiment,
                    r.edem,
                    r.cflowss,
                    d.map_or("-".into(), |d| format!("{d:+.2}"))
                );
            }
            None => {
                let _ = writeln!(
                    m,
                    "| {:.0} | - | - | - | {cell} | - | {frame_cell} | - | {at_ends} |",
                    s.rpm
                );
            }
        }
    }
    if !diffs.is_empty() {
        let n = diffs.len() as f64;
        let mad = diffs.iter().map(|d| d.abs()).sum::<f64>() / n;
        let _ = writeln!(
            m,
            "\nMean absolute difference to the experiment over {} speeds: {mad:.2} deg \
             (statistical error of our estimate +- {:.2} deg); over 20/40/60 RPM EDEM's is \
             {:.2} deg and CFLOWSS's {:.2} deg.\n",
            diffs.len(),
            variance.sqrt() / n,
            table_6_error(|r| r.edem),
            table_6_error(|r| r.cflowss)
        );
        if frames.len() == diffs.len() {
            let _ = writeln!(m, "{}", single_frame_note(&frames));
        }
    }
    m.push_str("\n| RPM | regime (Froude) | regime (bed) | contacts all | pp | pw | power (W) | ");
    m.push_str("torque check |\n|---|---|---|---|---|---|---|---|\n");
    for s in summaries {
        let med = |n: &str| {
            s.observable(n).map_or("-".into(), |b| {
                format!(
                    "{:.3} +- {:.3}",
                    b.median,
                    b.median_std_error.unwrap_or(f64::NAN)
                )
            })
        };
        let _ = writeln!(
            m,
            "| {:.0} | {} ({:.3}) | {} | {} | {} | {} | {} | {} |",
            s.rpm,
            s.regime.by_froude.join("/"),
            s.regime.froude,
            s.regime.by_shape.as_deref().unwrap_or("-"),
            med("contacts_all"),
            med("contacts_pp"),
            med("contacts_pw"),
            med("power"),
            s.torque_check.as_ref().map_or("-".into(), |c| format!(
                "{:+.2}%",
                100.0 * c.relative_difference
            ))
        );
    }
    m.push_str(
        "\nMedians over each run's steady window +- their standard error (batch medians).\n",
    );
    m
}

/// Table 6's angles are readings of single frames (the paper's Fig. 5, one instant, t = 10.88
/// s), so each carries the scatter of one snapshot of the bed. Given `(our mean angle, one
/// snapshot's spread, Table 6's row)` per speed, and supposing the experiment's bed (and the
/// two codes') fluctuates as the model's does: the mean absolute difference an unbiased model
/// would show against single frames, `E|N(0, s)| = s sqrt(2/pi)`, and, against each of
/// Table 6's columns, the differences in units of the spread and their chi-square (its
/// expectation is the number of speeds).
fn single_frame_note(frames: &[(f64, f64, &ReposeReference)]) -> String {
    let n = frames.len() as f64;
    let expected =
        frames.iter().map(|(_, s, _)| s).sum::<f64>() / n * (2.0 / std::f64::consts::PI).sqrt();
    let mut m = format!(
        "The paper measured Table 6's angles as its Fig. 5 shows, one instant (t = 10.88 s), so \
         each carries the scatter of one snapshot of the bed (the column \"one snapshot\"). If \
         the beds fluctuate as the model's does, an unbiased model would differ from single \
         frames by {expected:.2} deg on average. Differences in units of one snapshot's \
         spread, and their chi-square over {} speeds (expected {}):\n\n",
        frames.len(),
        frames.len()
    );
    type Column = fn(&ReposeReference) -> f64;
    let columns: [(&str, Column); 3] = [
        ("experiment", |r| r.experiment),
        ("EDEM", |r| r.edem),
        ("CFLOWSS", |r| r.cflowss),
    ];
    for (name, value) in columns {
        let z: Vec<f64> = frames
            .iter()
            .map(|(ours, s, r)| (ours - value(r)) / s)
            .collect();
        let listed: Vec<String> = z.iter().map(|z| format!("{z:+.2}")).collect();
        let _ = writeln!(
            m,
            "- against {name}: {}; chi-square {:.2}",
            listed.join(", "),
            z.iter().map(|z| z * z).sum::<f64>()
        );
    }
    m
}

/// One setting of the speed-against-error study and what it gave.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct StudyPoint {
    /// Young's moduli divided by this.
    pub stiffness_divisor: f64,
    /// `forward_euler`, `symplectic_euler` or `velocity_verlet`.
    pub integrator: String,
    pub dt: f64,
    pub wall_seconds: f64,
    /// CPU time of the thread that ran it (with one thread, the whole run's cost whatever else
    /// the machine was doing); `None` where the system does not report it.
    #[serde(default)]
    pub cpu_seconds: Option<f64>,
    /// Why the run stopped early (a blow-up), if it did; its errors are then NaN.
    #[serde(default)]
    pub failure: Option<String>,
    #[serde(deserialize_with = "nan_if_null")]
    pub angle_degrees: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub power_median: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub contacts_median: f64,
    /// Against the reference: degrees, and relative.
    #[serde(deserialize_with = "nan_if_null")]
    pub angle_error_degrees: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub power_error: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub contacts_error: f64,
}

impl StudyPoint {
    /// Takes the angle, median power and median contacts from the analysed `run`, and their
    /// errors against `reference`.
    fn measure(&mut self, run: &Summary, reference: &Summary) {
        let angle = |s: &Summary| s.repose.as_ref().map_or(f64::NAN, |r| r.mean_degrees);
        let median = |s: &Summary, n: &str| s.observable(n).map_or(f64::NAN, |b| b.median);
        let error = |n: &str| {
            tumble::api::analysis::stats::relative_discrepancy(median(run, n), median(reference, n))
        };
        self.angle_degrees = angle(run);
        self.power_median = median(run, "power");
        self.contacts_median = median(run, "contacts_all");
        self.angle_error_degrees = (angle(run) - angle(reference)).abs();
        self.power_error = error("power");
        self.contacts_error = error("contacts_all");
    }
}

/// JSON has no NaN (serde_json writes `null`): read `null` back as NaN.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(<Option<f64> as serde::Deserialize>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// The integrators of the study, by their case-file names.
pub const STUDY_INTEGRATORS: [&str; 3] = ["forward_euler", "symplectic_euler", "velocity_verlet"];

/// The 20 RPM paper case with both Young's moduli divided by `divisor`, `integrator` and step
/// `dt` (samples still every 1 ms and snapshots every 40 ms, to the nearest step).
pub fn study_case(paper: &str, divisor: f64, integrator: &str, dt: f64) -> String {
    let every = |seconds: f64| ((seconds / dt).round() as u64).max(1);
    edit_case_lines(paper, |key, value, _| match key {
        "dt" => Some(format!("dt = {dt:e}")),
        "integrator" => Some(format!("integrator = \"{integrator}\"")),
        "output_every" => Some(format!("output_every = {}", every(1e-3))),
        "vtk_every" => Some(format!("vtk_every = {}", every(0.04))),
        "youngs_modulus" => divided_modulus(value, divisor),
        _ => None,
    })
}

/// `text` with each line replaced by what `edit(key, value, line)` returns (`None` keeps the
/// line): the key is the text before the first `=`, the value the text after it, up to a
/// second `=` or a comment, trimmed.
pub fn edit_case_lines(text: &str, edit: impl Fn(&str, &str, &str) -> Option<String>) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let key = line.split('=').next().unwrap_or("").trim();
        let value = line.split('=').nth(1).unwrap_or("");
        let value = value.split('#').next().unwrap_or("").trim();
        out.push_str(&edit(key, value, line).unwrap_or_else(|| line.to_string()));
        out.push('\n');
    }
    out
}

/// A `youngs_modulus` line for `value` divided by `divisor` (`None` if it is not a number).
pub fn divided_modulus(value: &str, divisor: f64) -> Option<String> {
    let e = value.parse::<f64>().ok()?;
    Some(format!("youngs_modulus = {:e}", e / divisor))
}

/// Runs the study (appending to `out/speed-error.json` if it is there): for each stiffness
/// divisor, the largest step the case validation accepts
/// (`min(t_c / 20, 0.3 t_R)`, rounded down to three digits) and each integrator, the whole
/// 20 RPM case, timed and analysed, against the `reference` run's summary (the paper-fidelity
/// run). Writes `out/speed-error.{md,json}` and `out/speed-error-*.png`.
#[allow(clippy::too_many_arguments)]
pub fn speed_error(
    paper_case: &Path,
    reference: &Summary,
    divisors: &[f64],
    integrators: &[String],
    out: &Path,
    threads: usize,
    mut log: impl FnMut(&str) + Send,
) -> Result<Vec<StudyPoint>, ValidateError> {
    let paper =
        std::fs::read_to_string(paper_case).map_err(|e| AnalysisError::io(paper_case, e))?;
    let mut points: Vec<StudyPoint> = std::fs::read_to_string(out.join("speed-error.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    if divisors.is_empty() {
        // Nothing to run: measure the finished settings against this reference.
        for p in points.iter_mut().filter(|p| p.failure.is_none()) {
            let dir = out.join(format!("E{}-{}", p.stiffness_divisor, p.integrator));
            p.measure(&summary::read(&dir)?, reference);
        }
        write_study(out, reference, &mut points)?;
    }
    for &divisor in divisors {
        // The limit does not depend on the integrator or the step: probe with a small step.
        let probe = study_case(&paper, divisor, "velocity_verlet", 1e-8);
        let limit = tumble::api::load_str(&probe, paper_case)?.time_step.limit;
        let digits = 10f64.powi(limit.log10().floor() as i32 - 2);
        let dt = (limit / digits).floor() * digits;
        for integrator in integrators.iter().map(String::as_str) {
            let name = format!("E{divisor}-{integrator}");
            let dir = out.join(&name);
            let text = study_case(&paper, divisor, integrator, dt);
            let scene = tumble::api::load_str(&text, paper_case)?;
            log(&format!("{name}: dt = {dt:e} s, {} steps", scene.steps()));
            tumble::api::folder::clear_outputs(&dir).map_err(|e| AnalysisError::io(&dir, e))?;
            let start = std::time::Instant::now();
            let cpu_start = thread_cpu_seconds();
            let outcome = tumble::api::run(&scene, &dir, threads, |_| {});
            let wall = start.elapsed().as_secs_f64();
            let cpu = thread_cpu_seconds()
                .zip(cpu_start)
                .filter(|_| threads == 1)
                .map(|(b, a)| b - a);
            let mut p = StudyPoint {
                stiffness_divisor: divisor,
                integrator: integrator.to_string(),
                dt,
                wall_seconds: wall,
                cpu_seconds: cpu,
                failure: None,
                angle_degrees: f64::NAN,
                power_median: f64::NAN,
                contacts_median: f64::NAN,
                angle_error_degrees: f64::NAN,
                power_error: f64::NAN,
                contacts_error: f64::NAN,
            };
            match outcome {
                // A setting that blows up is a result of the study, not the end of it.
                Err(e) => {
                    log(&format!("{name}: stopped: {e}"));
                    p.failure = Some(e.to_string());
                }
                Ok(_) => {
                    // The run's own case text, resolved against the paper case's folder.
                    let s =
                        summary::analyze_text(&dir, &text, paper_case, &AnalyzeOptions::default())?;
                    summary::write(&dir, &s)?;
                    p.measure(&s, reference);
                    log(&format!(
                        "{name}: {wall:.0} s, angle {:.2} deg, power {:.3} W, contacts {:.0}",
                        p.angle_degrees, p.power_median, p.contacts_median
                    ));
                }
            }
            points.retain(|q| !(q.stiffness_divisor == divisor && q.integrator == integrator));
            points.push(p);
            write_study(out, reference, &mut points)?;
        }
    }
    Ok(points)
}

/// CPU time of the calling thread (Linux `/proc/thread-self/schedstat`, nanoseconds on CPU).
fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// The cost axis of the study: CPU seconds where measured, else wall seconds.
fn cost(p: &StudyPoint) -> f64 {
    p.cpu_seconds.unwrap_or(p.wall_seconds)
}

/// One error measure of a study point.
type Metric = fn(&StudyPoint) -> f64;

/// Writes the study's table, JSON and plots (rewritten after every run), the points in order
/// of stiffness and integrator.
fn write_study(
    out: &Path,
    reference: &Summary,
    points: &mut [StudyPoint],
) -> Result<(), AnalysisError> {
    points.sort_by(|a, b| {
        a.stiffness_divisor
            .total_cmp(&b.stiffness_divisor)
            .then(a.integrator.cmp(&b.integrator))
    });
    let points = &*points;
    use tumble::api::plot::{Figure, Series as Line, Style, render};
    let mut m = String::from("# Speed against error, the 20 RPM drum\n\n");
    let _ = writeln!(
        m,
        "Reference: {} (angle {:.2} deg, median power {:.4} W, median contacts {:.0}).\n",
        reference.run,
        reference
            .repose
            .as_ref()
            .map_or(f64::NAN, |r| r.mean_degrees),
        reference.observable("power").map_or(f64::NAN, |b| b.median),
        reference
            .observable("contacts_all")
            .map_or(f64::NAN, |b| b.median)
    );
    m.push_str("Cost: CPU seconds of the one thread that ran each case (wall seconds where not\n");
    m.push_str("measured); the runs may share the machine, the CPU time is theirs alone.\n\n");
    m.push_str("| E / | integrator | dt (s) | wall time (s) | CPU time (s) | angle (deg) | angle error (deg) | ");
    m.push_str("power (W) | power error | contacts | contacts error |\n");
    m.push_str("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for p in points {
        if let Some(failure) = &p.failure {
            let _ = writeln!(
                m,
                "| {} | {} | {:.3e} | {:.0} | {} | stopped: {failure} ||||||",
                p.stiffness_divisor,
                p.integrator,
                p.dt,
                p.wall_seconds,
                p.cpu_seconds.map_or("-".into(), |c| format!("{c:.0}")),
            );
            continue;
        }
        let _ = writeln!(
            m,
            "| {} | {} | {:.3e} | {:.0} | {} | {:.2} | {:.2} | {:.4} | {:.1}% | {:.0} | {:.1}% |",
            p.stiffness_divisor,
            p.integrator,
            p.dt,
            p.wall_seconds,
            p.cpu_seconds.map_or("-".into(), |c| format!("{c:.0}")),
            p.angle_degrees,
            p.angle_error_degrees,
            p.power_median,
            100.0 * p.power_error,
            p.contacts_median,
            100.0 * p.contacts_error
        );
    }
    tumble::api::analysis::write_json_and_markdown(out, "speed-error", &points, &m)?;
    let metrics: [(&str, &str, Metric); 3] = [
        ("angle", "angle error (deg)", |p| p.angle_error_degrees),
        ("power", "relative error of the median power", |p| {
            p.power_error
        }),
        ("contacts", "relative error of the median contacts", |p| {
            p.contacts_error
        }),
    ];
    for (name, label, metric) in metrics {
        let mut figure = Figure::new(
            &format!("speed-error-{name}"),
            &format!("cost against {name} error, 20 RPM drum"),
            "CPU time, one thread (s)",
            label,
        );
        figure.log_x = true;
        for integrator in STUDY_INTEGRATORS {
            let pts: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p.integrator == integrator)
                .map(|p| (cost(p), metric(p)))
                .collect();
            if !pts.is_empty() {
                figure = figure.with(Line::new(integrator, pts, Style::Points));
            }
        }
        render(&figure, out).map_err(|e| AnalysisError::io(out, std::io::Error::other(e)))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn single_frame_expectation() {
        // Spreads 1 and 3 deg: an unbiased model's mean |difference| is 2 sqrt(2/pi) = 1.596
        // deg. Our angles 1 deg above and 2 deg below the experiment at 20 and 40 RPM are
        // +1 and -2/3 spreads (chi-square 1.44); EDEM sits 1.31 and 2.17 deg above the
        // experiment there (Table 6), so they are -0.31 and -1.39 spreads from EDEM's (2.03).
        let [a, b, _] = &TABLE_6;
        let note = single_frame_note(&[(a.experiment + 1.0, 1.0, a), (b.experiment - 2.0, 3.0, b)]);
        assert!(note.contains("by 1.60 deg"), "{note}");
        assert!(
            note.contains("against experiment: +1.00, -0.67; chi-square 1.44"),
            "{note}"
        );
        assert!(
            note.contains("against EDEM: -0.31, -1.39; chi-square 2.03"),
            "{note}"
        );
    }

    #[test]
    fn every_law_and_fidelity_has_its_four_speeds() {
        let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases");
        for law in [Law::Paper, Law::HertzMindlin] {
            for fidelity in [Fidelity::Paper, Fidelity::Fast] {
                for rpm in [20, 40, 60, 80] {
                    let (case, _) = law.case(fidelity, &cases, rpm);
                    let scene = tumble::api::load(&case).unwrap();
                    let expected = match law {
                        Law::Paper => "ttin + ddt + vector",
                        Law::HertzMindlin => "hertz+mindlin + mindlin + vector",
                    };
                    let got = scene.contact_laws().unwrap().setup.description.clone();
                    assert!(got.starts_with(expected), "{}: {got}", case.display());
                    let drum = scene.walls.iter().find_map(|w| match &w.motion {
                        tumble::api::Motion::Rotating(r) => Some(r.omega),
                        _ => None,
                    });
                    let rpm_got = drum.unwrap() * 60.0 / std::f64::consts::TAU;
                    assert!((rpm_got - rpm as f64).abs() < 1e-9, "{}", case.display());
                    assert_eq!(
                        scene.dt,
                        if fidelity == Fidelity::Fast {
                            4e-6
                        } else {
                            1e-6
                        }
                    );
                }
            }
        }
    }

    #[test]
    fn study_variant_of_the_paper_case() {
        let paper = Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases/xu2010-20rpm.toml");
        let text = std::fs::read_to_string(&paper).unwrap();
        let variant = study_case(&text, 100.0, "symplectic_euler", 8e-6);
        let scene = tumble::api::load_str(&variant, &paper).unwrap();
        assert_eq!(scene.dt, 8e-6);
        assert_eq!(scene.integrator, tumble::api::Integrator::SymplecticEuler);
        assert_eq!(scene.output_every, 125);
        assert_eq!(scene.vtk_every, 5000);
        let moduli: Vec<Option<f64>> = scene.materials.iter().map(|m| m.youngs_modulus).collect();
        assert_eq!(moduli, vec![Some(55.0e9 / 100.0), Some(200.0e9 / 100.0)]);
        // Table 6's codes (SPEC section 10): EDEM 1.48 deg and CFLOWSS 1.50 deg from the
        // experiment on average.
        assert!((table_6_error(|r| r.edem) - 4.45 / 3.0).abs() < 1e-12);
        assert!((table_6_error(|r| r.cflowss) - 4.49 / 3.0).abs() < 1e-12);
    }
}
