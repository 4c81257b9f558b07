//! Heat maps of parameter sweeps: one panel per controller side by side over the same grid,
//! the stable region or the critical clearing time over two parameters, and a colour bar.
//!
//! **Axes.** A cell spans the midpoints to its neighbours, on the parameter's own scale,
//! when the axis values can be drawn so: strictly increasing, with finite cell edges and a
//! span that is neither infinite nor lost in the rounding of the values. Otherwise (values
//! out of order or repeated, `values = [0.5, 1e308]`, …) the cells sit at equal spacing and
//! each tick names its cell's value: a plotting library's tick search on an infinite or
//! degenerate range does not end.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use systems::number::Num;

use super::{FAMILY, PlotError, register_fonts};

/// How the cells of a heat map are coloured.
#[derive(Debug, Clone, PartialEq)]
pub enum HeatScale {
    /// 1 = stable (green), 0 = unstable (red).
    Verdict,
    /// A continuous value on `[min, max]` (viridis-like), with a colour bar labelled `label`;
    /// `saturated_at`: values at or above it are marked "≥" (e.g. a CCT at the search's upper
    /// bound).
    Continuous {
        label: String,
        min: f64,
        max: f64,
        saturated_at: Option<f64>,
    },
}

/// One panel of a heat map: its values row-major over (y, x); `None` is a failed cell (grey).
#[derive(Debug, Clone, PartialEq)]
pub struct HeatPanel {
    pub title: String,
    pub values: Vec<Option<f64>>,
}

/// A heat map: panels side by side over the same grid.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap<'a> {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub scale: HeatScale,
    pub panels: Vec<HeatPanel>,
}

const PANEL_SIZE: (u32, u32) = (720, 680);
const BAR_WIDTH: u32 = 170;
const FAILED: RGBColor = RGBColor(200, 200, 200);

/// Where the cells of one axis sit.
#[derive(Debug, Clone, PartialEq)]
enum CellAxis {
    /// Cell edges on the parameter's scale: midpoints inside, half a step outside.
    Values(Vec<f64>),
    /// `n` cells of unit width centred on `0, 1, …, n − 1`; the ticks name the values.
    Index(usize),
}

/// The smallest span of an axis, relative to its largest magnitude, drawn on the values'
/// scale: below it the edges are a few ulps apart and the cells would not be told apart.
const MIN_RELATIVE_SPAN: f64 = 1e-9;

impl CellAxis {
    fn new(v: &[f64]) -> Self {
        match value_edges(v) {
            Some(e) => CellAxis::Values(e),
            None => CellAxis::Index(v.len().max(1)),
        }
    }

    /// The cell edges (`n + 1`).
    fn edges(&self) -> Vec<f64> {
        match self {
            CellAxis::Values(e) => e.clone(),
            CellAxis::Index(n) => (0..=*n).map(|k| k as f64 - 0.5).collect(),
        }
    }

    /// The tick label of `tick` on an index axis: the value of the cell it centres, else none.
    fn label(values: &[f64], tick: f64) -> String {
        let k = tick.round();
        if (tick - k).abs() > 1e-9 || k < 0.0 {
            return String::new();
        }
        values
            .get(k as usize)
            .map_or_else(String::new, |&v| format!("{}", Num(v)))
    }
}

/// Cell edges around grid values on their own scale (midpoints inside, half a step outside),
/// or `None` where they cannot be drawn so (see the module doc). Every difference is taken of
/// halves, so no intermediate overflows.
fn value_edges(v: &[f64]) -> Option<Vec<f64>> {
    let e = match v {
        [] => return None,
        [only] => {
            let h = 0.05 * only.abs().max(1.0);
            vec![only - h, only + h]
        }
        _ => {
            let n = v.len();
            let mut e = Vec::with_capacity(n + 1);
            e.push(v[0] - (0.5 * v[1] - 0.5 * v[0]));
            e.extend(v.windows(2).map(|w| 0.5 * w[0] + 0.5 * w[1]));
            e.push(v[n - 1] + (0.5 * v[n - 1] - 0.5 * v[n - 2]));
            e
        }
    };
    let increasing = e.windows(2).all(|w| w[0] < w[1]);
    let (lo, hi) = (e[0], e[e.len() - 1]);
    let span = hi - lo;
    let magnitude = lo.abs().max(hi.abs());
    let drawable =
        e.iter().all(|x| x.is_finite()) && span.is_finite() && span >= MIN_RELATIVE_SPAN * magnitude;
    (increasing && drawable).then_some(e)
}

/// A viridis-like colour map on `t ∈ [0, 1]`.
fn viridis(t: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let k = STOPS
        .iter()
        .rposition(|(s, _)| *s <= t)
        .unwrap_or(0)
        .min(STOPS.len() - 2);
    let ((t0, a), (t1, b)) = (STOPS[k], STOPS[k + 1]);
    let f = (t - t0) / (t1 - t0);
    let c = |i: usize| (a[i] + f * (b[i] - a[i])).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

fn cell_colour(scale: &HeatScale, v: Option<f64>) -> RGBColor {
    match (scale, v) {
        (_, None) => FAILED,
        (HeatScale::Verdict, Some(v)) if v >= 0.5 => RGBColor(70, 165, 90),
        (HeatScale::Verdict, Some(_)) => RGBColor(205, 65, 55),
        (HeatScale::Continuous { min, max, .. }, Some(v)) => {
            let span = if max > min { max - min } else { 1.0 };
            viridis((v - min) / span)
        }
    }
}

/// Writes the heat map as a PNG at `path`.
pub fn write_heat_map(map: &HeatMap<'_>, path: &Path) -> Result<PathBuf, PlotError> {
    register_fonts();
    let n = map.panels.len().max(1) as u32;
    let size = (PANEL_SIZE.0 * n + BAR_WIDTH, PANEL_SIZE.1);
    let fail = |message: String| PlotError {
        path: path.to_path_buf(),
        message,
    };
    let root = BitMapBackend::new(path, size).into_drawing_area();
    draw_heat_map(&root, map).map_err(fail)?;
    root.present().map_err(|e| fail(e.to_string()))?;
    Ok(path.to_path_buf())
}

fn draw_heat_map<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, map: &HeatMap<'_>) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(&map.title, (FAMILY, 24)).map_err(err)?;
    let width = root.dim_in_pixel().0;
    let (panels_area, bar_area) = root.split_horizontally(width.saturating_sub(BAR_WIDTH));
    let (x_axis, y_axis) = (CellAxis::new(map.x), CellAxis::new(map.y));
    let (xe, ye) = (x_axis.edges(), y_axis.edges());
    let x_ticks = |t: &f64| CellAxis::label(map.x, *t);
    let y_ticks = |t: &f64| CellAxis::label(map.y, *t);
    let nx = map.x.len();
    for (area, panel) in panels_area
        .split_evenly((1, map.panels.len().max(1)))
        .iter()
        .zip(&map.panels)
    {
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, (FAMILY, 20))
            .margin(14)
            .x_label_area_size(46)
            .y_label_area_size(64)
            .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])
            .map_err(err)?;
        let mut mesh = chart.configure_mesh();
        mesh.disable_mesh()
            .x_desc(map.x_label.as_str())
            .y_desc(map.y_label.as_str())
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 15));
        if let CellAxis::Index(_) = x_axis {
            mesh.x_label_formatter(&x_ticks);
        }
        if let CellAxis::Index(_) = y_axis {
            mesh.y_label_formatter(&y_ticks);
        }
        mesh.draw().map_err(err)?;
        let cells = panel
            .values
            .iter()
            .enumerate()
            .filter(|(k, _)| k / nx.max(1) < map.y.len())
            .map(|(k, v)| {
                let (ix, iy) = (k % nx, k / nx);
                Rectangle::new(
                    [(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])],
                    cell_colour(&map.scale, *v).filled(),
                )
            });
        chart.draw_series(cells).map_err(err)?;
        if let HeatScale::Continuous {
            saturated_at: Some(top),
            ..
        } = &map.scale
        {
            let marks = panel
                .values
                .iter()
                .enumerate()
                .filter(|(_, v)| v.is_some_and(|v| v >= *top))
                .map(|(k, _)| {
                    let (ix, iy) = (k % nx, k / nx);
                    let centre = (0.5 * (xe[ix] + xe[ix + 1]), 0.5 * (ye[iy] + ye[iy + 1]));
                    Text::new("≥", centre, (FAMILY, 12).into_font().color(&BLACK))
                });
            chart.draw_series(marks).map_err(err)?;
        }
    }
    draw_bar(&bar_area, &map.scale).map_err(err)
}

/// The colour bar (continuous) or the legend (verdict), with the failed-cell grey.
fn draw_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: &HeatScale,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = (FAMILY, 14).into_font();
    let swatch = |area: &DrawingArea<DB, Shift>, y: i32, colour: RGBColor, label: &str| {
        area.draw(&Rectangle::new([(10, y), (32, y + 18)], colour.filled()))?;
        area.draw(&Text::new(label.to_string(), (38, y + 2), style.clone()))
    };
    match scale {
        HeatScale::Verdict => {
            swatch(area, 80, cell_colour(scale, Some(1.0)), "stable")?;
            swatch(area, 110, cell_colour(scale, Some(0.0)), "unstable")?;
            swatch(area, 140, FAILED, "failed")?;
        }
        HeatScale::Continuous {
            label,
            min,
            max,
            saturated_at,
        } => {
            let (lo, hi) = if max > min {
                (*min, *max)
            } else {
                (*min, *min + 1.0)
            };
            let (_, h) = area.dim_in_pixel();
            let (top, bottom) = (70, h as i32 - 120);
            let steps = 100;
            for k in 0..steps {
                let t = k as f64 / steps as f64;
                let y0 = bottom - ((bottom - top) as f64 * (t + 1.0 / steps as f64)) as i32;
                let y1 = bottom - ((bottom - top) as f64 * t) as i32;
                area.draw(&Rectangle::new([(14, y0), (40, y1)], viridis(t).filled()))?;
            }
            for k in 0..=4 {
                let t = k as f64 / 4.0;
                let y = bottom - ((bottom - top) as f64 * t) as i32;
                area.draw(&Text::new(
                    format!("{:.3}", Num(lo + t * (hi - lo))),
                    (46, y - 7),
                    style.clone(),
                ))?;
            }
            area.draw(&Text::new(label.clone(), (10, top - 40), style.clone()))?;
            swatch(area, bottom + 20, FAILED, "failed")?;
            if saturated_at.is_some() {
                area.draw(&Text::new(
                    "≥: at the upper bound".to_string(),
                    (10, bottom + 50),
                    style.clone(),
                ))?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{CellAxis, value_edges};

    #[test]
    fn ordinary_values_get_midpoint_edges() {
        let e = value_edges(&[0.1, 0.5, 0.9]).unwrap();
        for (got, want) in e.iter().zip([-0.1, 0.3, 0.7, 1.1]) {
            assert!((got - want).abs() < 1e-15, "{e:?}");
        }
        let e = value_edges(&[2.0]).unwrap();
        assert!((e[0] - 1.9).abs() < 1e-15 && (e[1] - 2.1).abs() < 1e-15, "{e:?}");
    }

    #[test]
    fn values_that_cannot_be_drawn_on_their_scale_fall_back_to_an_index_axis() {
        // Span 2e308 = inf: the tick search of plotters would not end.
        assert_eq!(value_edges(&[1.0, 1e308]), None);
        assert_eq!(value_edges(&[-1e308, 1e308]), None);
        // Out of order, repeated, or not told apart by rounding.
        assert_eq!(value_edges(&[2.0, 1.0]), None);
        assert_eq!(value_edges(&[1.0, 1.0]), None);
        assert_eq!(value_edges(&[1e16, 1e16 + 2.0]), None);
        assert_eq!(CellAxis::new(&[1.0, 1e308]), CellAxis::Index(2));
        assert_eq!(CellAxis::Index(2).edges(), [-0.5, 0.5, 1.5]);
    }

    #[test]
    fn index_ticks_name_their_cells_values() {
        let v = [0.5, 1e308];
        assert_eq!(CellAxis::label(&v, 0.0), "0.5");
        assert_eq!(CellAxis::label(&v, 1.0), "1e308");
        assert_eq!(CellAxis::label(&v, 0.5), "");
        assert_eq!(CellAxis::label(&v, 2.0), "");
        assert_eq!(CellAxis::label(&v, -1.0), "");
    }
}
