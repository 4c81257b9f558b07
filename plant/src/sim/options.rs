//! Solver and stopping settings of a simulation.

use crate::error::SimError;
use crate::number::Num;

/// Which explicit Runge–Kutta method of `ode_solvers` integrates each segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Solver {
    /// Dormand–Prince 5(4).
    #[default]
    Dopri5,
    /// Dormand–Prince 8(5,3).
    Dop853,
}

/// Simulation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    pub solver: Solver,
    /// Relative and absolute local error tolerances.
    pub rtol: f64,
    pub atol: f64,
    /// Largest step (s); also bounds the spacing of recorded trace points.
    pub max_step: f64,
    /// Step budget of one segment (between two switching instants).
    pub max_steps_per_segment: u32,
    /// Run the solver's stiffness test every this many accepted steps; `None` disables it.
    pub stiffness_check_interval: Option<u32>,
    /// Loss of synchronism when any `|δ_i − δ_i0|` exceeds this (degrees); without an
    /// infinite bus, any `|(δ_i − δ_COI) − (δ_i0 − δ_COI0)|`.
    pub sync_loss_threshold_deg: f64,
    /// Record a trace (off for bisection searches that only need the verdict).
    pub record_trace: bool,
    /// Smallest spacing (s) of the trace rows recorded at accepted steps; 0 records every
    /// step. Segment starts are always recorded. For runs at microsecond steps (a stiff
    /// continuous controller), so that the trace does not hold millions of rows.
    pub record_interval: f64,
    /// Switching instants closer than this (s) are merged into one segment boundary.
    pub boundary_merge_tol: f64,
    /// The most memory (bytes) a trace may hold: a run with more points keeps a thinned
    /// trace (every other row dropped, the spacing doubled, as often as needed), and says so
    /// ([`crate::Trace::min_spacing`]); the metrics still see every point.
    pub max_trace_bytes: usize,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            solver: Solver::Dopri5,
            rtol: 1e-8,
            atol: 1e-10,
            max_step: 5e-3,
            max_steps_per_segment: 500_000,
            stiffness_check_interval: Some(1000),
            sync_loss_threshold_deg: 180.0,
            record_trace: true,
            record_interval: 0.0,
            boundary_merge_tol: 1e-9,
            max_trace_bytes: 512 << 20,
        }
    }
}

/// Tightest relative tolerance: about 50 ulps of 1; below it the local error test cannot be
/// met in f64 arithmetic and the step size underflows.
pub const RTOL_MIN: f64 = 1e-14;
/// Loosest relative tolerance: above it not one digit of the state is controlled.
pub const RTOL_MAX: f64 = 0.1;
/// Loosest absolute tolerance: the states are angles (rad), speeds (rad/s) and p.u.
/// quantities of order 1, so a larger tolerance controls nothing.
pub const ATOL_MAX: f64 = 1.0;
/// The largest loss-of-synchronism threshold (degrees) a scenario file may set: a machine
/// that has drifted a full turn from its initial angle has slipped a pole, whatever the
/// threshold; a larger one would count pole slips as "held". [`SimOptions::validate`] only
/// asks for a positive threshold, so that a program can switch the test off on purpose (a
/// huge value); the case loader holds files to this bound.
pub const SYNC_LOSS_THRESHOLD_MAX_DEG: f64 = 360.0;
/// The largest step budget of one segment: 10⁸ steps already take minutes; a larger budget
/// only delays the "too many steps" of a run that cannot be integrated.
pub const MAX_STEPS_PER_SEGMENT_MAX: u32 = 100_000_000;

impl SimOptions {
    /// The most rows a trace of `n` machines and `n_law_states` law states may hold within
    /// [`SimOptions::max_trace_bytes`] (at least 64).
    pub fn trace_rows(&self, n: usize, n_law_states: usize) -> usize {
        (self.max_trace_bytes / crate::trace::row_bytes(n, n_law_states)).max(64)
    }

    /// Checks every setting against its range (see the constants above); an error names the
    /// option.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |option, problem: String| Err(SimError::InvalidOption { option, problem });
        if !(self.rtol.is_finite() && (RTOL_MIN..=RTOL_MAX).contains(&self.rtol)) {
            return bad(
                "rtol",
                format!(
                    "must lie in [{}, {}], got {}",
                    Num(RTOL_MIN),
                    Num(RTOL_MAX),
                    Num(self.rtol)
                ),
            );
        }
        if !(self.atol.is_finite() && self.atol > 0.0 && self.atol <= ATOL_MAX) {
            return bad(
                "atol",
                format!("must lie in (0, {}], got {}", Num(ATOL_MAX), Num(self.atol)),
            );
        }
        if !(self.max_step.is_finite() && self.max_step > 0.0) {
            return bad(
                "max_step",
                format!("must be positive, got {}", Num(self.max_step)),
            );
        }
        if !(1..=MAX_STEPS_PER_SEGMENT_MAX).contains(&self.max_steps_per_segment) {
            return bad(
                "max_steps_per_segment",
                format!(
                    "must lie in 1..={MAX_STEPS_PER_SEGMENT_MAX}, got {}",
                    self.max_steps_per_segment
                ),
            );
        }
        if self.stiffness_check_interval == Some(0) {
            return bad("stiffness_check_interval", "must be at least 1 (or None)".into());
        }
        let threshold = self.sync_loss_threshold_deg;
        if !(threshold.is_finite() && threshold > 0.0) {
            return bad(
                "sync_loss_threshold_deg",
                format!("must be positive, got {}", Num(threshold)),
            );
        }
        if !(self.record_interval.is_finite() && self.record_interval >= 0.0) {
            return bad(
                "record_interval",
                format!("must be ≥ 0, got {}", Num(self.record_interval)),
            );
        }
        if !(self.boundary_merge_tol.is_finite() && self.boundary_merge_tol >= 0.0) {
            return bad(
                "boundary_merge_tol",
                format!("must be ≥ 0, got {}", Num(self.boundary_merge_tol)),
            );
        }
        Ok(())
    }
}
