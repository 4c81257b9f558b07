//! `pgdsl`: the command-line tool of the suite.
//!
//! `pgdsl design <file.toml> [--json]` designs the controllers a design file declares and
//! reports P_i, φ_i', μ and the gains (see `pgdsl_suite::report`).

use std::io::{self, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use pgdsl_suite::report::DesignReport;
use systems::design_file::{DesignFile, DesignFileError};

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
    /// Design the controllers of a design file and report P_i, φ_i', μ and the gains.
    Design(DesignArgs),
}

#[derive(Debug, Args)]
struct DesignArgs {
    /// The design file (TOML), e.g. data/design/paper_excitation.toml.
    file: PathBuf,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    json: bool,
}

/// Everything a subcommand can fail with.
#[derive(Debug, thiserror::Error)]
enum CliError {
    #[error(transparent)]
    DesignFile(#[from] DesignFileError),
    #[error("cannot encode the report as JSON: {0}")]
    Json(#[from] serde_json::Error),
    #[error("cannot write the output: {0}")]
    Output(#[from] io::Error),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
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
        Command::Design(args) => design(&args, out),
    }
}

fn design(args: &DesignArgs, out: &mut impl Write) -> Result<(), CliError> {
    let file = DesignFile::load(&args.file)?;
    let report = DesignReport::new(&file)?;
    if args.json {
        serde_json::to_writer_pretty(&mut *out, &report)?;
        writeln!(out)?;
    } else {
        write!(out, "{report}")?;
    }
    out.flush()?;
    Ok(())
}
