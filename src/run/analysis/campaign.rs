//! A wear campaign's folder in `tumble analyze` ([`crate::run::campaign`]): the drive power
//! of each interval against the wear time it stands for, and each worn wall's profile at
//! mid-length after every interval, overlaid around where it wore most.

use super::AnalysisError;
use super::drum::Drum;
use super::outline::{Stroke, square_view};
use super::plot_error;
use super::run_scene::worn_wall;
use crate::Vec3;
use crate::base::plot::{COLOURS, Entry, Figure, Series, Style, Swatch, render};
use crate::engine::kinematics::Pose;
use crate::engine::wall::{Shape, Wall};
use crate::run::campaign::{interval_dir, worn_stl};
use plotters::prelude::*;
use std::path::Path;

/// One line of `campaign.csv`: interval, window, campaign time (s), mean power (W), largest
/// wear depth (m), worn volume (m^3), largest vertex move (m), the power's standard error (W).
pub type Row = Vec<f64>;

/// The rows of `dir/campaign.csv`, `None` when `dir` is not a campaign's folder.
pub fn read(dir: &Path) -> Result<Option<Vec<Row>>, AnalysisError> {
    let path = dir.join("campaign.csv");
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| AnalysisError::io(&path, e))?;
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.starts_with("interval") || line.is_empty() {
            continue;
        }
        let row: Result<Row, _> = line.split(',').map(str::parse::<f64>).collect();
        rows.push(row.map_err(|_| AnalysisError::Format {
            file: path.clone(),
            line: k + 1,
            problem: format!("not a row of numbers: {line:?}"),
        })?);
    }
    Ok(Some(rows))
}

/// Seconds in a year, for the campaign time's axis.
const YEAR: f64 = 365.25 * 86400.0;

/// `campaign-power.png` and `campaign-profile-<wall>.png` for each worn wall of the campaign
/// in `dir`, whose case's walls (as built) are `walls`.
pub fn plots(out: &Path, dir: &Path, walls: &[Wall], drum: &Drum) -> Result<(), AnalysisError> {
    let Some(rows) = read(dir)? else {
        return Ok(());
    };
    let power: Vec<(f64, f64)> = rows.iter().map(|r| (r[3] / YEAR, r[4])).collect();
    let error = |sign: f64| -> Vec<(f64, f64)> {
        rows.iter()
            .map(|r| {
                (
                    r[3] / YEAR,
                    r[4] + sign * 2.0 * r.get(8).copied().unwrap_or(0.0),
                )
            })
            .collect()
    };
    let figure = Figure::new(
        "campaign-power",
        "Wear campaign: drive power per interval",
        "wear time the intervals stand for, simulated time x acceleration (years)",
        "mean drive power over the interval (W)",
    )
    .with(Series::new("mean power", power.clone(), Style::Line))
    .with(Series::new("", power, Style::Points).coloured(0))
    .with(
        Series::new(
            "mean +- 2 standard errors (batch means)",
            error(1.0),
            Style::Dashed,
        )
        .coloured(1),
    )
    .with(Series::new("", error(-1.0), Style::Dashed).coloured(1))
    .note("each interval runs on the profile the intervals before it wore");
    render(&figure, out).map_err(|e| plot_error(out, e))?;
    for wall in walls {
        if !worn_stl(dir, 0, &wall.name).exists() {
            continue;
        }
        let mut profiles = vec![("as built".to_string(), wall.clone())];
        for (k, r) in rows.iter().enumerate() {
            let path = worn_stl(dir, k as u32, &wall.name);
            let worn = worn_wall(wall, &path)?;
            let label = format!(
                "after interval {k} ({} years)",
                crate::base::format::sig(r[3] / YEAR)
            );
            profiles.push((label, worn));
        }
        let path = out.join(format!("campaign-profile-{}.png", wall.name));
        profile_plot(&path, drum, &profiles, rows.last().map_or(0.0, |r| r[7]))?;
    }
    Ok(())
}

/// `tumble analyze` of a campaign's folder: the plots in `dir/plots`, with the case read from
/// the first interval's folder (or `case`); returns the table as Markdown.
pub fn analyze(dir: &Path, case: Option<&Path>) -> Result<String, AnalysisError> {
    let Some(rows) = read(dir)? else {
        return Err(AnalysisError::Format {
            file: dir.join("campaign.csv"),
            line: 0,
            problem: "not a wear campaign's folder".into(),
        });
    };
    let scene = super::run_scene::load_scene(&interval_dir(dir, 0), case)?;
    let drum = Drum::of(&scene)?;
    let out = dir.join("plots");
    std::fs::create_dir_all(&out).map_err(|e| AnalysisError::io(&out, e))?;
    plots(&out, dir, &scene.walls, &drum)?;
    let mut md = String::from(
        "| interval | t (s) | wear time (years) | mean power (W) | largest wear depth (mm) | \
         largest vertex move (mm) |\n|---|---|---|---|---|---|\n",
    );
    for r in &rows {
        md += &format!(
            "| {} | {}-{} | {} | {} | {} | {} |\n",
            r[0],
            crate::base::format::sig(r[1]),
            crate::base::format::sig(r[2]),
            crate::base::format::sig(r[3] / YEAR),
            crate::base::format::sig(r[4]),
            crate::base::format::sig(r[5] * 1e3),
            crate::base::format::sig(r[7] * 1e3)
        );
    }
    md += &format!(
        "\nPlots in {}: campaign-power.png, campaign-profile-<wall>.png. Each interval's own \
         run can be analysed too: tumble analyze {}.\n",
        out.display(),
        interval_dir(dir, 0).display()
    );
    Ok(md)
}

/// The profiles' cuts at the drum's mid-length, in its section's coordinates, around the cut
/// segment that moved most from the first profile to the last.
fn profile_plot(
    path: &Path,
    drum: &Drum,
    profiles: &[(String, Wall)],
    max_move: f64,
) -> Result<(), AnalysisError> {
    let cuts: Vec<Vec<(u32, [Vec3; 2])>> = profiles
        .iter()
        .map(|(_, w)| match &w.shape {
            Shape::Mesh(m) => super::outline::mesh_cut(m, &Pose::default(), drum.centre, drum.axis),
            _ => Vec::new(),
        })
        .collect();
    let (Some(first), Some(last)) = (cuts.first(), cuts.last()) else {
        return Ok(());
    };
    // The view's centre: the segment (of a triangle cut in both) that moved most.
    let moved = |&(t, [a, b]): &(u32, [Vec3; 2])| {
        last.iter()
            .find(|(u, _)| *u == t)
            .map_or(0.0, |(_, [c, d])| {
                (0.5 * (a + b) - 0.5 * (*c + *d)).length()
            })
    };
    let Some(centre) = first.iter().max_by(|x, y| moved(x).total_cmp(&moved(y))) else {
        return Ok(());
    };
    // True scale, wide enough to show the profile around (ten times the largest move), at
    // least 2% of the drum radius across and at most 15%.
    let total = moved(centre);
    let half = (10.0 * total).clamp(0.02 * drum.radius, 0.15 * drum.radius);
    let colour = |k: usize| {
        if k == 0 {
            BLACK
        } else {
            COLOURS[(k - 1) % COLOURS.len()]
        }
    };
    let legend: Vec<Entry> = profiles
        .iter()
        .enumerate()
        .map(|(k, (label, _))| Entry {
            label: label.clone(),
            colour: colour(k),
            swatch: Swatch::Line(Style::Line),
        })
        .chain(std::iter::once(Entry {
            label: format!(
                "true scale; here the liner moved {} mm in all (the last interval's largest \
                 vertex move: {} mm)",
                crate::base::format::sig(total * 1e3),
                crate::base::format::sig(max_move * 1e3)
            ),
            colour: BLACK,
            swatch: Swatch::Text,
        }))
        .collect();
    let strokes: Vec<Stroke> = cuts
        .iter()
        .enumerate()
        .flat_map(|(k, cut)| {
            cut.iter().map(move |&(_, [a, b])| Stroke {
                from: drum.to_section(a),
                to: drum.to_section(b),
                colour: colour(k),
                width: 2,
            })
        })
        .collect();
    let view = drum.to_section(0.5 * (centre.1[0] + centre.1[1]));
    square_view(
        path,
        "Worn liner profile at mid-length, after each interval",
        view,
        half,
        &strokes,
        &legend,
    )
}
