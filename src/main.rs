//! `pgdsl`: the command-line tool of the suite.
//!
//! - `pgdsl design <file.toml> [--json]` designs the controllers a design file declares and
//!   reports P_i, φ_i', μ and the gains (see `pgdsl_suite::report`); `pgdsl design --network
//!   <file> --dynamics <dyr> [--write FILE]` designs every machine of a network, its
//!   interconnection bounds computed from the network (`docs/networks.md`);
//! - `pgdsl simulate <scenario.toml> [--out DIR] [--json] [--certificate]` runs a scenario
//!   file's controllers on each reading of its faulted line: a CSV per run and a figure in the
//!   layout of the paper's Figs 2–6 per reading, and (`--certificate`) the design's
//!   dissipation certificate along the derived law's runs;
//! - `pgdsl cct <scenario.toml> [--tol S] [--json]` the critical clearing time of the
//!   scenario's fault for each reading and controller;
//! - `pgdsl sweep <sweep.toml> [--threads N] [--out DIR] [--json]` a grid over two parameters
//!   of the stability verdict or the CCT: CSV and a heat map per reading;
//! - `pgdsl screen <scenario.toml> [--shard K/N] [--json]` the CCT of a fault at each end of
//!   every circuit, cleared by tripping it: table, CSV, bar chart (`docs/screening.md`), and
//!   `pgdsl merge <shard.json>...` the shards of a sharded screening joined into one run's outputs;
//! - `pgdsl modes <scenario.toml> [--json]` the small-signal modes of each controller's closed
//!   loop at the scenario's steady state, with the states that take part in each.
//!
//! `docs/analysis.md` describes the files and every output.

mod cli;

use std::io::{self, Write};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use cli::CliError;

/// Robust decentralized backstepping control of power systems (Guo, Hill & Wang,
/// Automatica 36 (2000)).
#[derive(Debug, Parser)]
#[command(name = "pgdsl", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Design the controllers of a design file, or of every machine of a network (`--network`),
    /// and report P_i, φ_i', μ and the gains.
    Design(cli::design::DesignArgs),
    /// Simulate a scenario file: CSV traces and a figure (Figs 2–6 layout) per reading.
    Simulate(cli::simulate::SimulateArgs),
    /// Critical clearing time of a scenario's fault, per reading and controller.
    Cct(cli::cct::CctArgs),
    /// Sweep two parameters of a scenario: stability or CCT, CSV and heat maps.
    Sweep(cli::sweep::SweepArgs),
    /// Contingency screening: the CCT of a fault at each end of every circuit, tripping it.
    Screen(cli::screen::ScreenArgs),
    /// Join the shard files of `pgdsl screen --shard K/N` into the outputs of one run.
    Merge(cli::merge::MergeArgs),
    /// AC power flow of a MATPOWER `.m` or PSS/E `.raw` network.
    Powerflow(cli::powerflow::PowerflowArgs),
    /// Small-signal modes of each controller's closed loop at the scenario's steady state.
    Modes(cli::modes::ModesArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // An interrupt or a termination leaves no half-written outputs: the staging directories
    // of the runs under way are removed, then the process ends as an interrupted one.
    let _ = ctrlc::set_handler(|| {
        for dir in pgdsl_suite::output::remove_live_staging() {
            eprintln!("pgdsl: interrupted: removed {}", dir.display());
        }
        std::process::exit(130);
    });
    let mut out = io::stdout().lock();
    match run(cli.command, &mut out) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader went away (`pgdsl design … | head`): nothing left to report.
        Err(CliError::Output(e)) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pgdsl: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(command: Command, out: &mut impl Write) -> Result<(), CliError> {
    match command {
        Command::Design(args) => cli::design::run(&args, out),
        Command::Simulate(args) => cli::simulate::run(&args, out),
        Command::Cct(args) => cli::cct::run(&args, out),
        Command::Sweep(args) => cli::sweep::run(&args, out),
        Command::Screen(args) => cli::screen::run(&args, out),
        Command::Merge(args) => cli::merge::run(&args, out),
        Command::Powerflow(args) => cli::powerflow::run(&args, out),
        Command::Modes(args) => cli::modes::run(&args, out),
    }?;
    out.flush()?;
    Ok(())
}
