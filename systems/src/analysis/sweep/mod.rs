//! Parameter sweeps: a grid over two parameters of a scenario — fault location λ, fault
//! duration, operating point (`P_m` scale, `V_t`), line reactance scale, design constants —
//! of the stability verdict or the critical clearing time, for each reading and controller.
//!
//! ```toml
//! name = "case3_lambda_pm"             # optional, default: the file's stem
//! scenario = "../cases/case3.toml"     # relative to the sweep file
//! metric = "cct"                       # "stable" (at the scenario's own fault) or "cct"
//! readings = ["single"]                # optional: default all of the scenario's
//! controllers = ["derived", "open_loop"]   # optional: default the scenario's [controller] run
//!
//! [x]
//! parameter = "lambda"                 # lambda, duration, p_m_scale, v_t, x_scale,
//! range = [0.05, 0.95]                 #   epsilon, rho, tau, l, c, q
//! points = 20                          # or: values = [0.1, 0.5, 0.9]
//!
//! [y]
//! parameter = "p_m_scale"
//! machine = "gen1"                     # optional (p_m_scale, v_t); x_scale takes `line`
//! range = [0.8, 1.1]
//! points = 20
//!
//! [cct]                                # optional (defaults of CctOptions)
//! tol = 1e-3
//! upper = 1.0
//! scan = 10
//! reclosing = "keep_open_interval"     # or "keep_time"
//! ```
//!
//! **Determinism.** Every cell is computed from the sweep definition alone — its own copy of
//! the case, its own plant, steady state and controls; the shared design is read-only — and
//! the cells are collected in grid order (reading, controller, y, x). The result is therefore
//! identical whatever the number of threads; a cell that cannot be computed (no steady state,
//! a solver failure) is recorded as [`CellOutcome::Failed`] with its message.

mod apply;
mod file;

pub use apply::{DesignConstant, PARAMETER_NAMES, Parameter};

use std::io::{self, Write};
use std::path::PathBuf;

use serde::Serialize;

use super::cct::{Cct, CctOptions, CctStatus, case_cct};
use super::run::{design, prepare, simulate_case};
use super::{AnalysisError, Interrupt, par_map_until};
use crate::cases::{Case, ControllerKind, LineReading};
use crate::design_file::DesignedLoop;
use crate::plant::{LossOfSynchronism, Outcome};

/// What a sweep evaluates in each cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Whether the scenario (with the cell's parameters) keeps synchronism.
    Stable,
    /// The critical clearing time of the scenario's fault.
    Cct,
}

/// One axis of the grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    #[serde(skip)]
    pub parameter: Parameter,
    /// Column name in the CSV (`lambda`, `p_m_scale_gen1`, …).
    pub name: String,
    /// Axis label of the figures.
    pub label: String,
    pub values: Vec<f64>,
}

/// A validated sweep file.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub name: String,
    pub title: String,
    pub source: PathBuf,
    /// The scenario, as loaded.
    pub case: Case,
    pub metric: Metric,
    pub readings: Vec<LineReading>,
    pub controllers: Vec<ControllerKind>,
    pub x: Axis,
    pub y: Axis,
    pub cct: CctOptions,
}

/// The result of one cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CellOutcome {
    Stable {
        stable: bool,
        lost: Option<LossOfSynchronism>,
    },
    Cct(Cct),
    Failed {
        problem: String,
    },
}

/// One cell: reading × controller × (x, y).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    pub reading: LineReading,
    pub controller: ControllerKind,
    pub ix: usize,
    pub iy: usize,
    pub x: f64,
    pub y: f64,
    pub outcome: CellOutcome,
}

impl Cell {
    /// The plotted value: 1/0 for stable/unstable, the CCT (0 when unstable without fault, the
    /// upper bound when at least that); `None` when the cell failed.
    pub fn value(&self) -> Option<f64> {
        match &self.outcome {
            CellOutcome::Stable { stable, .. } => Some(if *stable { 1.0 } else { 0.0 }),
            CellOutcome::Cct(c) => Some(c.cct.unwrap_or(0.0)),
            CellOutcome::Failed { .. } => None,
        }
    }

    /// `stable`, `unstable`, `found`, `at_least_upper`, `unstable_without_fault`, `failed`.
    pub fn status(&self) -> &'static str {
        match &self.outcome {
            CellOutcome::Stable { stable: true, .. } => "stable",
            CellOutcome::Stable { stable: false, .. } => "unstable",
            CellOutcome::Cct(c) => match c.status {
                CctStatus::Found => "found",
                CctStatus::AtLeastUpper => "at_least_upper",
                CctStatus::UnstableWithoutFault => "unstable_without_fault",
            },
            CellOutcome::Failed { .. } => "failed",
        }
    }
}

/// The result of a sweep: every cell in grid order (reading, controller, y, x).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepResult {
    pub name: String,
    pub title: String,
    pub scenario: PathBuf,
    pub metric: Metric,
    pub x: Axis,
    pub y: Axis,
    pub readings: Vec<LineReading>,
    pub controllers: Vec<ControllerKind>,
    /// The CCT settings (metric `cct`).
    pub cct: Option<CctOptions>,
    pub cells: Vec<Cell>,
}

impl Sweep {
    /// Cells to compute (the length of a progress bar).
    pub fn len(&self) -> usize {
        self.readings.len() * self.controllers.len() * self.x.values.len() * self.y.values.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Runs the grid on `threads` worker threads (`None`: one per core); `progress` is called
    /// once per finished cell (from any thread; it must not influence the result).
    pub fn run(
        &self,
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
    ) -> Result<SweepResult, AnalysisError> {
        self.run_until(threads, progress, &Interrupt::new())
    }

    /// [`Sweep::run`], stopping early (before a cell starts) when `interrupt` is requested.
    pub fn run_until(
        &self,
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
        interrupt: &Interrupt,
    ) -> Result<SweepResult, AnalysisError> {
        let shared = design(&self.case, &self.controllers)?;
        let (nx, ny) = (self.x.values.len(), self.y.values.len());
        let tasks: Vec<(LineReading, ControllerKind, usize, usize)> = self
            .readings
            .iter()
            .flat_map(|&r| {
                self.controllers
                    .iter()
                    .flat_map(move |&c| (0..ny).flat_map(move |iy| (0..nx).map(move |ix| (r, c, iy, ix))))
            })
            .collect();
        let cells = par_map_until(
            &tasks,
            threads,
            progress,
            interrupt,
            "cells",
            |&(reading, controller, iy, ix)| {
                let (x, y) = (self.x.values[ix], self.y.values[iy]);
                let outcome = self
                    .cell(shared.as_ref(), reading, controller, x, y)
                    .unwrap_or_else(|e| CellOutcome::Failed {
                        problem: e.to_string(),
                    });
                Cell {
                    reading,
                    controller,
                    ix,
                    iy,
                    x,
                    y,
                    outcome,
                }
            },
        )?;
        Ok(SweepResult {
            name: self.name.clone(),
            title: self.title.clone(),
            scenario: self.case.source.clone(),
            metric: self.metric,
            x: self.x.clone(),
            y: self.y.clone(),
            readings: self.readings.clone(),
            controllers: self.controllers.clone(),
            cct: (self.metric == Metric::Cct).then_some(self.cct),
            cells,
        })
    }

    fn cell(
        &self,
        shared: Option<&DesignedLoop>,
        reading: LineReading,
        kind: ControllerKind,
        x: f64,
        y: f64,
    ) -> Result<CellOutcome, AnalysisError> {
        let mut case = self.case.clone();
        let edits_design =
            kind.is_derived() && (self.x.parameter.is_design() || self.y.parameter.is_design());
        for (axis, v) in [(&self.x, x), (&self.y, y)] {
            if axis.parameter.is_design() && !edits_design {
                continue;
            }
            apply::apply(&mut case, &axis.parameter, v, self.cct.reclosing)?;
        }
        // A cell that edits the design designs its own; the others share one.
        let own = if edits_design {
            design(&case, &[kind])?
        } else {
            None
        };
        let designs = own.as_ref().or(shared);
        let prepared = prepare(&case, reading)?;
        Ok(match self.metric {
            Metric::Stable => {
                let run = simulate_case(&case, &prepared, kind, designs, false)?;
                let lost = match run.result.outcome {
                    Outcome::Completed => None,
                    Outcome::LostSynchronism(l) => Some(l),
                };
                CellOutcome::Stable {
                    stable: lost.is_none(),
                    lost,
                }
            }
            Metric::Cct => CellOutcome::Cct(case_cct(&case, &prepared, kind, designs, &self.cct)?),
        })
    }
}

impl SweepResult {
    /// The values of one reading and controller, row-major over (y, x); `None` where a cell
    /// failed.
    pub fn panel(&self, reading: LineReading, controller: ControllerKind) -> Vec<Option<f64>> {
        self.cells
            .iter()
            .filter(|c| c.reading == reading && c.controller == controller)
            .map(Cell::value)
            .collect()
    }

    /// One row per cell: `reading,controller,<x>,<y>,status,stable,lost_t_s,cct_s,
    /// unstable_from_s,non_monotonic,runs,problem` (empty where not applicable).
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        writeln!(
            w,
            "reading,controller,{},{},status,stable,lost_t_s,cct_s,unstable_from_s,non_monotonic,runs,problem",
            self.x.name, self.y.name
        )?;
        let opt = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
        for c in &self.cells {
            let (stable, lost, cct, unstable_from, non_monotonic, runs, problem) = match &c.outcome {
                CellOutcome::Stable { stable, lost } => (
                    stable.to_string(),
                    opt(lost.map(|l| l.t)),
                    String::new(),
                    String::new(),
                    String::new(),
                    "1".into(),
                    String::new(),
                ),
                CellOutcome::Cct(k) => (
                    String::new(),
                    String::new(),
                    opt(k.cct),
                    opt(k.unstable_from),
                    k.non_monotonic.to_string(),
                    k.runs().to_string(),
                    String::new(),
                ),
                CellOutcome::Failed { problem } => (
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    format!("\"{}\"", problem.replace('"', "\"\"")),
                ),
            };
            writeln!(
                w,
                "{},{},{},{},{},{stable},{lost},{cct},{unstable_from},{non_monotonic},{runs},{problem}",
                c.reading.name(),
                c.controller.name(),
                c.x,
                c.y,
                c.status()
            )?;
        }
        Ok(())
    }
}
