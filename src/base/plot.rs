//! Line and scatter charts as PNG with `plotters` (bitmap backend, vendored font).

use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    Line,
    Points,
    /// A dashed reference line (theory).
    Dashed,
    /// A thin, light line (raw samples under their average).
    Thin,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    /// Index into `COLOURS`; by default the series' own index (a sample and its average
    /// share one).
    pub colour: Option<usize>,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            label: label.into(),
            points,
            style,
            colour: None,
        }
    }

    /// Drawn in colour `k` of `COLOURS`.
    pub fn coloured(mut self, k: usize) -> Self {
        self.colour = Some(k);
        self
    }
}

/// A shaded span of x (a time window), drawn under the series and named in the legend.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    pub from: f64,
    pub to: f64,
    pub label: String,
}

/// One chart.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Figure {
    /// File stem of the PNG.
    pub name: String,
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    /// A shaded span of x, if any.
    pub band: Option<Band>,
    /// Lines of text after the legend's entries (how to read the chart).
    pub notes: Vec<String>,
}

impl Figure {
    pub fn new(name: &str, title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            name: name.into(),
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Default::default()
        }
    }

    pub fn log_log(mut self) -> Self {
        self.log_x = true;
        self.log_y = true;
        self
    }

    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Adds a line of text to the legend.
    pub fn note(mut self, text: impl Into<String>) -> Self {
        self.notes.push(text.into());
        self
    }

    /// Shades x from `from` to `to`, named `label` in the legend.
    pub fn shade(mut self, from: f64, to: f64, label: impl Into<String>) -> Self {
        self.band = Some(Band {
            from,
            to,
            label: label.into(),
        });
        self
    }
}

static FONT: Once = Once::new();

/// Registers the vendored DejaVu Sans as plotters' "sans-serif".
pub(crate) fn register_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../assets/DejaVuSans.ttf"),
        );
    });
}

/// The series colours (matplotlib's first eight).
pub(crate) const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if log {
        (lo / 1.5, hi * 1.5)
    } else {
        let pad = 0.05 * (hi - lo).max(1e-12 * hi.abs().max(1.0));
        (lo - pad, hi + pad)
    }
}

/// A tick label of at most 4 significant digits: plain between 1e-3 and 1e4, else `1.5e-7`
/// (plotters' own would print 1e-5 as `9.999999999e-6`). On a log axis only the ticks at 1, 2
/// and 5 times a power of ten are labelled, so that the labels do not run into each other; on
/// a linear axis of extent `span` a tick within round-off of zero is `0`.
pub(crate) fn tick(v: f64, log: bool, span: f64) -> String {
    if v == 0.0 || (!log && v.abs() < 1e-9 * span) {
        return "0".into();
    }
    let a = v.abs();
    if log {
        let mantissa = a / 10f64.powf(a.log10().floor());
        if ![1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-6) {
            return String::new();
        }
    }
    if (1e-3..1e4).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{v:.1e}");
        s.replace(".0e", "e")
    }
}

/// Width of every chart, and height of its plotting part (the legend goes below).
const WIDTH: u32 = 900;
const CHART_HEIGHT: u32 = 560;

/// How a legend entry's swatch is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Swatch {
    Line(Style),
    /// A filled box (a shaded band, a box plot).
    Shade(f64),
    /// A filled circle of this radius.
    Dot(i32),
    /// An open circle (outliers).
    Ring,
    /// Text alone.
    Text,
}

/// One legend entry.
pub(crate) struct Entry {
    pub label: String,
    pub colour: RGBColor,
    pub swatch: Swatch,
}

/// Columns of a legend strip `width` pixels wide: two when every label fits half of it.
fn legend_columns(entries: &[Entry], width: u32) -> usize {
    // DejaVu Sans at 14 px is about 7.5 px per character; 40 px for the swatch.
    let longest = entries
        .iter()
        .map(|e| e.label.chars().count())
        .max()
        .unwrap_or(0);
    if 40.0 + 7.5 * longest as f64 <= f64::from(width) / 2.0 - 20.0 {
        2
    } else {
        1
    }
}

/// Height of the strip that [`draw_legend`] needs for `entries`.
pub(crate) fn legend_height(entries: &[Entry], width: u32) -> u32 {
    if entries.is_empty() {
        return 0;
    }
    let rows = entries.len().div_ceil(legend_columns(entries, width));
    12 + 22 * rows as u32
}

/// Draws `entries` in rows on `area` (a strip of its own, outside the data), from `left`
/// pixels in.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[Entry],
    left: i32,
) -> Result<(), String> {
    let (width, _) = area.dim_in_pixel();
    let columns = legend_columns(entries, width);
    let column_width = (width as i32 - left - 10) / columns as i32;
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    for (k, entry) in entries.iter().enumerate() {
        let x = left + (k % columns) as i32 * column_width;
        let y = 12 + (k / columns) as i32 * 22;
        let c = entry.colour;
        match entry.swatch {
            Swatch::Line(Style::Dashed) => {
                for d in [0, 12] {
                    area.draw(&PathElement::new(
                        vec![(x + d, y), (x + d + 7, y)],
                        c.stroke_width(2),
                    ))
                    .map_err(e)?
                }
            }
            Swatch::Line(Style::Points) => area
                .draw(&Circle::new((x + 10, y), 4, c.filled()))
                .map_err(e)?,
            Swatch::Line(Style::Thin) => area
                .draw(&PathElement::new(
                    vec![(x, y), (x + 20, y)],
                    c.mix(0.35).stroke_width(2),
                ))
                .map_err(e)?,
            Swatch::Line(Style::Line) => area
                .draw(&PathElement::new(
                    vec![(x, y), (x + 20, y)],
                    c.stroke_width(3),
                ))
                .map_err(e)?,
            Swatch::Shade(alpha) => area
                .draw(&Rectangle::new(
                    [(x, y - 6), (x + 20, y + 6)],
                    c.mix(alpha).filled(),
                ))
                .map_err(e)?,
            Swatch::Dot(r) => area
                .draw(&Circle::new((x + 10, y), r, c.filled()))
                .map_err(e)?,
            Swatch::Ring => area
                .draw(&Circle::new((x + 10, y), 3, c.stroke_width(1)))
                .map_err(e)?,
            Swatch::Text => {}
        }
        let indent = if entry.swatch == Swatch::Text { 0 } else { 30 };
        area.draw(&Text::new(
            entry.label.clone(),
            (x + indent, y - 8),
            ("sans-serif", 14).into_font(),
        ))
        .map_err(e)?;
    }
    Ok(())
}

/// The band's shade.
const BAND: RGBColor = RGBColor(120, 120, 120);

/// The legend entries of `figure`: the band, then the series.
fn entries(figure: &Figure) -> Vec<Entry> {
    let band = figure.band.iter().map(|b| Entry {
        label: b.label.clone(),
        colour: BAND,
        swatch: Swatch::Shade(0.18),
    });
    let series = figure.series.iter().enumerate().map(|(k, s)| Entry {
        label: s.label.clone(),
        colour: COLOURS[s.colour.unwrap_or(k) % COLOURS.len()],
        swatch: Swatch::Line(s.style),
    });
    let notes = figure.notes.iter().map(|n| Entry {
        label: n.clone(),
        colour: BLACK,
        swatch: Swatch::Text,
    });
    band.chain(series)
        .filter(|e| !e.label.is_empty())
        .chain(notes)
        .collect()
}

/// The axes, the band and the series of `figure` on `chart`, whatever its axes' scales
/// (linear or logarithmic, each a coordinate type of its own); `bounds` are the axes'
/// `(x0, x1, y0, y1)` and `e` names the file in an error.
fn draw_chart<X, Y>(
    mut chart: ChartContext<'_, BitMapBackend<'_>, Cartesian2d<X, Y>>,
    figure: &Figure,
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    e: &dyn Fn(&dyn std::fmt::Display) -> String,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(figure.x_label.as_str())
        .y_desc(figure.y_label.as_str())
        .x_label_formatter(&|v| tick(*v, figure.log_x, x1 - x0))
        .y_label_formatter(&|v| tick(*v, figure.log_y, y1 - y0))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|x| e(&x))?;
    if let Some(b) = &figure.band {
        let (lo, hi) = (b.from.max(x0), b.to.min(x1));
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(lo, y0), (hi, y1)],
                BAND.mix(0.18).filled(),
            )))
            .map_err(|x| e(&x))?;
    }
    for (k, s) in figure.series.iter().enumerate() {
        let colour = COLOURS[s.colour.unwrap_or(k) % COLOURS.len()];
        let points: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .filter(|p| (!figure.log_x || p.0 > 0.0) && (!figure.log_y || p.1 > 0.0))
            .collect();
        let drawn = match s.style {
            Style::Line => chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                .map(|_| ()),
            Style::Thin => chart
                .draw_series(LineSeries::new(points, colour.mix(0.35).stroke_width(1)))
                .map(|_| ()),
            Style::Dashed => chart
                .draw_series(DashedLineSeries::new(points, 8, 5, colour.stroke_width(2)))
                .map(|_| ()),
            Style::Points => chart
                .draw_series(
                    points
                        .into_iter()
                        .map(|p| Circle::new(p, 4, colour.filled())),
                )
                .map(|_| ()),
        };
        drawn.map_err(|x| e(&x))?;
    }
    Ok(())
}

/// Writes the figure as `dir/<name>.png`: the chart, and its legend in a strip below it.
pub fn render(figure: &Figure, dir: &Path) -> Result<(), String> {
    register_font();
    let path = dir.join(format!("{}.png", figure.name));
    let legend = entries(figure);
    let strip = legend_height(&legend, WIDTH);
    let root = BitMapBackend::new(&path, (WIDTH, CHART_HEIGHT + strip)).into_drawing_area();
    let e = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let (upper, lower) = root.split_vertically(CHART_HEIGHT);
    let all = || figure.series.iter().flat_map(|s| s.points.iter());
    let (x0, x1) = range(all().map(|p| p.0), figure.log_x);
    let (y0, y1) = range(all().map(|p| p.1), figure.log_y);
    let mut builder = ChartBuilder::on(&upper);
    builder
        .caption(&figure.title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70);
    let bounds = (x0, x1, y0, y1);
    match (figure.log_x, figure.log_y) {
        (false, false) => {
            let chart = builder.build_cartesian_2d(x0..x1, y0..y1);
            draw_chart(chart.map_err(|x| e(&x))?, figure, bounds, &e)?
        }
        (true, true) => {
            let chart = builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale());
            draw_chart(chart.map_err(|x| e(&x))?, figure, bounds, &e)?
        }
        (true, false) => {
            let chart = builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1);
            draw_chart(chart.map_err(|x| e(&x))?, figure, bounds, &e)?
        }
        (false, true) => {
            let chart = builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale());
            draw_chart(chart.map_err(|x| e(&x))?, figure, bounds, &e)?
        }
    }
    draw_legend(&lower, &legend, 70).map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_carry_no_float_noise_and_no_negative_zero() {
        // What plotters hands the formatter on a span of 0.2 m centred on 0.
        assert_eq!(tick(-1.3877787807814457e-17, false, 0.2), "0");
        assert_eq!(tick(0.1 + 0.2, false, 1.0), "0.3");
        assert_eq!(tick(-0.05, false, 0.2), "-0.05");
        assert_eq!(tick(1e-5, false, 1e-4), "1e-5");
        assert_eq!(tick(9.999999999e-6, false, 1e-4), "1e-5");
        assert_eq!(tick(12345.0, false, 1e5), "1.2e4");
        // A log axis labels 1, 2 and 5 times a power of ten only.
        assert_eq!(tick(2e-3, true, 1.0), "0.002");
        assert_eq!(tick(3e-3, true, 1.0), "");
    }

    #[test]
    fn a_legend_with_short_labels_takes_two_columns() {
        let entry = |label: &str| Entry {
            label: label.into(),
            colour: BLACK,
            swatch: Swatch::Line(Style::Line),
        };
        let short: Vec<Entry> = ["a", "b", "c"].map(entry).into();
        assert_eq!(legend_height(&short, 900), 12 + 2 * 22);
        let long = [entry(&"x".repeat(60)), entry("b")];
        assert_eq!(legend_height(&long, 900), 12 + 2 * 22);
        assert_eq!(legend_height(&[], 900), 0);
    }
}
