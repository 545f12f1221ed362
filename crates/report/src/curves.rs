//! Cumulative error curves: for each method, the fraction of points whose
//! geodesic error is within a threshold (in units of `sqrt(area of X)`),
//! the mean of its records' curves ([`benchmark::Score::curve`]) over the
//! pairs of one class, and over every pair. Drawn as SVG with `plotters`,
//! and written as CSV.

use crate::error::{ReportError, Result};
use benchmark::measure::{CURVE_STEP, CURVE_STEPS};
use benchmark::tables::{Record, Status};
use dataset::Class;
use plotters::prelude::*;
use std::fmt::Write as _;

/// One method's line in a plot.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveLine {
    /// The method.
    pub method: String,
    /// Scored pairs the mean is over.
    pub pairs: usize,
    /// The mean curve, [`CURVE_STEPS`] points (empty if no pair was scored).
    pub points: Vec<f64>,
}

/// One plot: a class, or every pair.
#[derive(Clone, Debug, PartialEq)]
pub struct CurvePlot {
    /// File stem: `all`, or the class's file name (`isometry`, ...).
    pub name: String,
    /// Title: `All pairs`, or the class's title.
    pub title: String,
    /// One line per method, in the given order.
    pub lines: Vec<CurveLine>,
}

/// The threshold of curve point `i`.
pub fn threshold(i: usize) -> f64 {
    i as f64 * CURVE_STEP
}

/// The plot over every pair, then one per class that has pairs in `records`,
/// each with one line per method of `methods`.
pub fn curve_plots(records: &[Record], methods: &[String]) -> Vec<CurvePlot> {
    let line = |method: &str, class: Option<Class>| {
        let curves: Vec<&Vec<f64>> = records
            .iter()
            .filter(|r| r.method == method && r.status == Status::Ok)
            .filter(|r| class.is_none() || r.key().map(|k| k.class) == class)
            .filter_map(|r| r.score.as_ref().map(|s| &s.curve))
            .filter(|c| c.len() == CURVE_STEPS)
            .collect();
        let points = if curves.is_empty() {
            vec![]
        } else {
            (0..CURVE_STEPS)
                .map(|i| curves.iter().map(|c| c[i]).sum::<f64>() / curves.len() as f64)
                .collect()
        };
        CurveLine {
            method: method.to_string(),
            pairs: curves.len(),
            points,
        }
    };
    let plot = |class: Option<Class>| CurvePlot {
        name: class.map_or("all", |c| c.file_name()).to_string(),
        title: class.map_or("All pairs", |c| c.title()).to_string(),
        lines: methods.iter().map(|m| line(m, class)).collect(),
    };
    let present: Vec<Class> = Class::ALL
        .into_iter()
        .filter(|c| records.iter().any(|r| r.key().map(|k| k.class) == Some(*c)))
        .collect();
    std::iter::once(plot(None))
        .chain(present.into_iter().map(|c| plot(Some(c))))
        .collect()
}

/// Line colours: distinct, dark enough on white (a qualitative set chosen
/// for this report).
const COLOURS: [(u8, u8, u8); 8] = [
    (31, 100, 180),
    (230, 120, 20),
    (40, 150, 60),
    (200, 40, 40),
    (130, 90, 180),
    (120, 80, 60),
    (220, 100, 180),
    (90, 90, 90),
];

/// The colour of the `i`-th method's line.
pub fn line_colour(i: usize) -> RGBColor {
    let (r, g, b) = COLOURS[i % COLOURS.len()];
    RGBColor(r, g, b)
}

/// The plot as an SVG document, `width` x `height` pixels.
pub fn to_svg(plot: &CurvePlot, width: u32, height: u32) -> Result<String> {
    let mut svg = String::new();
    draw(plot, &mut svg, width, height).map_err(|e| ReportError::Plot(e.to_string()))?;
    Ok(svg)
}

fn draw(
    plot: &CurvePlot,
    svg: &mut String,
    width: u32,
    height: u32,
) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, (width, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let top = threshold(CURVE_STEPS - 1);
    let mut chart = ChartBuilder::on(&root)
        .caption(&plot.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(48)
        .build_cartesian_2d(0f64..top, 0f64..1f64)?;
    chart
        .configure_mesh()
        .x_desc("geodesic error / sqrt(area)")
        .y_desc("fraction of points")
        .x_labels(6)
        .y_labels(6)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for (i, line) in plot.lines.iter().enumerate() {
        if line.points.is_empty() {
            continue;
        }
        let colour = line_colour(i);
        let style = ShapeStyle::from(&colour).stroke_width(2);
        chart
            .draw_series(LineSeries::new(
                line.points
                    .iter()
                    .enumerate()
                    .map(|(k, &f)| (threshold(k), f)),
                style,
            ))?
            .label(format!("{} ({})", line.method, line.pairs))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()?;
    root.present()?;
    Ok(())
}

/// Every plot's lines as CSV: `plot,method,pairs,threshold,fraction`, one
/// row per point.
pub fn to_csv(plots: &[CurvePlot]) -> String {
    let mut s = String::from("plot,method,pairs,threshold,fraction\n");
    for p in plots {
        for l in &p.lines {
            for (i, f) in l.points.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "{},{},{},{:.3},{f}",
                    p.name,
                    csv_field(&l.method),
                    l.pairs,
                    threshold(i)
                );
            }
        }
    }
    s
}

/// `s` quoted if it holds a comma or a quote.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
