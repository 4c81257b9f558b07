//! Transient-stability analysis: runs of scenario files, critical clearing times, parameter
//! sweeps and the certificate along trajectories.
//!
//! A *scenario file* is a case file (`crate::cases`): machines, network, limits, disturbance,
//! fault sequence, and the optional `[controller]` and `[solver]` sections. The pieces:
//!
//! - [`run`]: the design a scenario's derived law needs ([`design`]), one
//!   [`MachineControl`](crate::plant::MachineControl) per machine for every
//!   [`ControllerKind`](crate::cases::ControllerKind), and single runs ([`simulate_case`]);
//! - [`cct`]: the critical clearing time by bisection on the fault duration, for any fault
//!   (bus, or a fraction along a line) cleared by opening the line or by removing the fault,
//!   with the rest of the sequence moved by a stated rule ([`Reclosing`]);
//! - [`sweep`]: a grid over two parameters — fault location, fault duration, operating point,
//!   network reactance scale, design constants — of the stability verdict or the CCT, in
//!   parallel and deterministic;
//! - [`screen`]: contingency screening — the CCT of a fault at each end of every circuit,
//!   cleared by tripping it — in parallel, deterministic, in shards that merge into one run;
//! - [`certify`](mod@certify): the dissipation certificate of [`crate::certificate`] along a run, summarised.
//!
//! Every error names the file, the key and the problem ([`AnalysisError`]).

pub mod cct;
pub mod certify;
pub mod modes;
pub mod run;
pub mod sampling;
pub mod screen;
pub mod sweep;
pub mod valve_study;

pub use cct::{
    COARSE_TOLERANCE, Cct, CctError, CctOptions, CctStatus, ClearAction, ClearingSequence, MIN_POST_CLEARING,
    Probe, Reclosing, case_cct, critical_clearing_time,
};
pub use certify::{CertificateSummary, MachineCertificateSummary, certify};
pub use modes::{ModalAnalysis, Mode, Participation, case_modes, modes};
pub use run::{
    Prepared, Run, controls, design, ideal_valve_options, prepare, run_setup, simulate_case,
    simulate_case_from, verdict_check,
};
pub use sampling::{
    HeldInput, SampledModes, SamplingBound, case_sampled_modes, case_sampling_bounds, sampled_modes,
    sampling_bound,
};
pub use screen::{Screen, ScreenError, ScreenOptions, Screening};
pub use sweep::{Cell, CellOutcome, Metric, Parameter, Sweep, SweepResult};
pub use valve_study::valve_study;

use std::path::PathBuf;

use thiserror::Error;

use crate::cases::CaseError;
use crate::certificate::CertificateError;
use crate::controllers::ControllerError;
use crate::design_file::DesignFileError;
use crate::plant::SimError;

/// Why an analysis could not be run.
#[derive(Debug, Error)]
pub enum AnalysisError {
    /// A bad scenario or sweep file (names the file, the key and the problem).
    #[error(transparent)]
    Case(#[from] CaseError),
    /// A bad design file.
    #[error(transparent)]
    DesignFile(#[from] DesignFileError),
    /// The design does not fit the scenario's machines.
    #[error("{}: `controller.design` ({design}): {source}", file.display())]
    Controller {
        file: PathBuf,
        design: String,
        source: ControllerError,
    },
    /// A simulation failed (solver, non-finite value, …).
    #[error("{}: {context}: {source}{hint}", file.display())]
    Simulation {
        file: PathBuf,
        context: String,
        source: Box<SimError>,
        /// The machine or the `[solver]` keys the failure is about (`run::simulation_hint`).
        hint: String,
    },
    /// The certificate could not be evaluated along a trace.
    #[error("{}: {context}: certificate: {source}", file.display())]
    Certificate {
        file: PathBuf,
        context: String,
        source: CertificateError,
    },
    /// The closed loop could not be linearized at its steady state ([`modes::modes`]).
    #[error("{}: {context}: linearization: {problem}", file.display())]
    Linearization {
        file: PathBuf,
        context: String,
        problem: String,
    },
    /// A bad CCT setting (command-line flag or `[cct]` key).
    #[error("CCT option `{option}`: {problem}")]
    CctOption { option: &'static str, problem: String },
    /// A sampling period the sampled-loop analysis cannot use ([`sampling::sampled_modes`]).
    #[error("sampling period {period} s: {problem}")]
    SamplingPeriod { period: f64, problem: String },
    #[error("cannot start a pool of {threads} worker thread(s): {message}")]
    ThreadPool { threads: usize, message: String },
    /// Stopped on request ([`Interrupt`]) before every contingency or cell was done.
    #[error("interrupted: {done} of {total} {unit} done")]
    Interrupted {
        done: usize,
        total: usize,
        unit: &'static str,
    },
}

/// A request to stop a screening or a sweep early (Ctrl-C in the Python bindings). It is
/// checked before each contingency or cell starts; those under way finish, and the
/// computation returns [`AnalysisError::Interrupted`] instead of a partial result.
#[derive(Debug, Default)]
pub struct Interrupt(std::sync::atomic::AtomicBool);

impl Interrupt {
    /// No request yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks the computation to stop (from any thread).
    pub fn request(&self) {
        self.0.store(true, std::sync::atomic::Ordering::Relaxed);
    }

    pub fn requested(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
}

/// `f` of every item, in order, on a pool of `threads` worker threads (`None`: one per core):
/// `progress` after each item, and none started once `interrupt` is requested (then
/// [`AnalysisError::Interrupted`], counting `unit`s). What screenings and sweeps share.
pub(crate) fn par_map_until<T: Sync, R: Send>(
    items: &[T],
    threads: Option<usize>,
    progress: &(dyn Fn() + Sync),
    interrupt: &Interrupt,
    unit: &'static str,
    f: impl Fn(&T) -> R + Sync,
) -> Result<Vec<R>, AnalysisError> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let n = threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| AnalysisError::ThreadPool {
            threads: n,
            message: e.to_string(),
        })?;
    let done = AtomicUsize::new(0);
    let out: Option<Vec<R>> = pool.install(|| {
        items
            .par_iter()
            .map(|item| {
                if interrupt.requested() {
                    return None;
                }
                let r = f(item);
                done.fetch_add(1, Ordering::Relaxed);
                progress();
                Some(r)
            })
            .collect()
    });
    out.ok_or_else(|| AnalysisError::Interrupted {
        done: done.into_inner(),
        total: items.len(),
        unit,
    })
}
