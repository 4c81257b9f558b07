//! Typed errors of the plant: each says what went wrong and where (which bus, line,
//! machine, parameter, time).

use thiserror::Error;

use crate::number::Num;

/// Bad network data or a topology that cannot be reduced.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum NetworkError {
    #[error("the network has no buses")]
    Empty,
    #[error("bus `{bus}`: {problem}")]
    InvalidBus { bus: String, problem: String },
    #[error("line `{line}`: {problem}")]
    InvalidLine { line: String, problem: String },
    #[error("unknown {what}")]
    UnknownBus { what: String },
    #[error("{fault}: {problem}")]
    InvalidFault { fault: String, problem: String },
    #[error("machine #{machine}: {problem}")]
    InvalidMachineBranch { machine: usize, problem: String },
    #[error(
        "Kron reduction failed: the admittance block of the {eliminated} eliminated node(s) is singular (network resonance or an ungrounded island)"
    )]
    SingularReduction { eliminated: usize },
}

/// A machine parameter outside its physical range.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("machine `{machine}`: parameter `{parameter}` = {}: {problem}", Num(*value))]
pub struct MachineError {
    pub machine: String,
    pub parameter: &'static str,
    pub value: f64,
    pub problem: &'static str,
}

/// A plant that cannot be assembled.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlantError {
    #[error("the plant has no machines")]
    NoMachines,
    #[error("ω0 must be positive and finite, got {}", Num(*.0))]
    InvalidOmega0(f64),
    #[error("machine `{machine}` is attached to bus index {bus}, which does not exist")]
    UnknownMachineBus { machine: String, bus: usize },
    #[error(transparent)]
    Machine(#[from] MachineError),
    #[error(transparent)]
    Network(#[from] NetworkError),
    #[error("expected {expected} generators (one per machine), got {got}")]
    GeneratorCount { expected: usize, got: usize },
    #[error("machine `{machine}`: {problem}")]
    Generator { machine: String, problem: String },
}

/// The steady state of Section 3 (docs/plant.md §3) cannot be found or is not admissible.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum InitError {
    #[error("expected {expected} set-points (one per machine), got {got}")]
    SetpointCount { expected: usize, got: usize },
    #[error("machine #{machine}: invalid set-point: {problem}")]
    InvalidSetpoint { machine: usize, problem: String },
    #[error(
        "Newton's method met a singular Jacobian at iteration {iteration} (no locally unique steady state)"
    )]
    SingularJacobian { iteration: usize },
    #[error(
        "Newton's method did not converge in {iterations} iterations (residual {residual:.3e}): no steady state for these (P_m, V_t) set-points"
    )]
    NoConvergence { iterations: usize, residual: f64 },
    #[error("machine #{machine}: the steady state is not admissible: {problem}")]
    Infeasible { machine: usize, problem: String },
    #[error(
        "the network has no infinite bus: (P_m, V_t) set-points fix no angle reference and over-determine the power balance; initialize from a power-flow solution (Plant::initialize_from_power_flow)"
    )]
    NoAngleReference,
    #[error(
        "machine #{machine}: its bus `{bus}` has no path to an infinite bus through the lines in service (its island: {}), so its angle has no reference",
        island.join(", ")
    )]
    Unconnected {
        machine: usize,
        bus: String,
        island: Vec<String>,
    },
    #[error(
        "machine #{machine}: the power flow does not match the plant's network: P_g = {p_given:.6} at the terminal bus, but the reduced network gives P_e = {p_network:.6} (loads must be the bus shunts of the plant's network)"
    )]
    PowerFlowMismatch {
        machine: usize,
        p_given: f64,
        p_network: f64,
    },
    #[error("prefault network: {0}")]
    Network(#[from] NetworkError),
    #[error(
        "library machines (GENROU, an exciter, …) have their steady state from a power flow: use Plant::initialize_from_power_flow"
    )]
    NeedsPowerFlow,
    #[error("machine #{machine} (`{name}`): no steady state: {source}")]
    Component {
        machine: usize,
        name: String,
        source: crate::components::ComponentError,
    },
}

/// Which quantity became non-finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    State(&'static str),
    /// A state of a library generator's slot (`exciter.vr`).
    SlotState(crate::generator::SlotState),
    /// A state of the field law itself (e.g. `zeta`, [`VoltageTrim`](crate::VoltageTrim)'s).
    LawState(&'static str),
    FieldCommand,
    ValveCommand,
}

impl std::fmt::Display for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Quantity::State(name) => write!(f, "state `{name}` (or its derivative)"),
            Quantity::SlotState(s) => write!(f, "state `{s}` (or its derivative)"),
            Quantity::LawState(s) => write!(f, "the field law's state `{s}` (or its derivative)"),
            Quantity::FieldCommand => write!(f, "field-voltage command E_f"),
            Quantity::ValveCommand => write!(f, "valve command P_c"),
        }
    }
}

/// Why the explicit solver gave up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverFailure {
    StepSizeUnderflow,
    MaxSteps,
    Stiff,
}

impl std::fmt::Display for SolverFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolverFailure::StepSizeUnderflow => write!(f, "step size underflow"),
            SolverFailure::MaxSteps => write!(f, "too many steps in one segment"),
            SolverFailure::Stiff => write!(
                f,
                "the problem is stiff for an explicit solver (a high-gain continuous controller? use sampled-data evaluation or limits)"
            ),
        }
    }
}

/// A simulation that cannot be run or could not be completed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    #[error("option `{option}`: {problem}")]
    InvalidOption { option: &'static str, problem: String },
    #[error("scenario: {problem}")]
    InvalidScenario { problem: String },
    #[error("event #{index} at t = {t} s: {problem}")]
    InvalidEvent { index: usize, t: f64, problem: String },
    #[error("expected {expected} machine controls, got {got}")]
    ControlCount { expected: usize, got: usize },
    #[error("machine #{machine}: {problem}")]
    InvalidControl { machine: usize, problem: String },
    #[error("expected an initial state of length {expected}, got {got}")]
    StateLength { expected: usize, got: usize },
    /// A state, disturbance, time or operating-point value given to the simulation is NaN or
    /// infinite (`what` names it and its machine).
    #[error("non-finite input: {what} = {value}")]
    NonFiniteInput { what: String, value: f64 },
    #[error("network at t = {t} s: {source}")]
    Network { t: f64, source: NetworkError },
    #[error("non-finite {quantity} of machine #{machine} at t = {t} s")]
    NonFinite {
        t: f64,
        machine: usize,
        quantity: Quantity,
    },
    #[error("solver failed at t = {t} s in segment [{segment_start}, {segment_end}] s: {failure}")]
    Solver {
        t: f64,
        segment_start: f64,
        segment_end: f64,
        failure: SolverFailure,
    },
}
