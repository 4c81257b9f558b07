//! Horizontal grouped bar charts: one row per item (a contingency), one bar per series (a
//! controller) in the series' colour, the rows top to bottom in the order given, and a note
//! at the left of a row that has one (why a bar is missing). A bar at the top of its range
//! (`at_least`) ends in "≥". Each row is [`ROW_HEIGHT`] pixels high, so a hundred rows stay
//! legible.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{FAMILY, PlotError, register_fonts};

/// One bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bar {
    pub value: f64,
    /// The value is a lower bound (drawn with "≥" at its end).
    pub at_least: bool,
}

/// One row: its label on the axis, a bar or none per series, and a note.
#[derive(Debug, Clone, PartialEq)]
pub struct BarRow {
    pub label: String,
    pub bars: Vec<Option<Bar>>,
    /// Drawn in the row where its bars are missing (`""`: none).
    pub note: String,
}

/// A chart: series names for the legend, rows top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct BarChart {
    pub title: String,
    pub x_label: String,
    pub series: Vec<String>,
    pub rows: Vec<BarRow>,
}

/// Pixels per row.
pub const ROW_HEIGHT: u32 = 18;
const WIDTH: u32 = 1400;
/// Title, legend, axis and margins.
const FRAME_HEIGHT: u32 = 150;
/// The band under the title that holds the legend.
const LEGEND_HEIGHT: u32 = 30;
const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// Writes the chart as a PNG at `path`.
pub fn write_bar_chart(chart: &BarChart, path: &Path) -> Result<PathBuf, PlotError> {
    register_fonts();
    let height = FRAME_HEIGHT + ROW_HEIGHT * chart.rows.len().max(1) as u32;
    let fail = |message: String| PlotError {
        path: path.to_path_buf(),
        message,
    };
    let root = BitMapBackend::new(path, (WIDTH, height)).into_drawing_area();
    draw(&root, chart).map_err(fail)?;
    root.present().map_err(|e| fail(e.to_string()))?;
    Ok(path.to_path_buf())
}

/// The right end of the value axis: 40 % beyond the longest bar, room for the notes (1 with
/// no bar).
fn x_max(chart: &BarChart) -> f64 {
    let top = chart
        .rows
        .iter()
        .flat_map(|r| r.bars.iter().flatten())
        .map(|b| b.value)
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    if top > 0.0 { 1.4 * top } else { 1.0 }
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, chart: &BarChart) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(&chart.title, (FAMILY, 22)).map_err(err)?;
    let (legend, root) = root.split_vertically(LEGEND_HEIGHT);
    draw_legend(&legend, &chart.series).map_err(err)?;
    let n = chart.rows.len().max(1);
    let x_max = x_max(chart);
    // Row r (0 at the top) is centred on y = n − 1 − r.
    let y = |r: usize| (n - 1 - r) as f64;
    let mut c = ChartBuilder::on(&root)
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(170)
        .build_cartesian_2d(0.0..x_max, -0.5..(n as f64 - 0.5))
        .map_err(err)?;
    let labels = |t: &f64| {
        let k = t.round();
        if (t - k).abs() > 1e-6 || k < 0.0 || k as usize >= n {
            return String::new();
        }
        chart
            .rows
            .get(n - 1 - k as usize)
            .map_or_else(String::new, |r| r.label.clone())
    };
    c.configure_mesh()
        .disable_y_mesh()
        .y_labels(n)
        .y_label_formatter(&labels)
        .x_desc(chart.x_label.as_str())
        .label_style((FAMILY, 13))
        .axis_desc_style((FAMILY, 15))
        .draw()
        .map_err(err)?;
    let m = chart.series.len().max(1);
    // The bars of a row share 80 % of its height.
    let h = 0.8 / m as f64;
    for s in 0..chart.series.len() {
        let colour = COLOURS[s % COLOURS.len()];
        let bars = chart.rows.iter().enumerate().filter_map(|(r, row)| {
            let bar = row.bars.get(s).copied().flatten()?;
            let top = y(r) + 0.4 - s as f64 * h;
            Some(Rectangle::new(
                [(0.0, top), (bar.value.max(0.0), top - h)],
                colour.filled(),
            ))
        });
        c.draw_series(bars).map_err(err)?;
        let marks = chart.rows.iter().enumerate().filter_map(|(r, row)| {
            let bar = row.bars.get(s).copied().flatten().filter(|b| b.at_least)?;
            let mid = y(r) + 0.4 - (s as f64 + 0.5) * h;
            Some(Text::new(
                "≥",
                (bar.value.max(0.0), mid),
                (FAMILY, 12)
                    .into_font()
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Left, VPos::Center)),
            ))
        });
        c.draw_series(marks).map_err(err)?;
    }
    let notes = chart
        .rows
        .iter()
        .enumerate()
        .filter(|(_, row)| !row.note.is_empty())
        .map(|(r, row)| {
            // After the longest bar of the row, so a note never hides one.
            let end = row.bars.iter().flatten().map(|b| b.value).fold(0.0, f64::max);
            Text::new(
                row.note.clone(),
                (end + 0.01 * x_max, y(r)),
                (FAMILY, 12)
                    .into_font()
                    .color(&RGBColor(90, 90, 90))
                    .pos(Pos::new(HPos::Left, VPos::Center)),
            )
        });
    c.draw_series(notes).map_err(err)?;
    Ok(())
}

/// The series' swatches and names in a row, centred in `area` (above the plot, where no bar
/// can be hidden).
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[String],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    const ENTRY: i32 = 180;
    let (w, _) = area.dim_in_pixel();
    let start = (w as i32 - ENTRY * series.len() as i32).max(0) / 2;
    for (s, name) in series.iter().enumerate() {
        let x = start + ENTRY * s as i32;
        let colour = COLOURS[s % COLOURS.len()];
        area.draw(&Rectangle::new([(x, 8), (x + 18, 22)], colour.filled()))?;
        area.draw(&Text::new(name.clone(), (x + 24, 7), (FAMILY, 15).into_font()))?;
    }
    Ok(())
}
