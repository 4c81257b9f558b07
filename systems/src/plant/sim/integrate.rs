//! One segment handed to an `ode_solvers` method.

use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, Dyn, OVector, U1};
use ode_solvers::dop_shared::IntegrationError;
use ode_solvers::{Dop853, Dopri5, OutputType};

use super::options::{SimOptions, Solver};
use super::segment::Segment;
use crate::plant::error::SolverFailure;

pub(super) type SegmentEnd = (f64, Vec<f64>, ode_solvers::dop_shared::Stats);

/// Integrates one segment `[t0, t1]` from `x`.
///
/// A plant of up to four machines is integrated in a fixed-size vector (on the stack), so the
/// solver's vector arithmetic allocates nothing; a larger one in a `DVector`. The arithmetic
/// is the same element by element either way.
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

/// [`integrate`] in vectors of dimension `dim` (`x.len()`).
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
    let y0 = OVector::<f64, D>::from_column_slice_generic(dim, U1, x);
    let h_max = o.max_step.min(t1 - t0);
    let n_stiff = o.stiffness_check_interval.unwrap_or(u32::MAX);
    let n_max = o.max_steps_per_segment;
    let failure = |e: IntegrationError| match e {
        IntegrationError::MaxNumStepReached { x, .. } => (x, SolverFailure::MaxSteps),
        IntegrationError::StepSizeUnderflow { x } => (x, SolverFailure::StepSizeUnderflow),
        IntegrationError::StiffnessDetected { x } => (x, SolverFailure::Stiff),
    };
    // Each method with its own default step-size controller (ode_solvers' defaults).
    macro_rules! run {
        ($stepper:expr) => {{
            let mut stepper = $stepper;
            let stats = stepper.integrate().map_err(failure)?;
            let t_last = stepper.x_out().last().copied().unwrap_or(t0);
            let y_last = stepper
                .y_out()
                .last()
                .map(|y| y.as_slice().to_vec())
                .unwrap_or_else(|| x.to_vec());
            (t_last, y_last, stats)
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
            0.0,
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
            0.0,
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
