//! `tumble validate lifter-power`: the lifter drum's net power draw over a range of speeds at
//! two fills, beside Morrell's C-model ([`crate::morrell`]), an empirical correlation fitted
//! to industrial and laboratory mills. A comparison with a correlation, not a measurement.

use crate::validate::{Fidelity, ValidateError, divided_modulus, edit_case_lines};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use tumble::api::analysis::AnalysisError;
use tumble::api::analysis::morrell::{self, Mill};
use tumble::api::analysis::series::Series;
use tumble::api::analysis::stats::{batch_error, mean_std};
use tumble::api::plot::{Figure, Series as Line, Style};

/// The lifter drum of `cases/lifter-drum.toml`: its radius inside the shell, length, and the
/// eight 12 x 12 mm lifter bars along it.
const RADIUS: f64 = 0.1205;
const LENGTH: f64 = 0.064;
const LIFTERS_AREA: f64 = 8.0 * 0.012 * 0.012;
const BEAD_RADIUS: f64 = 0.00507;
const GLASS_DENSITY: f64 = 2456.0;
/// Packing fraction of the bed, for the fill J and the charge density of the correlation,
/// with the range shown as a band (random loose to near random close packing).
const PACKING: f64 = 0.60;
const PACKING_RANGE: [f64; 2] = [0.57, 0.63];
/// Simulated time, the start of the averaging window (the drive starts at 1 s and reaches
/// its speed at 1.5 s), and the number of batches for the standard error.
const DURATION: f64 = 4.0;
const WINDOW_START: f64 = 2.0;
const BATCHES: usize = 10;

/// What to run.
#[derive(Clone, Debug)]
pub struct LifterOptions {
    /// Folder holding `lifter-drum.toml`.
    pub cases: PathBuf,
    pub out: PathBuf,
    pub threads: usize,
    /// Bead counts (one fill each).
    pub fills: Vec<u32>,
    /// Speeds, percent of the critical speed.
    pub percents: Vec<u32>,
    pub fidelity: Fidelity,
    pub reuse: bool,
}

/// One run's measured power and the correlation at its fill and speed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PowerPoint {
    pub beads: u32,
    /// Charge volume (voids included, at [`PACKING`]) over the mill's free volume.
    pub fill: f64,
    pub percent_critical: u32,
    pub rpm: f64,
    /// Mean drive power over the window and its batch-means standard error, W.
    pub power: f64,
    pub power_error: f64,
    /// Morrell's net power at [`PACKING`], and at the two ends of [`PACKING_RANGE`], W.
    pub morrell: f64,
    pub morrell_range: [f64; 2],
}

/// Fill J of `beads` beads at packing `packing`.
pub fn fill(beads: u32, packing: f64) -> f64 {
    let bead = 4.0 / 3.0 * std::f64::consts::PI * BEAD_RADIUS.powi(3);
    let free = (std::f64::consts::PI * RADIUS * RADIUS - LIFTERS_AREA) * LENGTH;
    beads as f64 * bead / (packing * free)
}

/// Morrell's net power for `beads` beads at `percent` of critical speed, packing `packing`.
pub fn correlation(beads: u32, percent: f64, packing: f64) -> f64 {
    let mill = Mill {
        radius: RADIUS,
        length: LENGTH,
        density: packing * GLASS_DENSITY,
    };
    morrell::power(&mill, fill(beads, packing), percent / 100.0).net()
}

/// The lifter drum case with `beads` beads turning at `rpm`, for [`DURATION`] s, without
/// snapshots; at fast fidelity both Young's moduli / 100 and dt = 4e-6 s (the fast drum
/// set's stiffness and step, docs/validation.md "Speed against error").
pub fn lifter_case(base: &str, beads: u32, rpm: f64, fidelity: Fidelity) -> String {
    let dt: f64 = match fidelity {
        Fidelity::Paper => 1e-6,
        Fidelity::Fast => 4e-6,
    };
    edit_case_lines(base, |key, value, line| match key {
        "dt" => Some(format!("dt = {dt:e}")),
        "duration" => Some(format!("duration = {DURATION:?}")),
        "output_every" => Some(format!("output_every = {}", (1e-3 / dt).round())),
        "vtk_every" => Some("vtk_every = 0".to_string()),
        "count" => Some(format!("count = {beads}")),
        "youngs_modulus" if fidelity == Fidelity::Fast => divided_modulus(value, 100.0),
        "rotation" => Some(line.replacen("rpm = 62.0", &format!("rpm = {rpm:?}"), 1)),
        _ => None,
    })
}

/// Mean and batch-means standard error of the drive power from `from` to the end of the run.
pub fn mean_power(dir: &Path, from: f64) -> Result<(f64, f64), AnalysisError> {
    let series = Series::read(dir)?;
    let Some(power) = series.column("power") else {
        return Err(AnalysisError::Format {
            file: dir.join("timeseries.csv"),
            line: 1,
            problem: "no power column".into(),
        });
    };
    let values: Vec<f64> = series
        .time()
        .iter()
        .zip(power)
        .filter(|(t, _)| **t > from)
        .map(|(_, p)| *p)
        .collect();
    let error = batch_error(&values, BATCHES, |b| mean_std(b).0);
    Ok((mean_std(&values).0, error.unwrap_or(f64::NAN)))
}

/// Runs (or reuses) every fill and speed, then writes `lifter-power.{md,json,png}` into the
/// output folder.
pub fn lifter_power(
    options: &LifterOptions,
    mut log: impl FnMut(&str) + Send,
) -> Result<Vec<PowerPoint>, ValidateError> {
    let base_path = options.cases.join("lifter-drum.toml");
    let base = std::fs::read_to_string(&base_path).map_err(|e| AnalysisError::io(&base_path, e))?;
    let critical = morrell::critical_speed(RADIUS) * 60.0;
    let mut points = Vec::new();
    for &beads in &options.fills {
        for &percent in &options.percents {
            let rpm = (percent as f64 / 100.0 * critical * 100.0).round() / 100.0;
            let name = format!("lifter-{}-{beads}-{percent}pc", options.fidelity.name());
            let dir = options.out.join(&name);
            if options.reuse && dir.join("final.csv").exists() {
                log(&format!("{name}: reusing {}", dir.display()));
            } else {
                let text = lifter_case(&base, beads, rpm, options.fidelity);
                let scene = tumble::api::load_str(&text, &base_path)?;
                log(&format!("{name}: {rpm} RPM, {} steps", scene.steps()));
                tumble::api::folder::clear_outputs(&dir).map_err(|e| AnalysisError::io(&dir, e))?;
                tumble::api::run(&scene, &dir, options.threads, |_| {})?;
            }
            let (power, power_error) = mean_power(&dir, WINDOW_START)?;
            let [lo, hi] = PACKING_RANGE.map(|f| correlation(beads, percent as f64, f));
            points.push(PowerPoint {
                beads,
                fill: fill(beads, PACKING),
                percent_critical: percent,
                rpm,
                power,
                power_error,
                morrell: correlation(beads, percent as f64, PACKING),
                morrell_range: [lo.min(hi), lo.max(hi)],
            });
            log(&format!("{name}: {power:.3} +- {power_error:.3} W"));
        }
    }
    write(&options.out, &points, options.fidelity)?;
    Ok(points)
}

/// The speed (percent of critical, on a 0.5% grid over 40-95%) of the correlation's peak.
fn correlation_peak(beads: u32) -> f64 {
    (80..=190)
        .map(|k| k as f64 * 0.5)
        .max_by(|a, b| correlation(beads, *a, PACKING).total_cmp(&correlation(beads, *b, PACKING)))
        .unwrap_or(f64::NAN)
}

fn write(out: &Path, points: &[PowerPoint], fidelity: Fidelity) -> Result<(), AnalysisError> {
    std::fs::create_dir_all(out).map_err(|e| AnalysisError::io(out, e))?;
    let json = out.join("lifter-power.json");
    let text = serde_json::to_string_pretty(points).unwrap_or_default();
    tumble::api::files::write_atomic(&json, text.as_bytes())
        .map_err(|e| AnalysisError::io(&json, e))?;
    let md = out.join("lifter-power.md");
    tumble::api::files::write_atomic(&md, report(points, fidelity).as_bytes())
        .map_err(|e| AnalysisError::io(&md, e))?;
    plot(out, points).map_err(|problem| AnalysisError::Format {
        file: out.join("lifter-power.png"),
        line: 0,
        problem,
    })
}

/// The table of every run beside the correlation, and each fill's peak speed in both.
pub fn report(points: &[PowerPoint], fidelity: Fidelity) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Lifter drum net power against Morrell's C-model ({} fidelity)\n",
        fidelity.name()
    );
    let _ = writeln!(
        s,
        "Net power: tumble's mean drive power over {WINDOW_START}-{DURATION} s +- its \
         batch-means standard error ({BATCHES} batches); Morrell: the C-model's net power at \
         packing {PACKING} (in brackets: at {} and {}). Fill J at packing {PACKING}. Critical \
         speed 42.3 / sqrt(D) = {:.2} RPM.\n",
        PACKING_RANGE[0],
        PACKING_RANGE[1],
        morrell::critical_speed(RADIUS) * 60.0
    );
    s.push_str("| beads | J | % critical | RPM | tumble (W) | Morrell (W) | tumble / Morrell |\n");
    s.push_str("|---|---|---|---|---|---|---|\n");
    for p in points {
        let _ = writeln!(
            s,
            "| {} | {:.3} | {} | {:.2} | {:.3} +- {:.3} | {:.3} ({:.3}-{:.3}) | {:.2} |",
            p.beads,
            p.fill,
            p.percent_critical,
            p.rpm,
            p.power,
            p.power_error,
            p.morrell,
            p.morrell_range[0],
            p.morrell_range[1],
            p.power / p.morrell
        );
    }
    let mut fills: Vec<u32> = points.iter().map(|p| p.beads).collect();
    fills.dedup();
    s.push('\n');
    for beads in fills {
        let mine = points.iter().filter(|p| p.beads == beads);
        let peak = mine.max_by(|a, b| a.power.total_cmp(&b.power));
        if let Some(peak) = peak {
            let _ = writeln!(
                s,
                "- {beads} beads (J = {:.3}): tumble's highest power at {}% of critical \
                 (of the speeds run), Morrell's peak at {:.1}%.",
                peak.fill,
                peak.percent_critical,
                correlation_peak(beads)
            );
        }
    }
    s
}

fn plot(out: &Path, points: &[PowerPoint]) -> Result<(), String> {
    let mut figure = Figure::new(
        "lifter-power",
        "Lifter drum net power: tumble against Morrell's C-model",
        "drum speed (% of critical)",
        "net power (W)",
    );
    let mut fills: Vec<u32> = points.iter().map(|p| p.beads).collect();
    fills.dedup();
    for &beads in &fills {
        let j = fill(beads, PACKING);
        let dem: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.beads == beads)
            .map(|p| (p.percent_critical as f64, p.power))
            .collect();
        let curve = |packing: f64| -> Vec<(f64, f64)> {
            (90..=190)
                .map(|k| k as f64 * 0.5)
                .map(|pc| (pc, correlation(beads, pc, packing)))
                .collect()
        };
        figure = figure
            .with(Line::new(
                format!("tumble, {beads} beads (J = {j:.2})"),
                dem,
                Style::Points,
            ))
            .with(Line::new(
                format!("Morrell C-model, J = {j:.2}"),
                curve(PACKING),
                Style::Dashed,
            ));
    }
    tumble::api::plot::render(&figure, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The case keeps everything but the fill, speed, length, outputs and (fast) stiffness
    /// and step.
    #[test]
    fn lifter_case_changes_only_what_it_should() {
        let base = std::fs::read_to_string("../cases/lifter-drum.toml").expect("shipped case");
        let text = lifter_case(&base, 600, 51.7, Fidelity::Fast);
        assert_eq!(text.matches("rpm = 51.7").count(), 3);
        assert!(text.contains("count = 600\n"));
        assert!(text.contains("youngs_modulus = 5.5e8") && text.contains("youngs_modulus = 2e9"));
        assert!(text.contains("dt = 4e-6\n") && text.contains("output_every = 250\n"));
        assert!(text.contains("duration = 4.0\n") && text.contains("vtk_every = 0\n"));
        let changed = base
            .lines()
            .zip(text.lines())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(changed, 10);
        let paper = lifter_case(&base, 1200, 62.0, Fidelity::Paper);
        assert!(paper.contains("youngs_modulus = 55.0e9") && paper.contains("dt = 1e-6\n"));
    }

    /// 1200 beads of radius 5.07 mm are 6.551e-4 m^3 of glass; at packing 0.6 they fill
    /// 1.0918e-3 m^3 of the drum's free 2.8458e-3 m^3 (hand-worked: pi 0.1205^2 0.064 minus
    /// eight 12 x 12 mm bars of 0.064 m).
    #[test]
    fn fill_of_the_shipped_bed() {
        assert!((fill(1200, 0.6) - 1.0918e-3 / 2.8458e-3).abs() < 2e-4);
    }
}
