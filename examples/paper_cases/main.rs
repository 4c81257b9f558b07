//! The paper's Section 5: cases 1–5, both readings of the faulted line, each in closed loop
//! with the generated controllers and in open loop — beside them, for the excitation cases,
//! the printed law (94) through the inverse transform (62), and for the steam-valve cases the
//! governor droop alone (the case files' `[controller] run`). Writes a four-panel figure (PNG,
//! SVG) per case and reading and a CSV per run into the output directory, and prints a
//! summary table (or, with `--json`, one JSON object). `docs/cases.md` describes every output.
//!
//! ```text
//! cargo run --release --example paper_cases -- [--out DIR] [--case K]... [--case-file PATH]...
//!     [--excitation-design PATH] [--steam-valve-design PATH] [--no-plots] [--json] [--ideal-valve]
//! cargo run --release --example paper_cases -- --valve-study [--case K]... [--json]
//! ```
//!
//! A thin client of `systems::analysis` (through `pgdsl_suite::scenario`, as `pgdsl simulate`
//! is): every run here is a scenario file's run.
//!
//! - `--case-file` runs any case file (e.g. one with a machine or a line added); the
//!   controllers come from its design file unless `--*-design` names others (a design file
//!   must describe the case's machines, in order).
//! - `--ideal-valve` adds, for cases 4–5, the controller `derived_ideal`: the paper's
//!   idealization, the steam-valve law on the linear valve (5) with no limit at all, evaluated
//!   continuously. Its fastest mode is near −3e6 s⁻¹, so it is integrated at microsecond steps
//!   (10–15 s per run); its figures are `<case>_<reading>_ideal.{png,svg}`.
//! - `--valve-study` runs `systems::analysis::valve_study` on the steam-valve cases instead (no
//!   figures) and prints one row per combination of valve, command range and sampling.

mod report;
mod study;

use std::error::Error;
use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;
use pgdsl_suite::scenario::{Outputs, run_scenario};
use systems::cases::{Case, ControlLoop, ControllerKind, paper_case};
use systems::design_file::DesignFile;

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
    /// Design file of the excitation cases (default: each case file's own).
    #[arg(long)]
    excitation_design: Option<PathBuf>,
    /// Design file of the steam-valve cases (default: each case file's own).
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

fn main() -> std::process::ExitCode {
    match run(&Args::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// The cases to run, with the design files and controllers the flags ask for.
fn cases(args: &Args) -> Result<Vec<Case>> {
    let default = if args.valve_study {
        vec![4, 5]
    } else {
        (1..=5).collect()
    };
    let numbers = match (args.cases.is_empty(), args.case_files.is_empty()) {
        (true, true) => default,
        _ => args.cases.clone(),
    };
    let mut cases = numbers
        .into_iter()
        .map(paper_case)
        .collect::<Result<Vec<_>, _>>()?;
    for path in &args.case_files {
        cases.push(Case::load(path)?);
    }
    cases
        .into_iter()
        .map(|mut case| {
            let design = match case.control_loop {
                ControlLoop::Excitation => &args.excitation_design,
                ControlLoop::SteamValve => &args.steam_valve_design,
                // A case file's own design (the paper has no such loop).
                ControlLoop::SteamValveAccel => &None,
            };
            if let Some(path) = design {
                case = case.with_design(DesignFile::load(path)?)?;
            }
            if args.ideal_valve && case.control_loop == ControlLoop::SteamValve {
                // Drawn in a figure of its own, before the open loop of the main figure.
                let mut names: Vec<String> = case.controller.run.iter().map(|k| k.name().into()).collect();
                let at = names.iter().position(|n| n == "open_loop").unwrap_or(names.len());
                names.insert(at, ControllerKind::DerivedIdeal.name().into());
                case = case.with_controllers(&names, |k| format!("controller.run[{k}]"))?;
            }
            Ok(case)
        })
        .collect()
}

fn run(args: &Args) -> Result<()> {
    let cases = cases(args)?;
    if args.valve_study {
        return study::print(&cases, args.json);
    }
    std::fs::create_dir_all(&args.out)?;
    let outputs = Outputs {
        figures: !args.no_plots,
        certificate: false,
    };
    let started = Instant::now();
    let mut done = Vec::new();
    for case in cases {
        let runs = run_scenario(&case, &args.out, outputs)?.runs;
        done.push((case, runs));
    }
    let total = started.elapsed().as_secs_f64();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report::json(&done, total))?);
    } else {
        report::table(&done, total);
    }
    Ok(())
}
