//! `pgdsl design <file.toml> [--json]`.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use pgdsl_suite::report::DesignReport;
use systems::design_file::DesignFile;

use super::CliError;

#[derive(Debug, Args)]
pub struct DesignArgs {
    /// The design file (TOML), e.g. data/design/paper_excitation.toml.
    file: PathBuf,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &DesignArgs, out: &mut impl Write) -> Result<(), CliError> {
    let file = DesignFile::load(&args.file)?;
    let report = DesignReport::new(&file)?;
    if args.json {
        serde_json::to_writer_pretty(&mut *out, &report)?;
        writeln!(out)?;
    } else {
        write!(out, "{report}")?;
    }
    Ok(())
}
