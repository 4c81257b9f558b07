//! Figures in the layout of the paper's Figs 2–6: four panels — power angle (deg), relative
//! speed (rad/s), control input (p.u.), terminal voltage (p.u.) against time — with both
//! machines of every run overlaid (e.g. closed loop and open loop), written as PNG and SVG;
//! and heat maps of parameter sweeps ([`write_heat_map`]): one panel per controller side by
//! side (closed loop beside open loop), the stable region or the critical clearing time over
//! two parameters; and bar charts of contingency screenings ([`write_bar_chart`]): a row per
//! contingency, a bar per controller.
//!
//! A run with more than [`MAX_DRAWN`] machines (an imported network) draws only the
//! [`MAX_DRAWN`] machines of largest angle excursion, over a shaded min–max envelope of all
//! its machines, and says so in the legend. On a network without an infinite bus (the trace
//! carries a centre of inertia) the angle panel shows `δ_i − δ_COI`.
//!
//! Text is rendered with the embedded DejaVu Sans (`assets/fonts/`, see its license note)
//! through plotters' `ab_glyph` backend, so no system font library is needed.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::borrow::Cow;

use systems::plant::{MachineTrace, Trace};

mod bars;
mod heat;

pub use bars::{Bar, BarChart, BarRow, write_bar_chart};
pub use heat::{HeatMap, HeatPanel, HeatScale, write_heat_map};

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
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
    /// Machine names for the legend (an imported network's `30_1`); empty: `gen 1`, `gen 2`, …
    pub machines: &'a [String],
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
    /// The angle panel: relative to the centre of inertia when the trace has one.
    angle: bool,
}

/// Most machines drawn per run; beyond it the envelope stands for the others.
pub const MAX_DRAWN: usize = 8;

const PANELS: [Panel; 4] = [
    Panel {
        title: |_| "power angle",
        y_label: "angle (degrees)",
        column: |m, _| &m.delta_deg,
        angle: true,
    },
    Panel {
        title: |_| "relative speed",
        y_label: "relative speed (rad/s)",
        column: |m, _| &m.omega,
        angle: false,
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
        angle: false,
    },
    Panel {
        title: |_| "terminal voltage",
        y_label: "V_t (p.u.)",
        column: |m, _| &m.v_t,
        angle: false,
    },
];

fn register_fonts() {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        // The bytes are a valid TrueType file shipped with the crate; a failure here would
        // only mean "no text", which `draw` then reports as a font error.
        let _ = register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// Writes `<stem>.png` and `<stem>.svg`; returns their paths.
pub fn write_figure(figure: &Figure<'_>, stem: &Path) -> Result<[PathBuf; 2], PlotError> {
    register_fonts();
    // Appended, not `with_extension`: a stem may contain a dot (`case.v2_single`).
    let with = |ext: &str| {
        let mut p = stem.as_os_str().to_owned();
        p.push(ext);
        PathBuf::from(p)
    };
    let (png, svg) = (with(".png"), with(".svg"));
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

/// The values machine `i` of `trace` shows on `panel`: the panel's column, except on the
/// angle panel of a trace with a centre of inertia, which shows `δ_i − δ_COI`.
fn column<'t>(trace: &'t Trace, i: usize, panel: &Panel, control: ControlSignal) -> Cow<'t, [f64]> {
    match trace.delta_rel_coi_deg(i) {
        Some(rel) if panel.angle => Cow::Owned(rel),
        _ => Cow::Borrowed((panel.column)(&trace.machines[i], control)),
    }
}

/// Colour of the `k`-th drawn machine of a run with more than [`MAX_DRAWN`] machines.
fn many_colour(k: usize) -> RGBColor {
    const PALETTE: [RGBColor; MAX_DRAWN] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
    ];
    PALETTE[k % MAX_DRAWN]
}

/// The [`MAX_DRAWN`] machines of `run` with the largest angle excursion `max |a(t) − a(0)|`
/// up to the horizon (`a` = δ, or δ − δ_COI), in machine order.
fn largest_excursions(run: &FigureRun<'_>, horizon: f64) -> Vec<usize> {
    let angle = &PANELS[0];
    let mut excursion: Vec<(usize, f64)> = (0..run.trace.machines.len())
        .map(|i| {
            let a = column(run.trace, i, angle, ControlSignal::FieldVoltage);
            let first = a.first().copied().unwrap_or(0.0);
            let max = run
                .trace
                .t
                .iter()
                .zip(a.iter())
                .filter(|(t, v)| **t <= horizon && v.is_finite())
                .map(|(_, v)| (v - first).abs())
                .fold(0.0, f64::max);
            (i, max)
        })
        .collect();
    excursion.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut chosen: Vec<usize> = excursion.iter().take(MAX_DRAWN).map(|&(i, _)| i).collect();
    chosen.sort_unstable();
    chosen
}

/// The min–max envelope over every machine of `run` on `panel`: the polygon's outline, upper
/// edge left to right then lower edge back.
fn envelope(run: &FigureRun<'_>, panel: &Panel, figure: &Figure<'_>) -> Vec<(f64, f64)> {
    let cols: Vec<Cow<'_, [f64]>> = (0..run.trace.machines.len())
        .map(|i| column(run.trace, i, panel, figure.control))
        .collect();
    let mut upper = Vec::new();
    let mut lower = Vec::new();
    for (k, &t) in run.trace.t.iter().enumerate() {
        if t > figure.horizon {
            continue;
        }
        let values = cols
            .iter()
            .filter_map(|c| c.get(k).copied())
            .filter(|v| v.is_finite());
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        if lo <= hi {
            upper.push((t, hi));
            lower.push((t, lo));
        }
    }
    upper.extend(lower.into_iter().rev());
    upper
}

/// `[lo, hi]` of a panel over every run and machine up to the horizon, padded by 5 %.
fn y_range(figure: &Figure<'_>, panel: &Panel) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for run in &figure.runs {
        for i in 0..run.trace.machines.len() {
            let col = column(run.trace, i, panel, figure.control);
            for (&t, &v) in run.trace.t.iter().zip(col.iter()) {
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
    // A run that blew up is drawn clipped at ±DRAWN_LIMIT, so that the padded range and its
    // span stay finite (a tick search on an infinite range does not end).
    let (lo, hi) = (
        lo.clamp(-DRAWN_LIMIT, DRAWN_LIMIT),
        hi.clamp(-DRAWN_LIMIT, DRAWN_LIMIT),
    );
    let pad = ((hi - lo) * 0.05).max(1e-3 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

/// The largest magnitude a figure's value axis shows.
const DRAWN_LIMIT: f64 = 1e300;

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, figure: &Figure<'_>) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(&figure.title, (FAMILY, 26)).map_err(err)?;
    let areas = root.split_evenly((2, 2));
    for (k, (area, panel)) in areas.iter().zip(&PANELS).enumerate() {
        let (lo, hi) = y_range(figure, panel);
        let relative = panel.angle && figure.runs.iter().any(|r| r.trace.coi.is_some());
        let caption = if relative {
            "power angle relative to the centre of inertia"
        } else {
            (panel.title)(figure.control)
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FAMILY, 20))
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
            let n = run.trace.machines.len();
            let drawn: Vec<usize> = if n > MAX_DRAWN {
                let fill = colour(pair, usize::from(run.dashed)).mix(0.18).filled();
                let series = chart
                    .draw_series(std::iter::once(Polygon::new(envelope(run, panel, figure), fill)))
                    .map_err(err)?;
                if k == 0 {
                    let reference = if run.trace.coi.is_some() {
                        " (rel. COI)"
                    } else {
                        ""
                    };
                    series
                        .label(format!(
                            "{} — all {n} machines (min–max); lines: the {MAX_DRAWN} of largest angle excursion{reference}, named at their ends",
                            run.label
                        ))
                        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 24, y + 6)], fill));
                }
                largest_excursions(run, figure.horizon)
            } else {
                (0..n).collect()
            };
            for (slot, &i) in drawn.iter().enumerate() {
                let col = column(run.trace, i, panel, figure.control);
                let points: Vec<(f64, f64)> = run
                    .trace
                    .t
                    .iter()
                    .zip(col.iter())
                    .filter(|(t, v)| **t <= figure.horizon && v.is_finite())
                    .map(|(&t, &v)| (t, v))
                    .collect();
                let line_colour = if n > MAX_DRAWN {
                    many_colour(slot)
                } else {
                    colour(pair, i)
                };
                let style = ShapeStyle::from(line_colour).stroke_width(2);
                let name = figure
                    .machines
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| format!("gen {}", i + 1));
                // With many machines the legend holds only the envelope: each drawn line
                // carries its machine's name at its end instead, so no legend hides the data.
                if n > MAX_DRAWN
                    && let Some(&(t, v)) = points.last()
                {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            name.clone(),
                            (t, v),
                            (FAMILY, 13).into_font().color(&line_colour),
                        )))
                        .map_err(err)?;
                }
                let label = format!("{name} — {}", run.label);
                let in_legend = k == 0 && n <= MAX_DRAWN;
                if run.dashed {
                    let series = chart
                        .draw_series(DashedLineSeries::new(points, 10, 6, style))
                        .map_err(err)?;
                    if in_legend {
                        series.label(label).legend(move |(x, y)| {
                            DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 3, style)
                        });
                    }
                } else {
                    let series = chart.draw_series(LineSeries::new(points, style)).map_err(err)?;
                    if in_legend {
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
