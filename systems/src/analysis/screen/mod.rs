//! Contingency screening: the critical clearing time of a bolted three-phase fault at each
//! end of every circuit of a scenario's network, cleared by opening that circuit (no
//! reclosing), for every controller of the scenario's `[controller] run`.
//!
//! 1. **The list** ([`contingencies`]): the circuits in network order (or those a `--lines`
//!    selection names, [`select_lines`]), each at its `from` end (λ = 0) and then at its `to`
//!    end (λ = 1), numbered from 0. The list and its numbering depend on the scenario and the
//!    selection only.
//! 2. **What cannot be studied** is a row with its reason, never left out: tripping the
//!    circuit islands the network ([`Outcome::Islanding`], checked on the topology before
//!    any simulation; a generator's step-up transformer is the usual case), or the faulted
//!    end is an infinite bus ([`Outcome::InfiniteBus`]). A controller whose search fails (a
//!    solver failure) is recorded with its message ([`Status::Failed`]).
//! 3. **Each contingency** is the scenario with its `[fault]` replaced: same `t_on`, the
//!    scenario's own post-clearing window `horizon − t_open` after every clearing, the
//!    disturbance unchanged, the "single" reading; its CCT is [`case_cct`] (scan, then
//!    bisection) from the scenario's steady state, which no contingency changes (the
//!    pre-fault network is the intact one).
//! 4. **In parallel, deterministic**: rayon over the contingencies (each search also runs its
//!    scan in parallel; rayon nests the two in one pool), results collected in list order.
//!    Every row is computed from the scenario and its index alone, so the result is
//!    bit-identical for any number of threads and any sharding.
//! 5. **Shards** ([`ShardSpec`], [`Shard`], [`merge`]): the K-th of N shards covers the
//!    indices `i ≡ K − 1 (mod N)`; merged shards give exactly the [`Screening`] of one run.

mod contingency;
mod report;
mod shard;

pub use crate::plant::{Islanding, islanding};
pub use contingency::{Contingency, End, UnmatchedPattern, at_infinite_bus, contingencies, select_lines};
pub use shard::{
    MergeError, SHARD_FORMAT, Shard, ShardSpec, ShardSpecError, check_contingencies, merge, recheck,
    row_problem, rows_digest,
};

use std::io;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::cct::{Cct, CctOptions, CctStatus, Reclosing, case_cct};
use super::run::{Prepared, design, prepare, simulate_case};
use super::{AnalysisError, Interrupt, par_map_until};
use crate::cases::{Case, Clearing, ControllerKind, FaultPlace, FaultSequence, LineReading};
use crate::design_file::DesignedLoop;

/// The CCT search of every contingency (the reclosing rule does not apply: nothing recloses).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScreenOptions {
    /// Width of the final bisection bracket (s).
    pub tolerance: f64,
    /// Longest fault duration tried (s).
    pub upper: f64,
    /// Scan intervals over `[0, upper]` before the bisection.
    pub scan: usize,
}

impl Default for ScreenOptions {
    fn default() -> Self {
        let d = CctOptions::default();
        Self {
            tolerance: d.tolerance,
            upper: d.upper,
            scan: d.scan,
        }
    }
}

impl ScreenOptions {
    pub fn cct(&self) -> CctOptions {
        CctOptions {
            tolerance: self.tolerance,
            upper: self.upper,
            scan: self.scan,
            reclosing: Reclosing::KeepOpenInterval,
        }
    }
}

/// What a screening is of: equal identities give equal results, so shards may be merged
/// only when their identities are equal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScreenIdentity {
    /// The scenario file, as given.
    pub scenario: PathBuf,
    pub name: String,
    pub title: String,
    /// FNV-1a (64 bit, hex) over the scenario file, its `[network]` files and, when a law
    /// runs, its design file: shards of edited inputs do not merge.
    pub fingerprint: String,
    /// The controllers, in the scenario's order.
    pub controllers: Vec<String>,
    pub options: ScreenOptions,
    /// The `--lines` selection, as given (`None`: every circuit).
    pub lines: Option<String>,
    /// Fault inception (s).
    pub t_on_s: f64,
    /// Observation time after each clearing (s): the scenario's `horizon − t_open`.
    pub post_clearing_s: f64,
    /// Length of the whole contingency list.
    pub contingencies: usize,
    /// What the import of the scenario's network warned of (an island left out, records not
    /// used): every output of the screening carries them.
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// How one controller's search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Bracketed and bisected to the tolerance: `cct` is the CCT.
    Found,
    /// Stable at every scanned duration: CCT ≥ `cct` (the upper bound).
    AtLeastUpper,
    /// Unstable with the circuit tripped and no fault at all.
    UnstableWithoutFault,
    /// The search could not be run (`problem`).
    Failed,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Found => "found",
            Status::AtLeastUpper => "at_least_upper",
            Status::UnstableWithoutFault => "unstable_without_fault",
            Status::Failed => "failed",
        }
    }
}

/// One controller's CCT for one contingency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerCct {
    pub controller: String,
    pub status: Status,
    /// The CCT (found), or the upper bound (at least upper) (s).
    pub cct: Option<f64>,
    /// The shortest duration simulated unstable above the CCT (s).
    pub unstable_from: Option<f64>,
    pub non_monotonic: bool,
    /// Simulations run.
    pub runs: usize,
    /// Why the search failed; for a search that ended, why its run at the scenario's fault
    /// duration failed.
    pub problem: Option<String>,
    /// The run at the scenario's own fault duration (`t_open − t_on`): how it ends and how
    /// long it takes to settle (`None` when the search failed).
    pub at_scenario: Option<AtScenario>,
}

/// How [`ControllerCct::problem`] begins when the search ended and only the run at the
/// scenario's fault duration failed.
pub const AT_SCENARIO_FAILED: &str = "the run at the scenario's fault duration failed: ";

/// One controller's run of a contingency with the scenario's own fault duration, the figure
/// beside the CCT that says how well the controller damps (not only whether it holds).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AtScenario {
    /// No loss of synchronism within the horizon.
    pub stable: bool,
    /// Stable, and every angle in the settling band for the last window
    /// ([`crate::plant::RunMetrics::settled`]).
    pub settled: bool,
    /// The latest machine's settling time (s), when settled.
    pub settling_time: Option<f64>,
}

impl AtScenario {
    /// The settling time, `∞` for a run that did not settle or was lost: the order in which
    /// a median over contingencies counts them.
    pub fn settling_or_infinity(&self) -> f64 {
        match (self.settled, self.settling_time) {
            (true, Some(t)) => t,
            _ => f64::INFINITY,
        }
    }
}

impl ControllerCct {
    fn from_cct(controller: ControllerKind, c: &Cct) -> Self {
        Self {
            controller: controller.name().into(),
            status: match c.status {
                CctStatus::Found => Status::Found,
                CctStatus::AtLeastUpper => Status::AtLeastUpper,
                CctStatus::UnstableWithoutFault => Status::UnstableWithoutFault,
            },
            cct: c.cct,
            unstable_from: c.unstable_from,
            non_monotonic: c.non_monotonic,
            runs: c.runs(),
            problem: None,
            at_scenario: None,
        }
    }

    fn failed(controller: ControllerKind, problem: String) -> Self {
        Self {
            controller: controller.name().into(),
            status: Status::Failed,
            cct: None,
            unstable_from: None,
            non_monotonic: false,
            runs: 0,
            problem: Some(problem),
            at_scenario: None,
        }
    }
}

/// The result of one contingency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Outcome {
    /// Searched, one entry per controller in the scenario's order.
    Studied { controllers: Vec<ControllerCct> },
    /// Tripping the circuit splits the network: not simulated.
    Islanding(Islanding),
    /// The faulted end is an infinite bus (a bolted fault would short an ideal source).
    InfiniteBus,
}

/// One row of a screening.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub contingency: Contingency,
    pub outcome: Outcome,
}

impl Row {
    /// The result of controller `k` (in the identity's order), if studied.
    pub fn controller(&self, k: usize) -> Option<&ControllerCct> {
        match &self.outcome {
            Outcome::Studied { controllers } => controllers.get(k),
            _ => None,
        }
    }

    /// Why the contingency (or one of its searches) has no CCT; empty when every search
    /// ended.
    pub fn note(&self) -> String {
        match &self.outcome {
            Outcome::Islanding(i) => {
                let machines = if i.machines.is_empty() {
                    "no machine".to_string()
                } else {
                    format!("machine(s) {}", i.machines.join(", "))
                };
                format!(
                    "islanding: tripping {} cuts off bus(es) {} ({machines})",
                    self.contingency.line,
                    i.cut_off.join(", ")
                )
            }
            Outcome::InfiniteBus => format!(
                "bus {} is an infinite bus: a bolted fault there would short an ideal source",
                self.contingency.bus
            ),
            Outcome::Studied { controllers } => controllers
                .iter()
                .filter_map(|c| match c.status {
                    Status::Failed => Some(format!(
                        "{} failed: {}",
                        c.controller,
                        c.problem.as_deref().unwrap_or("")
                    )),
                    Status::UnstableWithoutFault => Some(format!("{} unstable without fault", c.controller)),
                    _ if c.problem.is_some() => Some(format!(
                        "{}: {}",
                        c.controller,
                        c.problem.as_deref().unwrap_or("")
                    )),
                    _ if c.non_monotonic => Some(format!("{} non-monotonic", c.controller)),
                    _ => None,
                })
                .collect::<Vec<_>>()
                .join("; "),
        }
    }
}

/// A whole screening: its identity and one row per contingency, in list order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Screening {
    pub identity: ScreenIdentity,
    pub rows: Vec<Row>,
}

/// Why a screening could not be set up.
#[derive(Debug, Error)]
pub enum ScreenError {
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    #[error("{}: `fault`: a screening takes its timing (t_on, t_open) from the scenario's [fault], and it has none", file.display())]
    NoFault { file: PathBuf },
    #[error("{}: --lines: `{pattern}` matches no circuit of the network (circuits are named like {})", file.display(), examples.join(", "))]
    Lines {
        file: PathBuf,
        pattern: String,
        examples: Vec<String>,
    },
    #[error("{}: the selection names no circuit", file.display())]
    NoLines { file: PathBuf },
    #[error("CCT option `{option}`: {problem}")]
    Options { option: &'static str, problem: String },
    #[error("{}: cannot read it for the screening's fingerprint: {source}", path.display())]
    Read { path: PathBuf, source: io::Error },
}

/// A screening set up: the scenario, the options and the contingency list.
#[derive(Debug, Clone)]
pub struct Screen {
    pub case: Case,
    pub options: ScreenOptions,
    pub contingencies: Vec<Contingency>,
    identity: ScreenIdentity,
}

impl Screen {
    /// The screening of `case` over the circuits `lines` selects (`None`: all).
    pub fn new(case: Case, options: ScreenOptions, lines: Option<&str>) -> Result<Self, ScreenError> {
        if let Some((option, problem)) = options.cct().problem() {
            return Err(ScreenError::Options { option, problem });
        }
        let fault = case.fault.as_ref().ok_or_else(|| ScreenError::NoFault {
            file: case.source.clone(),
        })?;
        let selected = select_lines(&case.network, lines).map_err(|u| ScreenError::Lines {
            file: case.source.clone(),
            pattern: u.pattern,
            examples: u.examples,
        })?;
        if selected.is_empty() {
            return Err(ScreenError::NoLines {
                file: case.source.clone(),
            });
        }
        let contingencies = contingencies(&case.network, &selected);
        let identity = ScreenIdentity {
            scenario: case.source.clone(),
            name: case.name.clone(),
            title: case.title.clone(),
            fingerprint: fingerprint(&case)?,
            controllers: case.controller.run.iter().map(|k| k.name().to_string()).collect(),
            options,
            lines: lines.map(str::to_string),
            t_on_s: fault.t_on,
            post_clearing_s: (case.horizon - fault.t_open).max(0.0),
            contingencies: contingencies.len(),
            warnings: case
                .imported
                .as_ref()
                .map_or_else(Vec::new, |i| i.warnings.clone()),
        };
        Ok(Self {
            case,
            options,
            contingencies,
            identity,
        })
    }

    pub fn identity(&self) -> &ScreenIdentity {
        &self.identity
    }

    /// Simulations per contingency, at most: per controller the scan's `scan + 1`, the
    /// bisection's halvings of a scan step down to the tolerance and the run at the
    /// scenario's own fault duration.
    pub fn runs_per_contingency(&self) -> usize {
        let o = &self.options;
        let halvings = (o.upper / o.scan as f64 / o.tolerance).log2().ceil();
        // The bisection also ends on adjacent floats: at most 64 halvings of an f64.
        // One more: the run at the scenario's own fault duration.
        self.case.controller.run.len() * (o.scan + 2 + halvings.clamp(0.0, 64.0) as usize)
    }

    /// Every contingency on `threads` worker threads (`None`: one per core); `progress` is
    /// called once per finished contingency (from any thread).
    pub fn run(
        &self,
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Screening, AnalysisError> {
        self.run_until(threads, progress, &Interrupt::new())
    }

    /// [`Screen::run`], stopping early when `interrupt` is requested.
    pub fn run_until(
        &self,
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
        interrupt: &Interrupt,
    ) -> Result<Screening, AnalysisError> {
        let all: Vec<usize> = (0..self.contingencies.len()).collect();
        Ok(Screening {
            identity: self.identity.clone(),
            rows: self.rows(&all, threads, progress, interrupt)?,
        })
    }

    /// The rows of the contingencies `indices` (each `< contingencies.len()`), in that order;
    /// [`AnalysisError::Interrupted`] if `interrupt` is requested before all have started.
    pub fn rows(
        &self,
        indices: &[usize],
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
        interrupt: &Interrupt,
    ) -> Result<Vec<Row>, AnalysisError> {
        let shared = design(&self.case, &self.case.controller.run)?;
        let base = prepare(&self.case, LineReading::Single)?;
        par_map_until(indices, threads, progress, interrupt, "contingencies", |&k| {
            let c = &self.contingencies[k];
            Row {
                contingency: c.clone(),
                outcome: self.outcome(c, &base, shared.as_ref()),
            }
        })
    }

    /// The outcome of one contingency: the topology checks, then one search per controller.
    fn outcome(&self, c: &Contingency, base: &Prepared, design: Option<&DesignedLoop>) -> Outcome {
        let network = &self.case.network;
        let tripped = network.line_id(&c.line);
        if let Some(i) = tripped.and_then(|id| islanding(network, &self.case.machines, id)) {
            return Outcome::Islanding(i);
        }
        if at_infinite_bus(network, c) {
            return Outcome::InfiniteBus;
        }
        let case = self.contingency_case(c);
        // The steady state is the scenario's: the pre-fault network is the intact one.
        let prepared = case.study(LineReading::Single).map(|study| Prepared {
            study,
            op: base.op.clone(),
        });
        let options = self.options.cct();
        let controllers = self
            .case
            .controller
            .run
            .iter()
            .map(|&kind| {
                let p = match &prepared {
                    Ok(p) => p,
                    Err(e) => return ControllerCct::failed(kind, e.to_string()),
                };
                let cct = match case_cct(&case, p, kind, design, &options) {
                    Ok(cct) => ControllerCct::from_cct(kind, &cct),
                    Err(e) => return ControllerCct::failed(kind, e.to_string()),
                };
                // The CCT stands even when the run at the scenario's duration fails: the row
                // keeps both, the failure as its problem.
                match at_scenario(&case, p, kind, design) {
                    Ok(at) => ControllerCct {
                        at_scenario: Some(at),
                        ..cct
                    },
                    Err(e) => ControllerCct {
                        problem: Some(format!("{AT_SCENARIO_FAILED}{e}")),
                        ..cct
                    },
                }
            })
            .collect();
        Outcome::Studied { controllers }
    }

    /// The scenario with its fault replaced by contingency `c`: same `t_on` and `t_open`,
    /// the circuit opened at the clearing and never reclosed.
    pub fn contingency_case(&self, c: &Contingency) -> Case {
        let mut case = self.case.clone();
        if let Some(f) = case.fault.as_mut() {
            *f = FaultSequence {
                place: FaultPlace::Line {
                    line: c.line.clone(),
                    lambda: c.end.lambda(),
                },
                t_reclose: None,
                clear_by: Clearing::OpenLine,
                ..f.clone()
            };
        }
        case.readings = vec![LineReading::Single];
        case
    }

    /// The shard `spec` of the list: its indices and their rows.
    pub fn shard(
        &self,
        spec: ShardSpec,
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Shard, AnalysisError> {
        self.shard_until(spec, threads, progress, &Interrupt::new())
    }

    /// [`Screen::shard`], stopping early when `interrupt` is requested.
    pub fn shard_until(
        &self,
        spec: ShardSpec,
        threads: Option<usize>,
        progress: &(dyn Fn() + Sync),
        interrupt: &Interrupt,
    ) -> Result<Shard, AnalysisError> {
        let indices = spec.indices(self.contingencies.len());
        let rows = self.rows(&indices, threads, progress, interrupt)?;
        Ok(Shard {
            format: SHARD_FORMAT.into(),
            identity: self.identity.clone(),
            shard: spec,
            indices,
            rows_digest: shard::rows_digest(&rows),
            rows,
        })
    }
}

/// FNV-1a, 64 bit, over the scenario's text as parsed and the input files it names (length, then
/// bytes, one after the other).
/// Contingency `case` with the scenario's own fault duration, its metrics only (no trace
/// kept beyond what the metrics need).
fn at_scenario(
    case: &Case,
    prepared: &Prepared,
    kind: ControllerKind,
    design: Option<&DesignedLoop>,
) -> Result<AtScenario, AnalysisError> {
    let m = simulate_case(case, prepared, kind, design, true)?.metrics;
    Ok(AtScenario {
        stable: m.stable,
        settled: m.settled,
        settling_time: m.settling_time.filter(|_| m.settled),
    })
}

fn fingerprint(case: &Case) -> Result<String, ScreenError> {
    let mut files: Vec<&Path> = Vec::new();
    if let Some(n) = &case.imported {
        files.extend([n.file.as_path(), n.dynamics.as_path()]);
    }
    let needs_design = case
        .controller
        .run
        .iter()
        .any(|k| k.is_derived() || *k == ControllerKind::Printed94);
    if needs_design {
        files.push(&case.controller.design.source);
    }
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    // The scenario as parsed, then the files it names, each as its length and bytes.
    eat(&(case.text.len() as u64).to_le_bytes());
    eat(case.text.as_bytes());
    for path in files {
        let bytes = grid::io::read_bounded(path)
            .map_err(|e| std::io::Error::other(e.to_string()))
            .map_err(|source| ScreenError::Read {
                path: path.to_path_buf(),
                source,
            })?;
        eat(&(bytes.len() as u64).to_le_bytes());
        eat(&bytes);
    }
    Ok(format!("{h:016x}"))
}
