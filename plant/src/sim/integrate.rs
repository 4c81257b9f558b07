//! One segment handed to an `ode_solvers` method.

use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, Dyn, OVector, U1};
use ode_solvers::dop_shared::IntegrationError;
use ode_solvers::{Dop853, Dopri5, OutputType};

use super::options::{SimOptions, Solver};
use super::segment::Segment;
use crate::error::SolverFailure;

pub(super) type SegmentEnd = (f64, Vec<f64>, ode_solvers::dop_shared::Stats);

/// Integrates one segment `[t0, t1]` from `x`.
///
/// A state of 5, 10, 15 or 20 entries (up to four paper machines, no law states) is integrated
/// in a fixed-size vector (on the stack), so the solver's vector arithmetic allocates nothing;
/// any other in a `DVector`. The arithmetic is the same element by element either way.
pub(super) fn integrate(
    seg: &mut Segment<'_>,
    t0: f64,
    t1: f64,
    x: &[f64],
    o: &SimOptions,
) -> Result<SegmentEnd, (f64, SolverFailure)> {
    match x.len() {
        5 => integrate_in(seg, t0, t1, x, o, Const::<5>),
        10 => integrate_in(seg, t0, t1, x, o, Const::<10>),
        15 => integrate_in(seg, t0, t1, x, o, Const::<15>),
        20 => integrate_in(seg, t0, t1, x, o, Const::<20>),
        n => integrate_in(seg, t0, t1, x, o, Dyn(n)),
    }
}

/// The most memory (bytes) the solver's record of one stretch of steps may hold: `ode_solvers`
/// keeps every accepted step of a call, so a segment of more steps than fit is integrated in
/// stretches of [`stretch_steps`], each started from the last one's final state and step.
pub const STRETCH_BYTES: usize = 64 << 20;

/// Steps per stretch for a state of `n` entries (at least 1000).
pub fn stretch_steps(n: usize) -> u32 {
    // A step is recorded as its time and its state (a heap vector above four machines).
    let step = 8 + 8 * n + if n > 20 { 24 } else { 0 };
    u32::try_from((STRETCH_BYTES / step).max(1000)).unwrap_or(u32::MAX)
}

/// [`integrate`] in vectors of dimension `dim` (`x.len()`): stretch after stretch of at
/// most [`stretch_steps`] steps, the budget `max_steps_per_segment` over the whole segment.
/// A segment that fits in one stretch (every shipped run) is one solver call, as it always
/// was; a longer one resumes from the last accepted step with the step size the solver had
/// reached, so only the step-size controller's memory of the previous error is lost.
fn integrate_in<D: Dim>(
    seg: &mut Segment<'_>,
    t0: f64,
    t1: f64,
    x: &[f64],
    o: &SimOptions,
    dim: D,
) -> Result<SegmentEnd, (f64, SolverFailure)>
where
    DefaultAllocator: Allocator<D>,
{
    let stretch = stretch_steps(x.len());
    let mut total = no_stats();
    let (mut t, mut y, mut h) = (t0, x.to_vec(), 0.0);
    loop {
        let budget = o.max_steps_per_segment - total.accepted_steps.min(o.max_steps_per_segment);
        let n_max = budget.min(stretch);
        match stretch_in(seg, t, t1, &y, h, n_max, o, dim) {
            Ok((t_end, y_end, stats)) => {
                add(&mut total, &stats);
                return Ok((t_end, y_end, total));
            }
            Err(Stretch::Failed(at, failure)) => return Err((at, failure)),
            Err(Stretch::Full {
                t: t_last,
                y: y_last,
                h: h_last,
                stats,
            }) => {
                add(&mut total, &stats);
                if n_max == budget || t_last <= t {
                    return Err((t_last, SolverFailure::MaxSteps));
                }
                (t, y, h) = (t_last, y_last, h_last);
            }
        }
    }
}

fn no_stats() -> ode_solvers::dop_shared::Stats {
    ode_solvers::dop_shared::Stats {
        num_eval: 0,
        accepted_steps: 0,
        rejected_steps: 0,
    }
}

fn add(total: &mut ode_solvers::dop_shared::Stats, s: &ode_solvers::dop_shared::Stats) {
    total.num_eval += s.num_eval;
    total.accepted_steps += s.accepted_steps;
    total.rejected_steps += s.rejected_steps;
}

/// How a stretch ended short of its end time.
enum Stretch {
    /// The stretch's step budget ran out at `(t, y)`, the last step `h` long.
    Full {
        t: f64,
        y: Vec<f64>,
        h: f64,
        stats: ode_solvers::dop_shared::Stats,
    },
    Failed(f64, SolverFailure),
}

/// One solver call over `[t0, t1]` from `x` with initial step `h0` (0: the solver's own
/// choice) and at most `n_max` steps.
#[allow(clippy::too_many_arguments)]
fn stretch_in<D: Dim>(
    seg: &mut Segment<'_>,
    t0: f64,
    t1: f64,
    x: &[f64],
    h0: f64,
    n_max: u32,
    o: &SimOptions,
    dim: D,
) -> Result<SegmentEnd, Stretch>
where
    DefaultAllocator: Allocator<D>,
{
    let y0 = OVector::<f64, D>::from_column_slice_generic(dim, U1, x);
    let evaluations_before = seg.evaluations.get();
    let h_max = o.max_step.min(t1 - t0);
    let n_stiff = o.stiffness_check_interval.unwrap_or(u32::MAX);
    // Each method with its own default step-size controller (ode_solvers' defaults).
    macro_rules! run {
        ($stepper:expr) => {{
            let mut stepper = $stepper;
            let outcome = stepper.integrate();
            let xs = stepper.x_out();
            let t_last = xs.last().copied().unwrap_or(t0);
            let y_last = stepper
                .y_out()
                .last()
                .map(|y| y.as_slice().to_vec())
                .unwrap_or_else(|| x.to_vec());
            match outcome {
                Ok(stats) => (t_last, y_last, stats),
                Err(IntegrationError::MaxNumStepReached { n_step, .. }) => {
                    let h = match xs.len() {
                        0 | 1 => 0.0,
                        k => xs[k - 1] - xs[k - 2],
                    };
                    // The solver returns no statistics with the error: the accepted steps are
                    // its record (the initial point and one per step), the rest were rejected.
                    let accepted = u32::try_from(xs.len().saturating_sub(1)).unwrap_or(u32::MAX);
                    let mut stats = no_stats();
                    stats.accepted_steps = accepted;
                    stats.rejected_steps = n_step.saturating_sub(accepted);
                    stats.num_eval =
                        u32::try_from(seg.evaluations.get() - evaluations_before).unwrap_or(u32::MAX);
                    return Err(Stretch::Full {
                        t: t_last,
                        y: y_last,
                        h,
                        stats,
                    });
                }
                Err(IntegrationError::StepSizeUnderflow { x }) => {
                    return Err(Stretch::Failed(x, SolverFailure::StepSizeUnderflow));
                }
                Err(IntegrationError::StiffnessDetected { x }) => {
                    return Err(Stretch::Failed(x, SolverFailure::Stiff));
                }
            }
        }};
    }
    let (t_last, y_last, stats) = match o.solver {
        Solver::Dopri5 => run!(Dopri5::from_param(
            &mut *seg,
            t0,
            t1,
            t1 - t0,
            y0,
            o.rtol,
            o.atol,
            0.9,
            0.04,
            0.2,
            10.0,
            h_max,
            h0,
            n_max,
            n_stiff,
            OutputType::Sparse,
        )),
        Solver::Dop853 => run!(Dop853::from_param(
            &mut *seg,
            t0,
            t1,
            t1 - t0,
            y0,
            o.rtol,
            o.atol,
            0.9,
            0.0,
            0.333,
            6.0,
            h_max,
            h0,
            n_max,
            n_stiff,
            OutputType::Sparse,
        )),
    };
    // A completed segment ends exactly at t1 (the solver's last step is t1 − t, which may
    // land one ulp off); an early stop keeps the solver's time.
    let t_end = if seg.sync.lost.is_some() || seg.valve_overshoot {
        t_last
    } else {
        t1
    };
    Ok((t_end, y_last, stats))
}
