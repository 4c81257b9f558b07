//! The paper's Section 5: cases 1–5, both readings of the faulted line, open loop and — for
//! the excitation cases — the printed law (94) through the inverse transform (62). Writes a
//! four-panel figure (PNG, SVG) per case and reading and a CSV per run into the output
//! directory, and prints a summary table (or, with `--json`, one JSON object).
//!
//! ```text
//! cargo run --release --example paper_cases -- [--out DIR] [--case K]... [--no-plots] [--json]
//! ```
//!
//! A run is case × reading × controller choice. To add a controller, push one
//! [`ControllerChoice`] in [`controller_choices`]: a name, a legend label, the cases it
//! applies to, optional edits of the machine data (e.g. valve limits), and a function
//! building one `MachineControl` per machine from the study and its operating point.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Parser;
use pgdsl_suite::plot::{ControlSignal, Figure, FigureRun, write_figure};
use serde_json::{Value, json};
use systems::cases::{Case, ControlLoop, LineReading, Study, paper, paper_case};
use systems::plant::{
    ConstantCommand, Evaluation, ExcitationAdapter, MachineControl, MachineData, MetricsOptions,
    OperatingPoint, RunMetrics, SimOptions, SimResult, linear_excitation_law, run_metrics, simulate,
};

#[derive(Parser)]
#[command(about = "Simulate the paper's cases 1-5 (Section 5)")]
struct Args {
    /// Output directory for figures and CSV files.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Only these cases (1-5); repeatable. Default: all.
    #[arg(long = "case")]
    cases: Vec<usize>,
    /// Skip the figures (CSV and summary only).
    #[arg(long)]
    no_plots: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
}

type Build = fn(&Study, &OperatingPoint) -> Result<Vec<MachineControl>, String>;

/// One way of controlling the machines.
struct ControllerChoice {
    /// File-name-safe identifier.
    name: &'static str,
    /// Legend label.
    label: &'static str,
    /// Drawn dashed in the figures (the open loop, as the paper's reference).
    dashed: bool,
    applies_to: fn(&Case) -> bool,
    /// Changes to the machine data for this run (other valve or field limits), if any.
    edit: Option<fn(&mut MachineData)>,
    build: Build,
}

/// Every controller choice; the closed loops first so they are drawn on top of the legend.
fn controller_choices() -> Vec<ControllerChoice> {
    vec![
        ControllerChoice {
            name: "printed94",
            label: "printed law (94) via (62)",
            dashed: false,
            applies_to: |c| c.control_loop == ControlLoop::Excitation,
            edit: None,
            build: printed_94,
        },
        ControllerChoice {
            name: "droop",
            label: "governor droop only (P_c = P_c0)",
            dashed: false,
            applies_to: |c| c.control_loop == ControlLoop::SteamValve,
            edit: None,
            build: |_, op| {
                Ok(op
                    .machines
                    .iter()
                    .map(|m| {
                        MachineControl::steam_valve(Box::new(ConstantCommand(m.p_c0)), Evaluation::Continuous)
                    })
                    .collect())
            },
        },
        ControllerChoice {
            name: "open_loop",
            label: "open loop",
            dashed: true,
            applies_to: |_| true,
            edit: None,
            build: |study, _| {
                Ok(study
                    .plant
                    .machines()
                    .iter()
                    .map(|_| MachineControl::open_loop())
                    .collect())
            },
        },
    ]
}

/// (94) as a plain linear law `v_f = g·[δ − δ0, ω, P_e − P_m0]`, turned into `E_f` by (62).
fn printed_94(study: &Study, op: &OperatingPoint) -> Result<Vec<MachineControl>, String> {
    let gains = paper::PRINTED_EXCITATION_GAINS_94;
    if study.plant.n_machines() != gains.len() {
        return Err(format!("(94) is printed for {} machines", gains.len()));
    }
    Ok(study
        .plant
        .machines()
        .iter()
        .zip(&op.machines)
        .zip(gains)
        .map(|((m, m0), g)| {
            let law = linear_excitation_law(g);
            MachineControl::excitation(
                Box::new(ExcitationAdapter::new(law, m, m0)),
                Evaluation::Continuous,
            )
        })
        .collect())
}

struct Run {
    reading: LineReading,
    choice: usize,
    result: SimResult,
    metrics: RunMetrics,
    seconds: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    std::fs::create_dir_all(&args.out)?;
    let choices = controller_choices();
    let cases: Vec<usize> = if args.cases.is_empty() {
        (1..=5).collect()
    } else {
        args.cases.clone()
    };
    let started = Instant::now();
    let mut report = Vec::new();
    for k in cases {
        let case = paper_case(k)?;
        let mut runs = Vec::new();
        let mut op_json = Value::Null;
        for &reading in &case.readings {
            let base = case.study(reading)?;
            for (c, choice) in choices
                .iter()
                .enumerate()
                .filter(|(_, ch)| (ch.applies_to)(&case))
            {
                let mut study = base.clone();
                if let Some(edit) = choice.edit {
                    study.plant = study.plant.with_machine_data(edit)?;
                }
                let op = study.plant.initialize(&study.setpoints)?;
                if op_json.is_null() {
                    op_json = operating_point_json(&case, &op);
                }
                let controls = (choice.build)(&study, &op)?;
                let t0 = Instant::now();
                let result = simulate(
                    &study.plant,
                    &op,
                    &controls,
                    &study.scenario,
                    &SimOptions::default(),
                )?;
                let seconds = t0.elapsed().as_secs_f64();
                let metrics = run_metrics(&result, &op, &MetricsOptions::default());
                let csv = args
                    .out
                    .join(format!("{}_{}_{}.csv", case.name, reading.name(), choice.name));
                result.trace.write_csv(BufWriter::new(File::create(&csv)?))?;
                runs.push(Run {
                    reading,
                    choice: c,
                    result,
                    metrics,
                    seconds,
                });
            }
            if !args.no_plots {
                figure(&args.out, &case, reading, &runs, &choices)?;
            }
        }
        report.push((case, op_json, runs));
    }
    let total = started.elapsed().as_secs_f64();
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report_json(&report, &choices, total))?
        );
    } else {
        print_table(&report, &choices, total);
    }
    Ok(())
}

fn figure(
    out: &Path,
    case: &Case,
    reading: LineReading,
    runs: &[Run],
    choices: &[ControllerChoice],
) -> Result<(), Box<dyn std::error::Error>> {
    let fig_runs = runs
        .iter()
        .filter(|r| r.reading == reading)
        .map(|r| FigureRun {
            label: choices[r.choice].label,
            trace: &r.result.trace,
            dashed: choices[r.choice].dashed,
        })
        .collect();
    let control = match case.control_loop {
        ControlLoop::Excitation => ControlSignal::FieldVoltage,
        ControlLoop::SteamValve => ControlSignal::ValveCommand,
    };
    let fig = Figure {
        title: format!("{} — line 1-2 {}", case.title, reading.name()),
        horizon: case.horizon,
        control,
        runs: fig_runs,
    };
    write_figure(&fig, &out.join(format!("{}_{}", case.name, reading.name())))?;
    Ok(())
}

fn operating_point_json(case: &Case, op: &OperatingPoint) -> Value {
    Value::Array(
        op.machines
            .iter()
            .zip(&case.printed_delta0_deg)
            .map(|(m, printed)| {
                json!({
                    "delta0_deg": m.delta0.to_degrees(),
                    "delta0_printed_deg": printed,
                    "eq_prime0": m.e_q_prime0,
                    "ef0": m.e_f0,
                    "p_m0": m.p_m0,
                    "v_t0": m.v_t0,
                })
            })
            .collect(),
    )
}

fn report_json(report: &[(Case, Value, Vec<Run>)], choices: &[ControllerChoice], total: f64) -> Value {
    let cases: Vec<Value> = report
        .iter()
        .map(|(case, op, runs)| {
            json!({
                "case": case.name,
                "title": case.title,
                "control_loop": case.control_loop,
                "machines": op,
                "runs": runs.iter().map(|r| json!({
                    "reading": r.reading,
                    "controller": choices[r.choice].name,
                    "stable": r.metrics.stable,
                    "metrics": r.metrics,
                    "wall_time_s": r.seconds,
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({ "cases": cases, "wall_time_s": total })
}

fn print_table(report: &[(Case, Value, Vec<Run>)], choices: &[ControllerChoice], total: f64) {
    println!(
        "{:<6} {:<7} {:<10} {:<26} {:<15} {:>17} {:>13} {:>8} {:>15} {:>10} {:>8}",
        "case",
        "reading",
        "controller",
        "delta0 deg (printed)",
        "verdict",
        "max|dd| deg",
        "max|w| rad/s",
        "settle s",
        "final dd deg",
        "Ef lim s",
        "wall ms"
    );
    for (case, op, runs) in report {
        let d0: Vec<String> = op
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|m| {
                        format!(
                            "{:.2}({})",
                            m["delta0_deg"].as_f64().unwrap_or(f64::NAN),
                            m["delta0_printed_deg"]
                                .as_f64()
                                .map_or("-".into(), |p| format!("{p}"))
                        )
                    })
                    .collect()
            })
            .unwrap_or_default();
        for r in runs {
            let m = &r.metrics;
            let verdict = match &m.lost_synchronism {
                Some(l) => format!("lost g{} {:.3}s", l.machine + 1, l.t),
                None if m.settled => "stable, settled".into(),
                None => "stable".into(),
            };
            let pair = |f: fn(&systems::plant::MachineMetrics) -> f64, p: usize| {
                m.machines
                    .iter()
                    .map(|x| format!("{:.*}", p, f(x)))
                    .collect::<Vec<_>>()
                    .join("/")
            };
            println!(
                "{:<6} {:<7} {:<10} {:<26} {:<15} {:>17} {:>13} {:>8} {:>15} {:>10} {:>8.1}",
                case.name,
                r.reading.name(),
                choices[r.choice].name,
                d0.join(" "),
                verdict,
                pair(|x| x.max_abs_delta_dev_deg, 1),
                pair(|x| x.max_abs_omega, 2),
                m.settling_time.map_or("-".into(), |s| format!("{s:.2}")),
                pair(|x| x.final_delta_offset_deg, 2),
                pair(|x| x.time_on_field_limit, 2),
                r.seconds * 1e3,
            );
        }
    }
    println!("total wall time {:.2} s", total);
}
