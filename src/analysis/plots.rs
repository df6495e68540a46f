//! The analysis plots (PNG): time series with their moving averages (the paper's Figs. 6-7
//! a-f), boxplots side by side (Figs. 6-7 g-h), and a cross-section of the bed coloured by tag
//! with its fitted surface (Fig. 4).

use super::AnalysisError;
use super::drum::Drum;
use super::repose::SurfaceFit;
use super::series::Series;
use super::snapshot::Snapshot;
use super::stats::{BoxStats, MOVING_AVERAGE_WINDOW, moving_average};
use crate::plot::{COLOURS, Figure, Series as Line, Style, render};
use plotters::prelude::*;
use std::path::Path;

fn plot_error(path: &Path, e: impl std::fmt::Display) -> AnalysisError {
    AnalysisError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    }
}

/// `dir/<name>.png`: the named columns against time, each with its moving average.
pub fn time_series(
    dir: &Path,
    name: &str,
    title: &str,
    y_label: &str,
    series: &Series,
    columns: &[&str],
) -> Result<(), AnalysisError> {
    let t = series.time();
    let mut figure = Figure::new(name, title, "t (s)", y_label);
    for c in columns {
        let Some(x) = series.column(c) else { continue };
        let ma = moving_average(x, MOVING_AVERAGE_WINDOW);
        figure = figure
            .with(Line::new(
                *c,
                t.iter().copied().zip(x.iter().copied()).collect(),
                Style::Thin,
            ))
            .with(Line::new(
                format!("{c}, {MOVING_AVERAGE_WINDOW}-sample moving average"),
                t.iter().copied().zip(ma).collect(),
                Style::Line,
            ));
    }
    render(&figure, dir).map_err(|e| plot_error(&dir.join(name), e))
}

/// `path`: Tukey boxplots side by side, one per `(label, stats)` (outliers counted in the
/// label, not drawn).
pub fn boxplots(
    path: &Path,
    title: &str,
    y_label: &str,
    boxes: &[(String, BoxStats)],
) -> Result<(), AnalysisError> {
    crate::plot::register_font();
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    let e = |x: &dyn std::fmt::Display| plot_error(path, x);
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let (lo, hi) = boxes
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, b| {
            (a.0.min(b.1.whisker_low), a.1.max(b.1.whisker_high))
        });
    let pad = 0.08 * (hi - lo).max(1e-12);
    let n = boxes.len() as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(60)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.5..n - 0.5, lo - pad..hi + pad)
        .map_err(|x| e(&x))?;
    let labels: Vec<String> = boxes
        .iter()
        .map(|(l, b)| format!("{l} ({} outl.)", b.outliers))
        .collect();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(boxes.len().max(1))
        .x_label_formatter(&|x| {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < labels.len() {
                labels[k as usize].clone()
            } else {
                String::new()
            }
        })
        .y_desc(y_label)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|x| e(&x))?;
    for (k, (_, b)) in boxes.iter().enumerate() {
        let x = k as f64;
        let c = COLOURS[k % COLOURS.len()];
        let w = 0.3;
        chart
            .draw_series([
                Rectangle::new([(x - w, b.q1), (x + w, b.q3)], c.mix(0.25).filled()),
                Rectangle::new([(x - w, b.q1), (x + w, b.q3)], c.stroke_width(2)),
            ])
            .map_err(|x| e(&x))?;
        let lines = [
            vec![(x - w, b.median), (x + w, b.median)],
            vec![(x, b.q3), (x, b.whisker_high)],
            vec![(x, b.q1), (x, b.whisker_low)],
            vec![(x - w / 2.0, b.whisker_high), (x + w / 2.0, b.whisker_high)],
            vec![(x - w / 2.0, b.whisker_low), (x + w / 2.0, b.whisker_low)],
        ];
        for l in lines {
            chart
                .draw_series(std::iter::once(PathElement::new(l, c.stroke_width(2))))
                .map_err(|x| e(&x))?;
        }
    }
    root.present().map_err(|x| e(&x))
}

/// `path`: the beads of one snapshot in the drum's cross-section, coloured by tag, with the
/// drum's circle and the fitted surface segment (and its angle in the title).
pub fn section(
    path: &Path,
    drum: &Drum,
    snapshot: &Snapshot,
    fit: Option<&SurfaceFit>,
) -> Result<(), AnalysisError> {
    crate::plot::register_font();
    let size = 700;
    let root = BitMapBackend::new(path, (size, size)).into_drawing_area();
    let e = |x: &dyn std::fmt::Display| plot_error(path, x);
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let title = match fit {
        Some(f) => format!(
            "t = {:.3} s, surface at {:.1} deg",
            snapshot.t,
            f.angle_degrees.abs()
        ),
        None => format!("t = {:.3} s", snapshot.t),
    };
    let r = 1.05 * drum.radius;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(-r..r, -r..r)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("h (m)")
        .y_desc("v (m)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|x| e(&x))?;
    let circle: Vec<(f64, f64)> = (0..=360)
        .map(|k| {
            let a = (k as f64).to_radians();
            (drum.radius * a.cos(), drum.radius * a.sin())
        })
        .collect();
    chart
        .draw_series(std::iter::once(PathElement::new(
            circle,
            BLACK.stroke_width(2),
        )))
        .map_err(|x| e(&x))?;
    // Pixels per metre, for drawing beads at their size.
    let scale = f64::from(size - 90) / (2.0 * r);
    let (e_h, e_v) = drum.section_axes();
    for (i, x) in snapshot.position.iter().enumerate() {
        let d = *x - drum.centre;
        // The paper's black and green beads.
        let c = if snapshot.tag[i] == 0 {
            RGBColor(40, 40, 40)
        } else {
            RGBColor(44, 160, 44)
        };
        let pixels = (snapshot.radius[i] * scale).max(1.0) as i32;
        chart
            .draw_series(std::iter::once(Circle::new(
                (d.dot(e_h), d.dot(e_v)),
                pixels,
                c.mix(0.6).filled(),
            )))
            .map_err(|x| e(&x))?;
    }
    if let Some(f) = fit {
        let [a, b] = f.segment;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(a[0], a[1]), (b[0], b[1])],
                BLACK.stroke_width(3),
            )))
            .map_err(|x| e(&x))?;
    }
    root.present().map_err(|x| e(&x))
}

/// `dir/flowing-layer.png` (velocity parallel to the surface against height above it, along
/// the normal through the centre) and `dir/surface-velocity.png` (the top layer's velocity
/// along the chord), from [`super::layer`].
pub fn layer(dir: &Path, p: &super::layer::LayerProfile) -> Result<(), AnalysisError> {
    let points: Vec<(f64, f64)> = p
        .velocity
        .iter()
        .zip(&p.depth)
        .map(|(&u, &d)| (u, -d))
        .collect();
    let mut profile = Figure::new(
        "flowing-layer",
        "Flowing layer: velocity along the surface, on the normal through the centre",
        "velocity parallel to the surface, downslope (m/s)",
        "height above the free surface (m)",
    )
    .with(Line::new("window mean", points.clone(), Style::Line))
    .with(Line::new("bin centres", points, Style::Points));
    if let Some(t) = p.thickness {
        let lo = p.velocity.iter().copied().fold(0.0, f64::min);
        let hi = p.velocity.iter().copied().fold(0.0, f64::max);
        profile = profile.with(Line::new(
            format!("layer thickness {:.1} mm", 1e3 * t),
            vec![(lo, -t), (hi, -t)],
            Style::Dashed,
        ));
    }
    render(&profile, dir).map_err(|e| plot_error(&dir.join("flowing-layer.png"), e))?;
    let chord = Figure::new(
        "surface-velocity",
        "Free-surface velocity along the chord (top bead layer)",
        "distance along the surface from the normal through the centre, downslope (m)",
        "velocity parallel to the surface (m/s)",
    )
    .with(Line::new(
        "window mean",
        p.chord
            .iter()
            .copied()
            .zip(p.surface_velocity.iter().copied())
            .collect(),
        Style::Line,
    ));
    render(&chord, dir).map_err(|e| plot_error(&dir.join("surface-velocity.png"), e))
}

/// `dir/rtd.png`: the residence-time density `E(t)` as a histogram outline.
pub fn residence(dir: &Path, r: &super::rtd::Rtd) -> Result<(), AnalysisError> {
    let mut points = Vec::with_capacity(2 * r.curve.len() + 2);
    for &(a, b, e, _) in &r.curve {
        if points.is_empty() {
            points.push((a, 0.0));
        }
        points.push((a, e));
        points.push((b, e));
    }
    if let Some(&(_, b, _, _)) = r.curve.last() {
        points.push((b, 0.0));
    }
    let figure = Figure::new(
        "rtd",
        &format!(
            "Residence-time distribution ({} spheres, mean {:.4} s)",
            r.count, r.mean
        ),
        "residence time t (s)",
        "E(t) (1/s)",
    )
    .with(Line::new("E(t)", points, Style::Line));
    render(&figure, dir).map_err(|e| plot_error(&dir.join("rtd"), e))
}
