//! `tumble validate xu2010`: the paper's plain drum at 20/40/60/80 RPM, run, analysed and
//! compared with the experiment's angles of repose and the two codes of the paper's Table 6.

use super::AnalysisError;
use super::compare;
use super::summary::{self, AnalyzeOptions, Summary};
use crate::error::RunError;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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

/// Why a validation could not be completed.
#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    #[error("{0}")]
    Case(#[from] crate::config::CaseError),
    #[error("{0}")]
    Run(#[from] RunError),
    #[error("{0}")]
    Analysis(#[from] AnalysisError),
}

/// What to run.
#[derive(Clone, Debug)]
pub struct ValidateOptions {
    pub fidelity: Fidelity,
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
        let case = options.fidelity.case_file(&options.cases, rpm);
        let dir = options
            .out
            .join(format!("xu2010-{}-{rpm}rpm", options.fidelity.name()));
        if options.reuse && dir.join("final.csv").exists() {
            log(&format!("{rpm} RPM: reusing {}", dir.display()));
        } else {
            let scene = crate::config::load(&case)?;
            log(&format!(
                "{rpm} RPM: running {} ({} steps) into {}",
                case.display(),
                scene.steps(),
                dir.display()
            ));
            let mut last = std::time::Instant::now();
            crate::run::run(&scene, &dir, options.threads, |p| {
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
    let report = report(&summaries, options.fidelity);
    let path = out.join("validation.md");
    crate::output::write_atomic(&path, report.as_bytes())
        .map_err(|e| AnalysisError::io(&path, e))?;
    Ok(summaries)
}

/// The Table 6 comparison and the measured observables at every speed, as Markdown.
pub fn report(summaries: &[Summary], fidelity: Fidelity) -> String {
    let mut m = format!(
        "# xu2010 drum validation ({} fidelity)\n\n",
        fidelity.name()
    );
    m.push_str("Upper dynamic angle of repose, degrees (paper Table 6; tumble: mean over ");
    m.push_str("revolutions +- standard error).\n\n");
    m.push_str("| RPM | experiment | EDEM | CFLOWSS | tumble | tumble - experiment |\n");
    m.push_str("|---|---|---|---|---|---|\n");
    let mut diffs = Vec::new();
    let mut variance = 0.0;
    for s in summaries {
        let reference = TABLE_6.iter().find(|r| (r.rpm - s.rpm).abs() < 0.5);
        let ours = s.repose.as_ref();
        let cell = ours.map_or("-".to_string(), |r| {
            format!("{:.2} +- {:.2}", r.mean_degrees, r.std_error_degrees)
        });
        match reference {
            Some(r) => {
                let d = ours.map(|o| o.mean_degrees - r.experiment);
                if let (Some(d), Some(o)) = (d, ours) {
                    diffs.push(d);
                    variance += o.std_error_degrees.powi(2);
                }
                let _ = writeln!(
                    m,
                    "| {:.0} | {} | {} | {} | {cell} | {} |",
                    r.rpm,
                    r.experiment,
                    r.edem,
                    r.cflowss,
                    d.map_or("-".into(), |d| format!("{d:+.2}"))
                );
            }
            None => {
                let _ = writeln!(m, "| {:.0} | - | - | - | {cell} | - |", s.rpm);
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
