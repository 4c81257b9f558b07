//! The subcommands of `pgdsl` and what they share: the error type, controller selection,
//! legend labels, output files.

pub mod cct;
pub mod design;
pub mod merge;
pub mod modes;
pub mod powerflow;
mod progress;
pub mod screen;
pub mod simulate;
pub mod sweep;

use std::io;
use std::path::{Path, PathBuf};

use pgdsl_suite::plot::PlotError;
use pgdsl_suite::scenario::ScenarioError;
pub use pgdsl_suite::scenario::write_file;
use systems::analysis::AnalysisError;
use systems::analysis::screen::{MergeError, ScreenError};
use systems::cases::{Case, CaseError};
use systems::design_file::DesignFileError;

/// Everything a subcommand can fail with.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    DesignFile(#[from] DesignFileError),
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Grid(#[from] grid::GridError),
    #[error("{} (a .dyr found beside the network; --raw-only skips it): {source}", path.display())]
    Beside {
        path: PathBuf,
        source: Box<grid::GridError>,
    },
    #[error(transparent)]
    NetworkDesign(#[from] systems::network_design::NetworkDesignError),
    #[error(transparent)]
    Screen(#[from] ScreenError),
    #[error(transparent)]
    Merge(#[from] MergeError),
    #[error("{}: cannot read: {source}", path.display())]
    Read { path: PathBuf, source: io::Error },
    #[error("{}: not a shard file of `pgdsl screen --shard`: {source}", path.display())]
    ShardFile {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error("cannot encode the report as JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// Writing to standard output.
    #[error("cannot write the output: {0}")]
    Output(#[from] io::Error),
    #[error("{}: cannot write: {source}", path.display())]
    File { path: PathBuf, source: io::Error },
    #[error("{0}")]
    Usage(String),
}

/// `case` with the `--controller` names as its controllers if any are given (checked as the
/// scenario's own `[controller] run`), else as loaded.
pub fn selected(case: Case, names: &[String]) -> Result<Case, CliError> {
    if names.is_empty() {
        return Ok(case);
    }
    Ok(case.with_controllers(names, |k| format!("--controller {}", names[k]))?)
}

pub use pgdsl_suite::run_report::label;

/// Creates the output directory.
pub fn output_dir(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|source| CliError::File {
        path: dir.to_path_buf(),
        source,
    })
}

/// What the import of a case's network warned of (none for a case written out).
pub fn case_warnings(case: &Case) -> &[String] {
    case.imported.as_ref().map_or(&[], |i| &i.warnings)
}

/// The warnings of a report, one `warning: …` line each, before the report itself: what a
/// reader did with the files (an island left out, records not used) belongs with every
/// result drawn from them.
pub fn write_warnings(out: &mut impl io::Write, warnings: &[String]) -> io::Result<()> {
    for w in warnings {
        writeln!(out, "warning: {w}")?;
    }
    Ok(())
}

/// `a/b` over the machines.
pub fn per_machine(values: impl IntoIterator<Item = f64>, digits: usize) -> String {
    values
        .into_iter()
        .map(|v| format!("{v:.digits$}"))
        .collect::<Vec<_>>()
        .join("/")
}
