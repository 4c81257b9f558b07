//! `Scenario`: a scenario file loaded (or built from a dict), and what the CLI does with one —
//! `simulate` (`pgdsl simulate`), `cct` (`pgdsl cct`), `screen` (`pgdsl screen`, whole or one
//! shard), `modes` (`pgdsl modes`) — through the same library functions; plus `sweep` and
//! `merge_shards`.

use std::path::{Path, PathBuf};

use pgdsl_suite::run_report::{RunReport, verdict};
use pgdsl_suite::scenario::{column_suffixes, simulate_one};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use serde::Serialize;
use systems::analysis::screen::{Screening, Shard, ShardSpec, merge, recheck};
use systems::analysis::{
    AnalysisError, Cct, CctOptions, Interrupt, Prepared, Reclosing, Screen, ScreenOptions, Sweep, case_cct,
    case_modes, case_sampled_modes, case_sampling_bounds, design, prepare,
};
use systems::cases::{Case, ControllerKind, LineReading};
use systems::design_file::DesignedLoop;
use systems::plant::MACHINE_COLUMNS;

use crate::errors;
use crate::interrupt::interruptible;
use crate::network::json;

/// A scenario, as `Case::load` reads it.
#[pyclass(frozen, module = "pgdsl._pgdsl")]
pub struct Scenario {
    case: Case,
}

#[derive(Serialize)]
struct CctRow {
    reading: LineReading,
    controller: ControllerKind,
    #[serde(flatten)]
    cct: Cct,
    wall_time_s: f64,
}

#[pymethods]
impl Scenario {
    /// Reads a scenario file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let case = py.detach(|| Case::load(&path)).map_err(errors::case)?;
        Ok(Self { case })
    }

    /// A scenario from its TOML text; relative paths in it are taken relative to the
    /// directory of `source` (which need not exist).
    #[staticmethod]
    fn parse(py: Python<'_>, text: &str, source: PathBuf) -> PyResult<Self> {
        let case = py.detach(|| Case::parse(text, &source)).map_err(errors::case)?;
        Ok(Self { case })
    }

    /// A scenario from the JSON of a dict with the file's tables and keys.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str, source: PathBuf) -> PyResult<Self> {
        let value: toml::Value = serde_json::from_str(text)
            .map_err(|e| errors::usage(format!("the scenario dict cannot be read as a scenario: {e}")))?;
        let toml = toml::to_string(&value)
            .map_err(|e| errors::usage(format!("the scenario dict cannot be written as TOML: {e}")))?;
        Self::parse(py, &toml, source)
    }

    /// This scenario with `controllers` as its `[controller] run`.
    fn with_controllers(&self, controllers: Vec<String>) -> PyResult<Self> {
        let case = self
            .case
            .clone()
            .with_controllers(&controllers, |k| {
                format!("controllers[{k}] ({:?})", controllers[k])
            })
            .map_err(errors::case)?;
        Ok(Self { case })
    }

    #[getter]
    fn name(&self) -> &str {
        &self.case.name
    }

    #[getter]
    fn title(&self) -> &str {
        &self.case.title
    }

    #[getter]
    fn source(&self) -> &Path {
        &self.case.source
    }

    #[getter]
    fn horizon(&self) -> f64 {
        self.case.horizon
    }

    #[getter]
    fn controllers(&self) -> Vec<&'static str> {
        self.case.controller.run.iter().map(|k| k.name()).collect()
    }

    #[getter]
    fn readings(&self) -> Vec<&'static str> {
        self.case.readings.iter().map(|r| r.name()).collect()
    }

    #[getter]
    fn machines(&self) -> Vec<&str> {
        self.case.machines.iter().map(|m| m.name.as_str()).collect()
    }

    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.case
            .imported
            .as_ref()
            .map_or_else(Vec::new, |i| i.warnings.clone())
    }

    /// Every controller on every reading, in the order reading × controller: per run a dict
    /// with `report` (JSON of the run's metrics, as `pgdsl simulate --json`), `verdict`,
    /// `columns` (the CSV's names, in order) and `data` (each numeric column's float64
    /// values, little-endian bytes; the limit flags as strings).
    #[pyo3(signature = (certificate=false, progress=None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        certificate: bool,
        progress: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyList>> {
        let case = &self.case;
        let total = case.readings.len() * case.controller.run.len();
        let done = interruptible(py, total, progress, |interrupt, step| {
            each_run(case, interrupt, step, "runs", |prepared, kind, design| {
                simulate_one(case, prepared, kind, design, certificate)
            })
        })?
        .map_err(errors::analysis)?;
        let out = PyList::empty(py);
        for d in &done {
            let trace = &d.run.result.trace;
            let report = RunReport::new(case, &d.run, &d.op, d.certificate.as_ref(), None);
            let suffixes =
                column_suffixes(case, trace).map_err(|e| errors::PgdslError::new_err(e.to_string()))?;
            let columns = trace.column_names(&suffixes);
            let data = PyList::empty(py);
            data.append(PyBytes::new(py, &le_bytes(&trace.t)))?;
            for m in &trace.machines {
                for c in m.numeric_columns() {
                    data.append(PyBytes::new(py, &le_bytes(c)))?;
                }
                let codes: Vec<String> = m
                    .limits
                    .iter()
                    .map(|l| String::from_utf8_lossy(&l.code()).into_owned())
                    .collect();
                data.append(codes)?;
            }
            if let Some(coi) = &trace.coi {
                data.append(PyBytes::new(py, &le_bytes(&coi.delta_deg)))?;
                data.append(PyBytes::new(py, &le_bytes(&coi.omega)))?;
            }
            for z in &trace.law_states {
                data.append(PyBytes::new(py, &le_bytes(&z.values)))?;
            }
            let run = PyDict::new(py);
            run.set_item("reading", d.run.reading.name())?;
            run.set_item("controller", d.run.controller.name())?;
            run.set_item("verdict", verdict(case, &d.run))?;
            run.set_item("report", json(&report)?)?;
            run.set_item("accuracy_warning", d.accuracy_warning.clone())?;
            run.set_item("columns", columns)?;
            run.set_item("data", data)?;
            out.append(run)?;
        }
        Ok(out)
    }

    /// The small-signal modes of each controller's closed loop at the scenario's steady state
    /// (JSON, the `analyses` of `pgdsl modes --json`), with the participation factors of the
    /// `count` least stable modes of each.
    /// With a `period`, of the loop whose laws are sampled every `period` s (the analyses of
    /// `pgdsl modes --period`).
    #[pyo3(signature = (count=10, period=None))]
    fn modes(&self, count: usize, period: Option<f64>) -> PyResult<String> {
        match period {
            None => json(&case_modes(&self.case, count).map_err(errors::analysis)?),
            Some(h) => json(&case_sampled_modes(&self.case, h, count).map_err(errors::analysis)?),
        }
    }

    /// The longest sampling period that keeps each controller's closed loop stable (JSON, the
    /// `analyses` of `pgdsl modes --sampling-bound --json`).
    fn sampling_bound(&self) -> PyResult<String> {
        json(&case_sampling_bounds(&self.case).map_err(errors::analysis)?)
    }

    /// The CCT of the scenario's fault for every reading and controller (JSON rows, as
    /// `pgdsl cct --json`).
    #[pyo3(signature = (tol=1e-3, upper=1.0, scan=10, reclosing="keep_open_interval", progress=None))]
    fn cct<'py>(
        &self,
        py: Python<'py>,
        tol: f64,
        upper: f64,
        scan: usize,
        reclosing: &str,
        progress: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<String> {
        let options = CctOptions {
            tolerance: tol,
            upper,
            scan,
            reclosing: match reclosing {
                "keep_open_interval" => Reclosing::KeepOpenInterval,
                "keep_time" => Reclosing::KeepTime,
                other => {
                    return Err(errors::usage(format!(
                        "reclosing={other:?}: expected \"keep_open_interval\" or \"keep_time\""
                    )));
                }
            },
        };
        if let Some((option, problem)) = options.problem() {
            return Err(errors::usage(format!("{}: {problem}", python_option(option))));
        }
        let case = &self.case;
        let total = case.readings.len() * case.controller.run.len();
        let rows = interruptible(py, total, progress, |interrupt, step| {
            each_run(
                case,
                interrupt,
                step,
                "searches",
                |prepared, controller, design| {
                    let started = std::time::Instant::now();
                    let cct = case_cct(case, prepared, controller, design, &options)?;
                    Ok(CctRow {
                        reading: prepared.study.reading,
                        controller,
                        cct,
                        wall_time_s: started.elapsed().as_secs_f64(),
                    })
                },
            )
        })?
        .map_err(errors::analysis)?;
        json(&rows)
    }

    /// Contingency screening (`pgdsl screen`): the whole list, as `(JSON of the screening,
    /// text of screen.csv)`, or with `shard=(k, n)` as `(JSON of that shard — the file
    /// `shard-K-of-N.json` of `pgdsl screen --shard K/N` —, the CSV of its rows)`.
    #[pyo3(signature = (lines=None, tol=1e-3, upper=1.0, scan=10, threads=None, shard=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn screen<'py>(
        &self,
        py: Python<'py>,
        lines: Option<&str>,
        tol: f64,
        upper: f64,
        scan: usize,
        threads: Option<usize>,
        shard: Option<(usize, usize)>,
        progress: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(String, String)> {
        let options = ScreenOptions {
            tolerance: tol,
            upper,
            scan,
        };
        let spec = shard
            .map(|(k, n)| ShardSpec::parse(&format!("{k}/{n}")))
            .transpose()
            .map_err(|e| errors::usage(format!("shard={shard:?}: {e}")))?;
        let case = self.case.clone();
        let screen = py
            .detach(|| Screen::new(case, options, lines))
            .map_err(errors::screen)?;
        let total = spec.map_or(screen.contingencies.len(), |s| {
            s.indices(screen.contingencies.len()).len()
        });
        match spec {
            None => {
                let screening = interruptible(py, total, progress, |interrupt, step| {
                    screen.run_until(threads, step, interrupt)
                })?
                .map_err(errors::analysis)?;
                Ok((json(&screening)?, screening_csv(&screening)?))
            }
            Some(spec) => {
                let shard = interruptible(py, total, progress, |interrupt, step| {
                    screen.shard_until(spec, threads, step, interrupt)
                })?
                .map_err(errors::analysis)?;
                // The shard's rows as a screening of their own, for their table.
                let rows = Screening {
                    identity: shard.identity.clone(),
                    rows: shard.rows.clone(),
                };
                Ok((shard_json(&shard)?, screening_csv(&rows)?))
            }
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, source={:?})",
            self.case.name,
            self.case.source.display().to_string()
        )
    }
}

/// `f` for every controller on every reading of `case` (the design made once, each reading
/// prepared once), in the order reading × controller, calling `step` after each; stops before
/// the next one once `interrupt` is requested.
fn each_run<R>(
    case: &Case,
    interrupt: &Interrupt,
    step: &(dyn Fn() + Sync),
    unit: &'static str,
    f: impl Fn(&Prepared, ControllerKind, Option<&DesignedLoop>) -> Result<R, AnalysisError>,
) -> Result<Vec<R>, AnalysisError> {
    let design = design(case, &case.controller.run)?;
    let total = case.readings.len() * case.controller.run.len();
    let mut out = Vec::with_capacity(total);
    for &reading in &case.readings {
        let prepared = prepare(case, reading)?;
        for &kind in &case.controller.run {
            if interrupt.requested() {
                return Err(AnalysisError::Interrupted {
                    done: out.len(),
                    total,
                    unit,
                });
            }
            out.push(f(&prepared, kind, design.as_ref())?);
            step();
        }
    }
    Ok(out)
}

/// A sweep file run (`pgdsl sweep`): `(JSON of the result, text of its CSV)`.
#[pyfunction]
#[pyo3(signature = (path, threads=None, progress=None))]
pub fn sweep<'py>(
    py: Python<'py>,
    path: PathBuf,
    threads: Option<usize>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<(String, String)> {
    let sweep = py.detach(|| Sweep::load(&path)).map_err(errors::analysis)?;
    let total = sweep.readings.len() * sweep.controllers.len() * sweep.x.values.len() * sweep.y.values.len();
    let result = interruptible(py, total, progress, |interrupt, step| {
        sweep.run_until(threads, step, interrupt)
    })?
    .map_err(errors::analysis)?;
    let mut csv = Vec::new();
    result
        .write_csv(&mut csv)
        .map_err(|e| errors::PgdslError::new_err(e.to_string()))?;
    Ok((json(&result)?, String::from_utf8_lossy(&csv).into_owned()))
}

/// Joins shards (`(name, JSON text)` pairs, any order) as `pgdsl merge` does: the same
/// identity, digest and coverage checks, then the rows against the scenario's contingency
/// list when the scenario is at hand. Returns `(JSON, screen.csv text, warning or None)`.
#[pyfunction]
pub fn merge_shards(
    py: Python<'_>,
    shards: Vec<(String, String)>,
) -> PyResult<(String, String, Option<String>)> {
    py.detach(|| {
        let parsed = shards
            .iter()
            .map(|(name, text)| {
                serde_json::from_str::<Shard>(text)
                    .map(|s| (name.clone(), s))
                    .map_err(|e| errors::usage(format!("{name}: not a shard of `pgdsl screen --shard`: {e}")))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let screening = merge(parsed).map_err(errors::merge)?;
        let warning = recheck(&screening).map_err(errors::merge)?;
        Ok((json(&screening)?, screening_csv(&screening)?, warning))
    })
}

/// `screen.csv` of a screening, as `pgdsl screen` writes it.
fn screening_csv(s: &Screening) -> PyResult<String> {
    let mut csv = Vec::new();
    s.write_csv(&mut csv)
        .map_err(|e| errors::PgdslError::new_err(e.to_string()))?;
    Ok(String::from_utf8_lossy(&csv).into_owned())
}

/// A shard's JSON exactly as `pgdsl screen --shard` writes its file.
fn shard_json(s: &Shard) -> PyResult<String> {
    let mut text = serde_json::to_string_pretty(s)
        .map_err(|e| errors::PgdslError::new_err(format!("cannot encode the shard: {e}")))?;
    text.push('\n');
    Ok(text)
}

/// A CCT option named as the Python keyword.
fn python_option(option: &str) -> &str {
    match option {
        "tol" | "tolerance" => "tol",
        other => other,
    }
}

/// The little-endian bytes of `values` (numpy's `<f8`).
fn le_bytes(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// The per-machine column names of a trace, in CSV order.
#[pyfunction]
pub fn machine_columns() -> Vec<&'static str> {
    MACHINE_COLUMNS.to_vec()
}
