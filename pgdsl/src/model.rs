//! What a generated controller is to the runtime: a [`Model`] (the static
//! side: plan, then build from the solved design) and a [`Subsystem`] (the
//! evaluation side, object safe, used by [`crate::verify`]).

use crate::design::{Design, DesignError, ModelInfo, Plan};
use crate::domination::{Solution, SubsystemSolution};
use crate::weighting::Weighting;

/// The design values a generated controller reads: the Riccati solution `P`,
/// `Q`, the design constants and Σρ, as fixed-size arrays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains<const K: usize, const R: usize> {
    pub p: [[f64; K]; K],
    pub q: [[f64; K]; K],
    pub epsilon: f64,
    pub rho: f64,
    pub tau: f64,
    pub l: f64,
    pub sum_rho: f64,
    pub c: [f64; R],
}

/// A model declared with `backstepping!`.
pub trait Model: Sized + Subsystem {
    type Params: Copy;
    type Bounds: Clone;
    const INFO: ModelInfo;

    /// Checks one subsystem's parameters and design constants.
    fn plan(params: &Self::Params, design: &Design, bounds: &Self::Bounds) -> Result<Plan, DesignError>;

    /// The controller of one subsystem from the solved interconnection.
    fn from_solution(
        params: Self::Params,
        design: &Design,
        solution: &SubsystemSolution,
        sum_rho: f64,
    ) -> Result<Self, DesignError>;
}

/// The evaluation interface of a generated controller, on slices. The typed
/// methods of the generated struct (`control(&[f64; N])`, …) are the same
/// functions; this trait lets tools work with any model.
///
/// # Panics
///
/// Every method panics if a slice does not have the model's length (a
/// programming error, like an out-of-bounds index).
pub trait Subsystem {
    fn info(&self) -> &'static ModelInfo;
    /// The control u(x).
    fn control(&self, x: &[f64]) -> f64;
    /// ξ_m*(x) for m = 1..=r; m = r + 1 is the control.
    fn virtual_control(&self, m: usize, x: &[f64]) -> f64;
    /// ∂ξ_m*/∂x_m, m = 1..=r (κ + m − 1 entries).
    fn virtual_control_gradient(&self, m: usize, x: &[f64]) -> Vec<f64>;
    /// W(x) = φ(V0) + Σ ξ̃².
    fn storage(&self, x: &[f64]) -> f64;
    fn storage_gradient(&self, x: &[f64]) -> Vec<f64>;
    /// The right-hand side of the subsystem's dissipation inequality.
    fn dissipation_bound(&self, x: &[f64], d: f64, interconnection: f64) -> f64;
    /// The declared model with interconnection values and disturbance.
    fn dynamics(&self, x: &[f64], u: f64, interconnections: &[f64], d: f64) -> Vec<f64>;
    fn weighting(&self) -> Weighting;
}

/// An interconnection of controllers of one model, with its design data.
#[derive(Clone, Debug)]
pub struct Designed<M> {
    pub controllers: Vec<M>,
    pub plans: Vec<Plan>,
    pub solution: Solution,
}

/// Designs the decentralized controllers of `N` interconnected subsystems of
/// one model: plans, Riccati equations (39), the domination step, controllers.
pub fn interconnect<M: Model>(
    subsystems: &[(M::Params, Design, M::Bounds)],
) -> Result<Designed<M>, DesignError> {
    let plans = subsystems
        .iter()
        .map(|(p, d, b)| M::plan(p, d, b))
        .collect::<Result<Vec<_>, _>>()?;
    let solution = Solution::solve(&plans)?;
    let controllers = subsystems
        .iter()
        .zip(&solution.subsystems)
        .map(|((p, d, _), s)| M::from_solution(*p, d, s, solution.sum_rho))
        .collect::<Result<Vec<_>, _>>()?;
    for (i, controller) in controllers.iter().enumerate() {
        crate::origin::check_at_origin(i, controller)?;
    }
    Ok(Designed {
        controllers,
        plans,
        solution,
    })
}
