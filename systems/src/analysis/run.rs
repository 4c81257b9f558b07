//! One run of a scenario file: its study for a reading, the steady state, the controls of a
//! [`ControllerKind`], and the simulation with the file's solver settings. Every application
//! (the command-line tool, the paper's cases, CCTs, sweeps, studies) runs a scenario through
//! [`simulate_case`] or [`simulate_case_from`].

use std::borrow::Cow;
use std::time::Instant;

use super::AnalysisError;
use crate::cases::{Case, CaseError, ControllerKind, LineReading, Study};
use crate::controllers::{
    derived_controls, droop_controls, open_loop_controls, printed_excitation_controls, standard_controls,
    with_frequency_reference, with_voltage_loop,
};
use crate::design_file::DesignedLoop;
use crate::number::Num;
use crate::plant::{
    Evaluation, MachineControl, OperatingPoint, Plant, RunMetrics, SimError, SimOptions, SimResult,
    SolverFailure, ValveLimits, run_metrics, simulate_from,
};

/// The designed loop the scenario's derived controllers need: `controller.design` solved, or
/// `None` when no derived controller is among `kinds`.
pub fn design(case: &Case, kinds: &[ControllerKind]) -> Result<Option<DesignedLoop>, AnalysisError> {
    if !kinds.iter().any(|k| k.is_derived()) {
        return Ok(None);
    }
    Ok(Some(case.controller.design.design()?))
}

/// A case's study for one reading with its steady state.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub study: Study,
    pub op: OperatingPoint,
}

/// The study of `reading` and its steady state; an infeasible initialization names the file
/// and the set-point keys.
pub fn prepare(case: &Case, reading: LineReading) -> Result<Prepared, CaseError> {
    let study = case.study(reading)?;
    let op = case.initialize(&study)?;
    Ok(Prepared { study, op })
}

/// One [`MachineControl`] per machine for `kind`: the derived law of `design`, the design
/// file's printed law, the droop governor or the open loop, evaluated as the scenario says
/// ([`ControllerKind::evaluation`]). The scenario's loader has checked that `kind` fits it.
pub fn controls(
    case: &Case,
    prepared: &Prepared,
    kind: ControllerKind,
    design: Option<&DesignedLoop>,
) -> Result<Vec<MachineControl>, AnalysisError> {
    let (plant, op) = (&prepared.study.plant, &prepared.op);
    let evaluation = kind.law_evaluation(case.controller.evaluation);
    let controller_error = |source| AnalysisError::Controller {
        file: case.source.clone(),
        design: case.controller.design.source.display().to_string(),
        source,
    };
    match kind {
        ControllerKind::OpenLoop => Ok(open_loop_controls(plant)),
        ControllerKind::Standard => Ok(standard_controls(plant)),
        ControllerKind::Droop => Ok(droop_controls(op)),
        ControllerKind::Printed94 => {
            printed_excitation_controls(&case.controller.design, plant, op, evaluation)
                .map_err(controller_error)
        }
        ControllerKind::Derived | ControllerKind::DerivedIdeal => {
            let design = design.ok_or_else(|| {
                AnalysisError::Case(CaseError::Invalid {
                    file: case.source.clone(),
                    key: "controller.run".into(),
                    problem: "the derived law has no design".into(),
                })
            })?;
            let controls = derived_controls(design, plant, op, evaluation, case.controller.parameter_check)
                .map_err(controller_error)?;
            let controls = match case.controller.voltage_loop {
                Some(vl) => with_voltage_loop(controls, plant, op, vl).map_err(controller_error)?,
                None => controls,
            };
            match case.controller.frequency_reference {
                Some(t_f) => with_frequency_reference(controls, t_f).map_err(controller_error),
                None => Ok(controls),
            }
        }
    }
}

/// The plant and solver settings `kind` runs with: the scenario's, except for
/// [`ControllerKind::DerivedIdeal`], whose valves have no limit and whose solver settings are
/// [`ideal_valve_options`].
pub fn run_setup<'a>(
    case: &Case,
    prepared: &'a Prepared,
    kind: ControllerKind,
) -> Result<(Cow<'a, Plant>, SimOptions), AnalysisError> {
    let plant = &prepared.study.plant;
    if kind != ControllerKind::DerivedIdeal {
        return Ok((Cow::Borrowed(plant), case.options.clone()));
    }
    let unlimited = plant
        .with_machine_data(|m| m.valve_limits = ValveLimits::unlimited())
        .map_err(|e| {
            AnalysisError::Case(CaseError::Invalid {
                file: case.source.clone(),
                key: "machines".into(),
                problem: e.to_string(),
            })
        })?;
    Ok((Cow::Owned(unlimited), ideal_valve_options(&case.options)))
}

/// Solver settings for the unlimited continuous steam-valve loop: its fastest eigenvalue is
/// near −3e6 s⁻¹, so an explicit method runs at microsecond steps; the stiffness test would
/// (rightly) stop it, and a row per step would make a trace of millions of rows.
pub fn ideal_valve_options(base: &SimOptions) -> SimOptions {
    SimOptions {
        stiffness_check_interval: None,
        max_steps_per_segment: 20_000_000,
        record_interval: 1e-4,
        ..base.clone()
    }
}

/// A simulated run of a scenario.
#[derive(Debug, Clone)]
pub struct Run {
    pub reading: LineReading,
    pub controller: ControllerKind,
    /// How the law was evaluated; `None` for held inputs (droop, open loop).
    pub evaluation: Option<Evaluation>,
    /// Each machine's valve limits in this run.
    pub valve_limits: Vec<ValveLimits>,
    pub result: SimResult,
    pub metrics: RunMetrics,
    pub wall_time_s: f64,
}

/// `"reading single, controller derived"`: where a message comes from.
pub(crate) fn context(reading: LineReading, kind: ControllerKind) -> String {
    format!("reading {}, controller {}", reading.name(), kind.name())
}

/// What a failed simulation is about in the scenario's own terms: the machine by name and
/// key where the error names one by index, the `[solver]` keys that set a step budget or the
/// tolerances a solver failure ran into; empty otherwise.
pub(crate) fn simulation_hint(case: &Case, options: &SimOptions, e: &SimError) -> String {
    let machine = |k: usize| {
        case.machines.get(k).map_or_else(String::new, |m| {
            format!(" (machine #{k} is `{}`, `machines[{k}]`)", m.name)
        })
    };
    match e {
        SimError::NonFinite { machine: k, .. } | SimError::InvalidControl { machine: k, .. } => machine(*k),
        SimError::Solver {
            failure: SolverFailure::MaxSteps,
            ..
        } => format!(
            " (the budget is `solver.max_steps_per_segment` = {}; at `solver.max_step` = {} s, `solver.rtol` = {}, `solver.atol` = {})",
            options.max_steps_per_segment,
            Num(options.max_step),
            Num(options.rtol),
            Num(options.atol)
        ),
        SimError::Solver {
            failure: SolverFailure::StepSizeUnderflow,
            ..
        } => format!(
            " (the state changes faster than `solver.rtol` = {} and `solver.atol` = {} can follow: loosen them, or the controller drives a state to a singularity)",
            Num(options.rtol),
            Num(options.atol)
        ),
        _ => String::new(),
    }
}

/// Simulates the case's scenario for `prepared` with `kind` from its steady state, with the
/// file's solver settings (`record_trace` overrides whether a trace is kept).
pub fn simulate_case(
    case: &Case,
    prepared: &Prepared,
    kind: ControllerKind,
    design: Option<&DesignedLoop>,
    record_trace: bool,
) -> Result<Run, AnalysisError> {
    simulate_case_from(case, prepared, kind, design, &prepared.op.state, record_trace)
}

/// [`simulate_case`] from the state `x0` (e.g. the steady state nudged).
pub fn simulate_case_from(
    case: &Case,
    prepared: &Prepared,
    kind: ControllerKind,
    design: Option<&DesignedLoop>,
    x0: &[f64],
    record_trace: bool,
) -> Result<Run, AnalysisError> {
    let controls = controls(case, prepared, kind, design)?;
    let (plant, options) = run_setup(case, prepared, kind)?;
    let options = SimOptions {
        record_trace,
        ..options
    };
    let started = Instant::now();
    let result = simulate_from(
        &plant,
        &prepared.op,
        x0,
        &controls,
        &prepared.study.scenario,
        &options,
    )
    .map_err(|source| AnalysisError::Simulation {
        file: case.source.clone(),
        context: context(prepared.study.reading, kind),
        hint: simulation_hint(case, &options, &source),
        source: Box::new(source),
    })?;
    let wall_time_s = started.elapsed().as_secs_f64();
    let metrics = run_metrics(&result, &prepared.op, &case.metrics);
    Ok(Run {
        reading: prepared.study.reading,
        controller: kind,
        evaluation: kind.evaluation(case.controller.evaluation),
        valve_limits: plant.machines().iter().map(|m| m.valve_limits).collect(),
        result,
        metrics,
        wall_time_s,
    })
}

/// For a run with coarse solver tolerances (looser than
/// [`COARSE_TOLERANCE`](super::cct::COARSE_TOLERANCE)), the same run again at a hundredth of them,
/// and a warning when its verdict differs — held against lost, or another machine lost; `None`
/// for fine tolerances or an unchanged verdict.
pub fn verdict_check(
    case: &Case,
    prepared: &Prepared,
    run: &Run,
    design: Option<&DesignedLoop>,
) -> Result<Option<String>, AnalysisError> {
    let coarse = super::cct::COARSE_TOLERANCE;
    if !(case.options.rtol > coarse || case.options.atol > coarse) {
        return Ok(None);
    }
    let mut fine = case.clone();
    fine.options.rtol = (case.options.rtol / 100.0).max(crate::plant::RTOL_MIN);
    fine.options.atol = case.options.atol / 100.0;
    let again = simulate_case(&fine, prepared, run.controller, design, false)?;
    let machine = |r: &Run| r.metrics.lost_synchronism.map(|l| l.machine);
    let (a, b) = (machine(run), machine(&again));
    if a == b {
        return Ok(None);
    }
    let say = |v: Option<usize>| match v {
        None => "held".to_string(),
        Some(k) => format!("lost {}", case.machines[k].name),
    };
    Ok(Some(format!(
        "{}: the verdict `{}` at rtol {:e}, atol {:e} is `{}` at a hundredth of them: the tolerances are too coarse for this run",
        context(prepared.study.reading, run.controller),
        say(a),
        case.options.rtol,
        case.options.atol,
        say(b)
    )))
}
