//! A scenario's runs with their files: every controller of the scenario on every reading of its
//! faulted line through `systems::analysis`, a CSV trace per run
//! (`<name>_<reading>_<controller>.csv`; on an imported network its columns are named by the
//! machines, `delta_deg_30_1`, …) and a figure per reading in the layout of the paper's
//! Figs 2–6 (`<name>_<reading>.png`, `.svg`; the idealized valve law in a figure of its own,
//! `<name>_<reading>_ideal.*`), the open loop dashed in every figure. `pgdsl simulate` and the
//! paper's cases (`examples/paper_cases`) are this one function with their own reports.
//! The files are written all or nothing (`crate::output`): a failure in a later reading or
//! controller leaves the output directory as it was.

use std::fs::File;
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};

use systems::analysis::{
    AnalysisError, CertificateSummary, Prepared, Run, certify, design, prepare, simulate_case, verdict_check,
};
use systems::cases::{Case, ControllerKind, FaultPlace, LineReading};
use systems::design_file::DesignedLoop;
use systems::plant::OperatingPoint;

use crate::output::{OutputError, Staged};
use crate::plot::{ControlSignal, Figure, FigureRun, PlotError, write_figure};

/// What [`run_scenario`] writes besides the CSV traces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Outputs {
    /// A figure per reading (and one more for the idealized valve law).
    pub figures: bool,
    /// The design's dissipation certificate along every run of a derived law.
    pub certificate: bool,
}

/// One run with its operating point, its CSV and (if asked) its certificate.
#[derive(Debug)]
pub struct RunOutput {
    pub run: Run,
    pub op: OperatingPoint,
    pub csv: PathBuf,
    pub certificate: Option<CertificateSummary>,
    /// The verdict flips at tolerances a hundred times tighter ([`verdict_check`]).
    pub accuracy_warning: Option<String>,
}

/// One run with its operating point and (if asked) its certificate: [`RunOutput`] before its
/// CSV is written.
#[derive(Debug)]
pub struct SimulatedRun {
    pub run: Run,
    pub op: OperatingPoint,
    pub certificate: Option<CertificateSummary>,
    pub accuracy_warning: Option<String>,
}

/// Every run of a scenario, in the order reading × `controller.run`, and the figures written.
#[derive(Debug)]
pub struct ScenarioOutput {
    pub design: Option<DesignedLoop>,
    pub runs: Vec<RunOutput>,
    pub figures: Vec<PathBuf>,
}

/// Why a scenario's runs or files could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("{}: cannot write: {source}", path.display())]
    File { path: PathBuf, source: io::Error },
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Runs `case` and writes its files into `out` (which must exist): all of them, or on an
/// error none (`crate::output`).
pub fn run_scenario(case: &Case, out: &Path, outputs: Outputs) -> Result<ScenarioOutput, ScenarioError> {
    let mut staged = Staged::new(out)?;
    let design = design(case, &case.controller.run)?;
    let mut runs: Vec<RunOutput> = Vec::new();
    let mut figures = Vec::new();
    for &reading in &case.readings {
        let prepared = prepare(case, reading).map_err(AnalysisError::from)?;
        let first = runs.len();
        for &kind in &case.controller.run {
            runs.push(run_one(
                case,
                &prepared,
                kind,
                design.as_ref(),
                &mut staged,
                outputs,
            )?);
        }
        if outputs.figures {
            figures.extend(reading_figures(case, reading, &runs[first..], &mut staged)?);
        }
    }
    staged.commit()?;
    Ok(ScenarioOutput {
        design,
        runs,
        figures,
    })
}

fn run_one(
    case: &Case,
    prepared: &Prepared,
    kind: ControllerKind,
    design: Option<&DesignedLoop>,
    staged: &mut Staged,
    outputs: Outputs,
) -> Result<RunOutput, ScenarioError> {
    let done = simulate_one(case, prepared, kind, design, outputs.certificate)?;
    let name = format!(
        "{}_{}_{}.csv",
        case.name,
        prepared.study.reading.name(),
        kind.name()
    );
    let path = staged.path(&name);
    match &case.imported {
        None => write_file(&path, |w| done.run.result.trace.write_csv(w))?,
        Some(_) => write_file(&path, |w| {
            done.run
                .result
                .trace
                .write_csv_with_names(w, &machine_names(case))
        })?,
    };
    Ok(RunOutput {
        run: done.run,
        op: done.op,
        csv: staged.final_path(&name),
        certificate: done.certificate,
        accuracy_warning: done.accuracy_warning,
    })
}

/// One run of `case` as [`run_scenario`] makes it, without its file: the run, its operating
/// point, the certificate (if asked) and the tolerance check ([`verdict_check`]). The
/// Python bindings' `simulate` is this function.
pub fn simulate_one(
    case: &Case,
    prepared: &Prepared,
    kind: ControllerKind,
    design: Option<&DesignedLoop>,
    certificate: bool,
) -> Result<SimulatedRun, AnalysisError> {
    let run = simulate_case(case, prepared, kind, design, true)?;
    let certificate = if certificate {
        certify(case, prepared, design, &run)?
    } else {
        None
    };
    let accuracy_warning = verdict_check(case, prepared, &run, design)?;
    Ok(SimulatedRun {
        op: prepared.op.clone(),
        run,
        certificate,
        accuracy_warning,
    })
}

/// The names that suffix a trace's columns: on an imported network its machines' names
/// (bus and id, `30_1`: the columns say which is which), else none ([`Trace::write_csv`]
/// numbers them).
///
/// [`Trace::write_csv`]: systems::plant::Trace::write_csv
pub fn machine_names(case: &Case) -> Vec<&str> {
    case.machines.iter().map(|m| m.name.as_str()).collect()
}

/// The column suffixes of a trace of `case`, as its CSV names them.
pub fn column_suffixes(case: &Case, trace: &systems::plant::Trace) -> io::Result<Vec<String>> {
    match &case.imported {
        None => Ok(trace.numbered_suffixes()),
        Some(_) => trace.column_suffixes(&machine_names(case)),
    }
}

/// Where the scenario's fault sits, for figure titles: `line 1-2`, `bus 7`, `no fault`.
pub fn fault_place(case: &Case) -> String {
    match case.fault.as_ref().map(|f| &f.place) {
        Some(FaultPlace::Line { line, .. }) => format!("line {line}"),
        Some(FaultPlace::Bus { bus }) => format!("bus {bus}"),
        None => "no fault".into(),
    }
}

/// The figures of one reading: the main one, and one for the idealized valve law; the open
/// loop (the paper's reference, dashed) is drawn in each.
fn reading_figures(
    case: &Case,
    reading: LineReading,
    runs: &[RunOutput],
    staged: &mut Staged,
) -> Result<Vec<PathBuf>, ScenarioError> {
    let suffix = |kind: ControllerKind| match kind {
        ControllerKind::DerivedIdeal => "_ideal",
        _ => "",
    };
    let mut groups: Vec<&str> = runs.iter().map(|r| suffix(r.run.controller)).collect();
    groups.sort_unstable();
    groups.dedup();
    let labels: Vec<String> = runs
        .iter()
        .map(|r| {
            r.run
                .controller
                .label(case.control_loop, case.controller.evaluation)
        })
        .collect();
    let names: Vec<String> = case.machines.iter().map(|m| m.name.clone()).collect();
    let mut written = Vec::new();
    for group in groups {
        let fig = Figure {
            title: format!("{} — {} {}", case.title, fault_place(case), reading.name()),
            horizon: case.horizon,
            control: match case.control_loop.drives_valve() {
                false => ControlSignal::FieldVoltage,
                true => ControlSignal::ValvePosition,
            },
            runs: runs
                .iter()
                .zip(&labels)
                .filter(|(r, _)| {
                    r.run.controller == ControllerKind::OpenLoop || suffix(r.run.controller) == group
                })
                .map(|(r, label)| FigureRun {
                    label,
                    trace: &r.run.result.trace,
                    dashed: r.run.controller == ControllerKind::OpenLoop,
                })
                .collect(),
            machines: if case.imported.is_some() { &names } else { &[] },
        };
        let stem = format!("{}_{}{group}", case.name, reading.name());
        for ext in ["png", "svg"] {
            staged.path(&format!("{stem}.{ext}"));
        }
        let files = write_figure(&fig, &staged.staging_dir().join(&stem))?;
        written.extend(files.iter().map(|f| staged.final_of(f)));
    }
    Ok(written)
}

/// Writes a file through `write`, naming it in any error.
pub fn write_file(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> Result<PathBuf, ScenarioError> {
    let file_error = |source| ScenarioError::File {
        path: path.to_path_buf(),
        source,
    };
    let mut w = BufWriter::new(File::create(path).map_err(file_error)?);
    write(&mut w).map_err(file_error)?;
    w.into_inner().map_err(|e| file_error(e.into_error()))?;
    Ok(path.to_path_buf())
}
