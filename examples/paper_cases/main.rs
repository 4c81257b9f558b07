//! The paper's Section 5: cases 1–5, both readings of the faulted line, each in closed loop
//! with the generated controllers and in open loop — beside them, for the excitation cases,
//! the printed law (94) through the inverse transform (62), and for the steam-valve cases the
//! governor droop alone. Writes a four-panel figure (PNG, SVG) per case and reading and a CSV
//! per run into the output directory, and prints a summary table (or, with `--json`, one
//! JSON object). `docs/cases.md` describes every output.
//!
//! ```text
//! cargo run --release --example paper_cases -- [--out DIR] [--case K]... [--case-file PATH]...
//!     [--excitation-design PATH] [--steam-valve-design PATH] [--no-plots] [--json] [--ideal-valve]
//! cargo run --release --example paper_cases -- --valve-study [--case K]... [--json]
//! ```
//!
//! `--case-file` runs any case file (e.g. one with a machine or a line added); the
//! controllers come from the paper's design files `data/design/` unless `--*-design` names
//! others (a design file must describe the case's machines, in order).
//!
//! - `--ideal-valve` adds, for cases 4–5, the paper's idealization: the steam-valve law on
//!   the linear valve (5) with no limit at all, evaluated continuously. Its fastest mode is
//!   near −3e6 s⁻¹, so it is integrated at microsecond steps (10–15 s per run); its
//!   figures are `<case>_<reading>_ideal.{png,svg}`.
//! - `--valve-study` runs the steam-valve cases under every combination of valve limits,
//!   command range and controller sampling of `study::grid` instead (no figures) and prints
//!   one row per combination.
//!
//! A run is case × reading × controller choice. To add a controller, push one
//! [`ControllerChoice`] in [`controller_choices`]: a name, a legend label, the cases it
//! applies to, optional valve limits and solver settings, the figure it is drawn in, and a
//! function building one `MachineControl` per machine from the study and its operating point.

mod report;
mod study;

use std::error::Error;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Parser;
use pgdsl::Designed;
use pgdsl_suite::plot::{ControlSignal, Figure, FigureRun, write_figure};
use systems::cases::{Case, ControlLoop, LineReading, Study, paper, paper_case};
use systems::controllers::{
    EXCITATION_EVALUATION, ParameterCheck, STEAM_VALVE_EVALUATION, excitation_controls,
    paper_excitation_design, paper_steam_valve_design, steam_valve_controls,
};
use systems::design_file::DesignFile;
use systems::models::{Excitation, SteamValve};
use systems::plant::{
    ConstantCommand, Evaluation, ExcitationAdapter, MachineControl, MetricsOptions, OperatingPoint,
    RunMetrics, SimOptions, SimResult, ValveLimits, linear_excitation_law, run_metrics, simulate,
};

#[derive(Parser)]
#[command(about = "Simulate the paper's cases 1-5 (Section 5)")]
struct Args {
    /// Output directory for figures and CSV files.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Only these cases (1-5); repeatable. Default: all (the study: 4 and 5).
    #[arg(long = "case")]
    cases: Vec<usize>,
    /// Run this case file (repeatable); with no `--case`, only the files are run.
    #[arg(long = "case-file")]
    case_files: Vec<PathBuf>,
    /// Design file of the excitation loop (default: data/design/paper_excitation.toml).
    #[arg(long)]
    excitation_design: Option<PathBuf>,
    /// Design file of the steam-valve loop (default: data/design/paper_steam_valve.toml).
    #[arg(long)]
    steam_valve_design: Option<PathBuf>,
    /// Skip the figures (CSV and summary only).
    #[arg(long)]
    no_plots: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Also run the steam-valve law on the unlimited linear valve, continuously (slow).
    #[arg(long)]
    ideal_valve: bool,
    /// Study the steam-valve cases over valve limits x command range x sampling instead.
    #[arg(long)]
    valve_study: bool,
}

type Result<T, E = Box<dyn Error>> = std::result::Result<T, E>;
type Build<'a> = Box<dyn Fn(&Study, &OperatingPoint) -> Result<Vec<MachineControl>> + 'a>;

/// The solved designs of both loops, from the design files `data/design/`.
pub struct Designs {
    pub excitation: Designed<Excitation>,
    pub steam_valve: Designed<SteamValve>,
}

/// One way of controlling the machines.
pub struct ControllerChoice<'a> {
    /// File-name-safe identifier.
    pub name: &'static str,
    /// Legend label.
    pub label: String,
    /// Drawn dashed in the figures (the open loop, as the paper's reference).
    pub dashed: bool,
    /// Closed loop with a generated controller (`false`: a reference run).
    pub derived: bool,
    pub applies_to: fn(&Case) -> bool,
    /// The valve of this run; `None`: the case file's `[limits]`.
    pub valve: Option<ValveLimits>,
    pub options: SimOptions,
    /// Which figures show this run: `""` the main figure, else the suffix of its own.
    pub figure: &'static str,
    build: Build<'a>,
}

fn is_excitation(c: &Case) -> bool {
    c.control_loop == ControlLoop::Excitation
}

fn is_steam_valve(c: &Case) -> bool {
    c.control_loop == ControlLoop::SteamValve
}

/// Solver settings for the unlimited continuous steam-valve loop: its fastest eigenvalue is
/// near −3e6 s⁻¹, so an explicit method runs at microsecond steps; the stiffness test would
/// (rightly) stop it, and a row per step would make a trace of millions of rows.
pub fn stiff_options() -> SimOptions {
    SimOptions {
        stiffness_check_interval: None,
        max_steps_per_segment: 20_000_000,
        record_interval: 1e-4,
        ..SimOptions::default()
    }
}

/// Every controller choice; the closed loops first so they are drawn on top of the legend.
fn controller_choices(designs: &Designs, ideal_valve: bool) -> Vec<ControllerChoice<'_>> {
    let steam_valve = |evaluation: Evaluation| -> Build<'_> {
        Box::new(move |study, op| {
            Ok(steam_valve_controls(
                &designs.steam_valve,
                &study.plant,
                op,
                evaluation,
                ParameterCheck::Exact,
            )?)
        })
    };
    let mut choices = vec![
        ControllerChoice {
            name: "derived",
            label: "derived law (49) via (62)".into(),
            dashed: false,
            derived: true,
            applies_to: is_excitation,
            valve: None,
            options: SimOptions::default(),
            figure: "",
            build: Box::new(|study, op| {
                Ok(excitation_controls(
                    &designs.excitation,
                    &study.plant,
                    op,
                    EXCITATION_EVALUATION,
                    ParameterCheck::Exact,
                )?)
            }),
        },
        ControllerChoice {
            name: "derived",
            label: format!(
                "derived law (84), {}",
                study::sampling_label(STEAM_VALVE_EVALUATION)
            ),
            dashed: false,
            derived: true,
            applies_to: is_steam_valve,
            valve: None,
            options: SimOptions::default(),
            figure: "",
            build: steam_valve(STEAM_VALVE_EVALUATION),
        },
        ControllerChoice {
            name: "printed94",
            label: "printed law (94) via (62)".into(),
            dashed: false,
            derived: false,
            applies_to: |c| {
                is_excitation(c) && c.machines.len() == paper::printed_excitation_gains_94().len()
            },
            valve: None,
            options: SimOptions::default(),
            figure: "",
            build: Box::new(printed_94),
        },
        ControllerChoice {
            name: "droop",
            label: "governor droop only (P_c = P_c0)".into(),
            dashed: false,
            derived: false,
            applies_to: is_steam_valve,
            valve: None,
            options: SimOptions::default(),
            figure: "",
            build: Box::new(|_, op| {
                Ok(op
                    .machines
                    .iter()
                    .map(|m| {
                        MachineControl::steam_valve(Box::new(ConstantCommand(m.p_c0)), Evaluation::Continuous)
                    })
                    .collect())
            }),
        },
    ];
    if ideal_valve {
        choices.push(ControllerChoice {
            name: "derived_ideal",
            label: "derived law (84), unlimited valve, continuous (paper's idealization)".into(),
            dashed: false,
            derived: true,
            applies_to: is_steam_valve,
            valve: Some(ValveLimits::unlimited()),
            options: stiff_options(),
            figure: "_ideal",
            build: steam_valve(Evaluation::Continuous),
        });
    }
    choices.push(ControllerChoice {
        name: "open_loop",
        label: "open loop".into(),
        dashed: true,
        derived: false,
        applies_to: |_| true,
        valve: None,
        options: SimOptions::default(),
        figure: "*",
        build: Box::new(|study, _| {
            Ok(study
                .plant
                .machines()
                .iter()
                .map(|_| MachineControl::open_loop())
                .collect())
        }),
    });
    choices
}

/// (94) as a plain linear law `v_f = g·[δ − δ0, ω, P_e − P_m0]`, turned into `E_f` by (62).
fn printed_94(study: &Study, op: &OperatingPoint) -> Result<Vec<MachineControl>> {
    let gains = paper::printed_excitation_gains_94();
    if study.plant.n_machines() != gains.len() {
        return Err(format!("(94) is printed for {} machines", gains.len()).into());
    }
    Ok(study
        .plant
        .machines()
        .iter()
        .zip(&op.machines)
        .zip(gains)
        .map(|((m, m0), g)| {
            let law = linear_excitation_law(*g);
            MachineControl::excitation(
                Box::new(ExcitationAdapter::new(law, m, m0)),
                Evaluation::Continuous,
            )
        })
        .collect())
}

/// One simulated run.
pub struct Run {
    pub reading: LineReading,
    pub choice: usize,
    pub op: OperatingPoint,
    /// Each machine's valve limits in this run.
    pub valves: Vec<ValveLimits>,
    /// How the controllers were evaluated (`None`: held inputs only).
    pub evaluation: Option<Evaluation>,
    pub result: SimResult,
    pub metrics: RunMetrics,
    pub seconds: f64,
}

/// A study with this run's valve limits (if any), initialized.
fn prepared(base: &Study, valve: Option<ValveLimits>) -> Result<(Study, OperatingPoint)> {
    let mut study = base.clone();
    if let Some(limits) = valve {
        study.plant = study.plant.with_machine_data(|m| m.valve_limits = limits)?;
    }
    let op = study.plant.initialize(&study.setpoints)?;
    Ok((study, op))
}

fn main() -> std::process::ExitCode {
    match run(&Args::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(args: &Args) -> Result<()> {
    let designs = Designs {
        excitation: match &args.excitation_design {
            Some(path) => DesignFile::load(path)?.interconnect::<Excitation>()?,
            None => paper_excitation_design()?,
        },
        steam_valve: match &args.steam_valve_design {
            Some(path) => DesignFile::load(path)?.interconnect::<SteamValve>()?,
            None => paper_steam_valve_design()?,
        },
    };
    if args.valve_study {
        return study::run(&args.cases, args.json, &designs);
    }
    std::fs::create_dir_all(&args.out)?;
    let choices = controller_choices(&designs, args.ideal_valve);
    let numbers: Vec<usize> = match (args.cases.is_empty(), args.case_files.is_empty()) {
        (true, true) => (1..=5).collect(),
        _ => args.cases.clone(),
    };
    let mut cases = numbers
        .into_iter()
        .map(paper_case)
        .collect::<Result<Vec<_>, _>>()?;
    for path in &args.case_files {
        cases.push(Case::load(path)?);
    }
    let started = Instant::now();
    let mut cases_run = Vec::new();
    for case in cases {
        let mut runs = Vec::new();
        for &reading in &case.readings {
            let base = case.study(reading)?;
            for (c, choice) in choices
                .iter()
                .enumerate()
                .filter(|(_, ch)| (ch.applies_to)(&case))
            {
                let (study, op) = prepared(&base, choice.valve)?;
                let controls = (choice.build)(&study, &op)?;
                let evaluation = controls.first().and_then(|c| {
                    let (field, turbine) = c.evaluations();
                    field.or(turbine)
                });
                let valves = study.plant.machines().iter().map(|m| m.valve_limits).collect();
                let t0 = Instant::now();
                let result = simulate(&study.plant, &op, &controls, &study.scenario, &choice.options)?;
                let seconds = t0.elapsed().as_secs_f64();
                let metrics = run_metrics(&result, &op, &MetricsOptions::default());
                let csv = args
                    .out
                    .join(format!("{}_{}_{}.csv", case.name, reading.name(), choice.name));
                result.trace.write_csv(BufWriter::new(File::create(&csv)?))?;
                runs.push(Run {
                    reading,
                    choice: c,
                    op,
                    valves,
                    evaluation,
                    result,
                    metrics,
                    seconds,
                });
            }
            if !args.no_plots {
                figures(&args.out, &case, reading, &runs, &choices)?;
            }
        }
        cases_run.push((case, runs));
    }
    let total = started.elapsed().as_secs_f64();
    if args.json {
        let json = report::json(&cases_run, &choices, total);
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        report::table(&cases_run, &choices, total);
    }
    Ok(())
}

/// One figure per figure group of the runs of `reading`; the open loop (`"*"`) is in all.
fn figures(
    out: &Path,
    case: &Case,
    reading: LineReading,
    runs: &[Run],
    choices: &[ControllerChoice<'_>],
) -> Result<()> {
    let mut groups: Vec<&str> = runs
        .iter()
        .filter(|r| r.reading == reading)
        .map(|r| choices[r.choice].figure)
        .filter(|g| *g != "*")
        .collect();
    groups.sort_unstable();
    groups.dedup();
    for group in groups {
        let fig_runs = runs
            .iter()
            .filter(|r| r.reading == reading)
            .filter(|r| [group, "*"].contains(&choices[r.choice].figure))
            .map(|r| FigureRun {
                label: &choices[r.choice].label,
                trace: &r.result.trace,
                dashed: choices[r.choice].dashed,
            })
            .collect();
        let control = match case.control_loop {
            ControlLoop::Excitation => ControlSignal::FieldVoltage,
            ControlLoop::SteamValve => ControlSignal::ValvePosition,
        };
        let fig = Figure {
            title: format!("{} — line 1-2 {}", case.title, reading.name()),
            horizon: case.horizon,
            control,
            runs: fig_runs,
        };
        write_figure(
            &fig,
            &out.join(format!("{}_{}{group}", case.name, reading.name())),
        )?;
    }
    Ok(())
}
