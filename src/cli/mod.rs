//! The subcommands of `pgdsl` and what they share: the error type, controller selection,
//! legend labels, output files.

pub mod cct;
pub mod design;
pub mod powerflow;
pub mod simulate;
pub mod sweep;

use std::fs::File;
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};

use pgdsl_suite::plot::PlotError;
use systems::analysis::AnalysisError;
use systems::cases::{Case, CaseError, ControlLoop, ControllerKind};
use systems::design_file::DesignFileError;
use systems::plant::Evaluation;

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
    Grid(#[from] grid::GridError),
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

/// The controllers to run: `--controller` names if any, else the scenario's `[controller] run`.
pub fn controller_kinds(case: &Case, names: &[String]) -> Result<Vec<ControllerKind>, CliError> {
    if names.is_empty() {
        return Ok(case.controller.run.clone());
    }
    let mut kinds = Vec::new();
    for name in names {
        let kind = ControllerKind::from_name(name).ok_or_else(|| {
            let all: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.name()).collect();
            CliError::Usage(format!(
                "--controller {name}: unknown controller (expected one of {})",
                all.join(", ")
            ))
        })?;
        if let Some(problem) = kind.unsupported(case.control_loop, case.machines.len()) {
            return Err(CliError::Usage(format!(
                "--controller {name}: {problem} ({})",
                case.source.display()
            )));
        }
        if !kinds.contains(&kind) {
            kinds.push(kind);
        }
    }
    Ok(kinds)
}

/// `continuous` or `1000 Hz ZOH`.
pub fn evaluation_label(e: Evaluation) -> String {
    match e {
        Evaluation::Continuous => "continuous".into(),
        Evaluation::Sampled { period } => format!("{:.0} Hz ZOH", 1.0 / period),
    }
}

/// The legend label of a controller on a case.
pub fn label(case: &Case, kind: ControllerKind) -> String {
    let eval = evaluation_label(case.controller.evaluation);
    match (kind, case.control_loop) {
        (ControllerKind::Derived, ControlLoop::Excitation) => format!("derived law (49) via (62), {eval}"),
        (ControllerKind::Derived, ControlLoop::SteamValve) => format!("derived law (84), {eval}"),
        (ControllerKind::Printed94, _) => format!("printed law (94) via (62), {eval}"),
        (ControllerKind::Droop, _) => "governor droop only (P_c = P_c0)".into(),
        (ControllerKind::OpenLoop, _) => "open loop".into(),
    }
}

/// Creates the output directory.
pub fn output_dir(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|source| CliError::File {
        path: dir.to_path_buf(),
        source,
    })
}

/// Writes a file through `write`, naming it in any error.
pub fn write_file(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> Result<PathBuf, CliError> {
    let file_error = |source| CliError::File {
        path: path.to_path_buf(),
        source,
    };
    let mut w = BufWriter::new(File::create(path).map_err(file_error)?);
    write(&mut w).map_err(file_error)?;
    w.into_inner().map_err(|e| file_error(e.into_error()))?;
    Ok(path.to_path_buf())
}

/// `a/b` over the machines.
pub fn per_machine(values: impl IntoIterator<Item = f64>, digits: usize) -> String {
    values
        .into_iter()
        .map(|v| format!("{v:.digits$}"))
        .collect::<Vec<_>>()
        .join("/")
}
