//! Figures in the layout of the paper's Figs 2–6: four panels — power angle (deg), relative
//! speed (rad/s), control input (p.u.), terminal voltage (p.u.) against time — with both
//! machines of every run overlaid (e.g. closed loop and open loop), written as PNG and SVG.
//!
//! Text is rendered with the embedded DejaVu Sans (`assets/fonts/`, see its license note)
//! through plotters' `ab_glyph` backend, so no system font library is needed.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use systems::plant::{MachineTrace, Trace};

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";
const SIZE: (u32, u32) = (1400, 1000);

/// Which input the "control input" panel shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlSignal {
    /// Applied field voltage `E_f = k_c u_f` (excitation loop, Figs 2–4).
    FieldVoltage,
    /// Applied valve command `P_c` (steam-valve loop, Figs 5–6).
    ValveCommand,
    /// Valve opening `X_e` (steam-valve loop): the actuator the command drives; readable
    /// where a sampled command chatters between its limits.
    ValvePosition,
}

/// One run of a figure: a label for the legend, its trace, and whether it is drawn dashed
/// (the paper's figures compare a closed loop, solid, with the open loop).
#[derive(Debug, Clone, Copy)]
pub struct FigureRun<'a> {
    pub label: &'a str,
    pub trace: &'a Trace,
    pub dashed: bool,
}

/// A four-panel figure.
#[derive(Debug, Clone)]
pub struct Figure<'a> {
    pub title: String,
    /// Right end of the time axis (s).
    pub horizon: f64,
    pub control: ControlSignal,
    /// Drawn in order. Runs of the same line kind get different colour pairs.
    pub runs: Vec<FigureRun<'a>>,
}

/// A figure that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct PlotError {
    pub path: PathBuf,
    pub message: String,
}

struct Panel {
    title: fn(ControlSignal) -> &'static str,
    y_label: &'static str,
    column: fn(&MachineTrace, ControlSignal) -> &[f64],
}

const PANELS: [Panel; 4] = [
    Panel {
        title: |_| "power angle",
        y_label: "angle (degrees)",
        column: |m, _| &m.delta_deg,
    },
    Panel {
        title: |_| "relative speed",
        y_label: "relative speed (rad/s)",
        column: |m, _| &m.omega,
    },
    Panel {
        title: |c| match c {
            ControlSignal::FieldVoltage => "control input: field voltage E_f",
            ControlSignal::ValveCommand => "control input: valve command P_c",
            ControlSignal::ValvePosition => "control input: valve opening X_e",
        },
        y_label: "control input (p.u.)",
        column: |m, c| match c {
            ControlSignal::FieldVoltage => &m.e_f,
            ControlSignal::ValveCommand => &m.p_c,
            ControlSignal::ValvePosition => &m.x_e,
        },
    },
    Panel {
        title: |_| "terminal voltage",
        y_label: "V_t (p.u.)",
        column: |m, _| &m.v_t,
    },
];

/// Writes `<stem>.png` and `<stem>.svg`; returns their paths.
pub fn write_figure(figure: &Figure<'_>, stem: &Path) -> Result<[PathBuf; 2], PlotError> {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        // The bytes are a valid TrueType file shipped with the crate; a failure here would
        // only mean "no text", which `draw` then reports as a font error.
        let _ = register_font(FAMILY, FontStyle::Normal, FONT);
    });
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let fail = |path: &Path, message: String| PlotError {
        path: path.to_path_buf(),
        message,
    };
    {
        let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
        draw(&root, figure).map_err(|m| fail(&png, m))?;
        root.present().map_err(|e| fail(&png, e.to_string()))?;
    }
    {
        let root = SVGBackend::new(&svg, SIZE).into_drawing_area();
        draw(&root, figure).map_err(|m| fail(&svg, m))?;
        root.present().map_err(|e| fail(&svg, e.to_string()))?;
    }
    Ok([png, svg])
}

/// Colour of machine `machine` for the `pair`-th run of its line kind: machine 1 blue,
/// machine 2 red for the first solid and the first dashed run, further runs other pairs.
fn colour(pair: usize, machine: usize) -> RGBColor {
    const PAIRS: [[RGBColor; 2]; 4] = [
        [RGBColor(31, 90, 200), RGBColor(200, 40, 40)],
        [RGBColor(30, 150, 60), RGBColor(150, 60, 170)],
        [RGBColor(230, 140, 20), RGBColor(20, 160, 170)],
        [RGBColor(110, 110, 110), RGBColor(140, 90, 40)],
    ];
    PAIRS[pair % PAIRS.len()][machine % 2]
}

/// `[lo, hi]` of a panel over every run and machine up to the horizon, padded by 5 %.
fn y_range(figure: &Figure<'_>, panel: &Panel) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for run in &figure.runs {
        for m in &run.trace.machines {
            let col = (panel.column)(m, figure.control);
            for (&t, &v) in run.trace.t.iter().zip(col) {
                if t <= figure.horizon && v.is_finite() {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
        }
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-3 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, figure: &Figure<'_>) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(&figure.title, (FAMILY, 26)).map_err(err)?;
    let areas = root.split_evenly((2, 2));
    for (k, (area, panel)) in areas.iter().zip(&PANELS).enumerate() {
        let (lo, hi) = y_range(figure, panel);
        let mut chart = ChartBuilder::on(area)
            .caption((panel.title)(figure.control), (FAMILY, 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..figure.horizon, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc(panel.y_label)
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for (r, run) in figure.runs.iter().enumerate() {
            let pair = figure.runs[..r].iter().filter(|o| o.dashed == run.dashed).count();
            for (i, m) in run.trace.machines.iter().enumerate() {
                let col = (panel.column)(m, figure.control);
                let points: Vec<(f64, f64)> = run
                    .trace
                    .t
                    .iter()
                    .zip(col)
                    .filter(|(t, v)| **t <= figure.horizon && v.is_finite())
                    .map(|(&t, &v)| (t, v))
                    .collect();
                let style = ShapeStyle::from(colour(pair, i)).stroke_width(2);
                let label = format!("gen {} — {}", i + 1, run.label);
                if run.dashed {
                    let series = chart
                        .draw_series(DashedLineSeries::new(points, 10, 6, style))
                        .map_err(err)?;
                    if k == 0 {
                        series.label(label).legend(move |(x, y)| {
                            DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 3, style)
                        });
                    }
                } else {
                    let series = chart.draw_series(LineSeries::new(points, style)).map_err(err)?;
                    if k == 0 {
                        series
                            .label(label)
                            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
                    }
                }
            }
        }
        if k == 0 {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .label_font((FAMILY, 14))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(err)?;
        }
    }
    Ok(())
}
