//! The liner loads of a run in `tumble analyze`: each mesh wall's last window
//! (`liner/<wall>_<K>.csv`, [`crate::features::liner`]) plotted around the drum and across its most
//! loaded stretch (a lifter, where there are lifters).

use super::AnalysisError;
use super::drum::Drum;
use super::outline::{Stroke, square_view};
use super::plot_error;
use crate::Vec3;
use crate::base::plot::{Entry, Figure, Series as Line, Style, Swatch, render};
use crate::engine::kinematics::Pose;
use crate::engine::wall::{Shape, Wall};
use plotters::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One window of one wall's table.
#[derive(Clone, Debug)]
pub struct LinerTable {
    pub wall: String,
    pub window: usize,
    /// The comment line naming the window.
    pub title: String,
    pub centroid: Vec<Vec3>,
    pub area: Vec<f64>,
    pub normal: Vec<Vec3>,
    pub columns: HashMap<String, Vec<f64>>,
}

/// The newest window's file of each wall in `dir/liner/`, as `(wall, window, path)`.
pub fn latest(dir: &Path) -> Vec<(String, usize, PathBuf)> {
    let Ok(entries) = std::fs::read_dir(dir.join("liner")) else {
        return Vec::new();
    };
    let mut newest: HashMap<String, (usize, PathBuf)> = HashMap::new();
    for e in entries.flatten() {
        let path = e.path();
        let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        let Some((wall, k)) = stem.rsplit_once('_') else {
            continue;
        };
        let Ok(k) = k.parse::<usize>() else { continue };
        let slot = newest.entry(wall.to_string()).or_insert((k, path.clone()));
        if k >= slot.0 {
            *slot = (k, path);
        }
    }
    let mut out: Vec<_> = newest.into_iter().map(|(w, (k, p))| (w, k, p)).collect();
    out.sort();
    out
}

/// Reads one `liner/<wall>_<K>.csv`.
pub fn read(path: &Path, wall: &str, window: usize) -> Result<LinerTable, AnalysisError> {
    let text = std::fs::read_to_string(path).map_err(|e| AnalysisError::io(path, e))?;
    let bad = |line: usize, problem: String| AnalysisError::Format {
        file: path.to_path_buf(),
        line,
        problem,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.starts_with('#'));
    let title = text
        .lines()
        .next()
        .unwrap_or("")
        .trim_start_matches("# ")
        .to_string();
    let (_, header) = lines.next().ok_or_else(|| bad(1, "no header".into()))?;
    let names: Vec<&str> = header.split(',').collect();
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (n, line) in lines {
        let row: Vec<&str> = line.split(',').collect();
        if row.len() != names.len() {
            return Err(bad(
                n + 1,
                format!("{} values for {} columns", row.len(), names.len()),
            ));
        }
        for (k, v) in row.iter().enumerate() {
            let x = v
                .parse()
                .map_err(|_| bad(n + 1, format!("`{v}` is not a number")))?;
            values[k].push(x);
        }
    }
    let mut columns: HashMap<String, Vec<f64>> =
        names.iter().map(|s| s.to_string()).zip(values).collect();
    let mut take = |name: &str| {
        columns
            .remove(name)
            .ok_or_else(|| bad(1, format!("no column `{name}`")))
    };
    let triple = |x: Vec<f64>, y: Vec<f64>, z: Vec<f64>| -> Vec<Vec3> {
        (0..x.len()).map(|k| Vec3::new(x[k], y[k], z[k])).collect()
    };
    let centroid = triple(
        take("centroid_x")?,
        take("centroid_y")?,
        take("centroid_z")?,
    );
    let normal = triple(take("normal_x")?, take("normal_y")?, take("normal_z")?);
    let area = take("area")?;
    take("triangle")?;
    Ok(LinerTable {
        wall: wall.to_string(),
        window,
        title,
        centroid,
        area,
        normal,
        columns,
    })
}

/// Angle (degrees, 0 to 360, counter-clockwise about the axis from the section's `h` axis) of
/// a body-frame point, for the mesh at its start position.
fn angle_of(drum: &Drum, x: Vec3) -> f64 {
    let (h, v) = drum.to_section(x);
    v.atan2(h).to_degrees().rem_euclid(360.0)
}

/// Bin width of the plot around the drum, degrees.
const BIN_DEGREES: f64 = 2.0;

/// The area-weighted mean of `column` in bins of [`BIN_DEGREES`] around the axis, over the
/// triangles facing across the axis (the shell and the lifters, not end caps).
fn around(drum: &Drum, table: &LinerTable, column: &[f64]) -> Vec<(f64, f64)> {
    let bins = (360.0 / BIN_DEGREES) as usize;
    let (mut sum, mut area) = (vec![0.0; bins], vec![0.0; bins]);
    for (t, &x) in column.iter().enumerate() {
        if table.normal[t].dot(drum.axis).abs() > 0.5 {
            continue;
        }
        let b = ((angle_of(drum, table.centroid[t]) / BIN_DEGREES) as usize).min(bins - 1);
        sum[b] += x * table.area[t];
        area[b] += table.area[t];
    }
    (0..bins)
        .filter(|&b| area[b] > 0.0)
        .map(|b| ((b as f64 + 0.5) * BIN_DEGREES, sum[b] / area[b]))
        .collect()
}

/// Writes `liner-<wall>-around.png` and `liner-<wall>-section.png` into `out` for every mesh
/// wall with liner loads in the run folder `dir`.
pub fn plots(out: &Path, dir: &Path, walls: &[Wall], drum: &Drum) -> Result<(), AnalysisError> {
    for (wall, window, path) in latest(dir) {
        let table = read(&path, &wall, window)?;
        let column = |name: &str| table.columns.get(name).cloned().unwrap_or_default();
        let (pressure, shear) = (column("pressure"), column("shear_stress"));
        let figure = Figure::new(
            &format!("liner-{wall}-around"),
            &format!("Liner loads around the drum: wall {wall}, window {window}"),
            "angle about the axis from the horizontal, counter-clockwise, mesh at t = 0 (deg)",
            "mean over the window (Pa)",
        )
        .with(Line::new(
            "pressure",
            around(drum, &table, &pressure),
            Style::Line,
        ))
        .with(Line::new(
            "shear stress",
            around(drum, &table, &shear),
            Style::Line,
        ))
        .note(table.title.clone())
        .note(format!(
            "area-weighted means in {BIN_DEGREES} degree bins, over the faces across the axis \
             (shell and lifters, not end caps)"
        ));
        render(&figure, out).map_err(|e| plot_error(out, e))?;
        if let Some(w) = walls.iter().find(|w| w.name == wall)
            && let Shape::Mesh(m) = &w.shape
        {
            let cut = super::outline::mesh_cut(m, &Pose::default(), drum.centre, drum.axis);
            section(
                &out.join(format!("liner-{wall}-section.png")),
                drum,
                &table,
                &cut,
                &pressure,
            )?;
        }
    }
    Ok(())
}

/// A colour for `x` in `[0, 1]`: dark blue through green to yellow (the ends of viridis).
fn heat(x: f64) -> RGBColor {
    let stops = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = x.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let k = (x.floor() as usize).min(stops.len() - 2);
    let f = x - k as f64;
    let mix = |a: f64, b: f64| (a + f * (b - a)).round() as u8;
    let (a, b) = (stops[k], stops[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The mesh's mid-length cut around its most loaded stretch, each segment coloured by its
/// triangle's pressure.
fn section(
    path: &Path,
    drum: &Drum,
    table: &LinerTable,
    cut: &[(u32, [Vec3; 2])],
    pressure: &[f64],
) -> Result<(), AnalysisError> {
    let peak = pressure.iter().copied().fold(0.0, f64::max);
    // Centre of the view: the cut segment of the most loaded triangle.
    let Some(&(_, [a, b])) = cut
        .iter()
        .max_by(|x, y| pressure[x.0 as usize].total_cmp(&pressure[y.0 as usize]))
    else {
        return Ok(());
    };
    let legend: Vec<Entry> = (0..5)
        .map(|k| {
            let f = k as f64 / 4.0;
            Entry {
                label: format!("{} Pa", crate::base::format::sig(f * peak)),
                colour: heat(f),
                swatch: Swatch::Line(Style::Line),
            }
        })
        .chain(std::iter::once(Entry {
            label: "mean pressure on each triangle over the window".into(),
            colour: BLACK,
            swatch: Swatch::Text,
        }))
        .collect();
    let strokes: Vec<Stroke> = cut
        .iter()
        .map(|&(t, [a, b])| Stroke {
            from: drum.to_section(a),
            to: drum.to_section(b),
            colour: heat(if peak > 0.0 {
                pressure[t as usize] / peak
            } else {
                0.0
            }),
            width: 5,
        })
        .collect();
    let caption = format!(
        "Pressure across the liner at mid-length, at its peak: wall {}, window {}",
        table.wall, table.window
    );
    let centre = drum.to_section(0.5 * (a + b));
    square_view(path, &caption, centre, 0.2 * drum.radius, &strokes, &legend)
}
