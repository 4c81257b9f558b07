//! Solver and stopping settings of a simulation.

use crate::plant::error::SimError;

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
        }
    }
}

impl SimOptions {
    pub(crate) fn validate(&self) -> Result<(), SimError> {
        let bad = |option, problem: String| Err(SimError::InvalidOption { option, problem });
        if !(self.rtol.is_finite() && self.rtol > 0.0) {
            return bad("rtol", format!("must be positive, got {}", self.rtol));
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return bad("atol", format!("must be positive, got {}", self.atol));
        }
        if !(self.max_step.is_finite() && self.max_step > 0.0) {
            return bad("max_step", format!("must be positive, got {}", self.max_step));
        }
        if self.max_steps_per_segment == 0 {
            return bad("max_steps_per_segment", "must be at least 1".into());
        }
        if self.stiffness_check_interval == Some(0) {
            return bad("stiffness_check_interval", "must be at least 1 (or None)".into());
        }
        if !(self.sync_loss_threshold_deg.is_finite() && self.sync_loss_threshold_deg > 0.0) {
            return bad(
                "sync_loss_threshold_deg",
                format!("must be positive, got {}", self.sync_loss_threshold_deg),
            );
        }
        if !(self.record_interval.is_finite() && self.record_interval >= 0.0) {
            return bad(
                "record_interval",
                format!("must be ≥ 0, got {}", self.record_interval),
            );
        }
        if !(self.boundary_merge_tol.is_finite() && self.boundary_merge_tol >= 0.0) {
            return bad(
                "boundary_merge_tol",
                format!("must be ≥ 0, got {}", self.boundary_merge_tol),
            );
        }
        Ok(())
    }
}
