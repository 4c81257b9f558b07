//! One run of a scenario file: its study for a reading, the steady state, the controls of a
//! [`ControllerKind`], and the simulation with the file's solver settings.

use std::path::PathBuf;
use std::time::Instant;

use pgdsl::Designed;

use super::AnalysisError;
use crate::cases::{Case, CaseError, ControlLoop, ControllerKind, LineReading, Study, paper};
use crate::controllers::{excitation_controls, steam_valve_controls};
use crate::design_file::{DesignFile, PAPER_EXCITATION, PAPER_STEAM_VALVE};
use crate::models::{Excitation, SteamValve};
use crate::plant::{
    ConstantCommand, Evaluation, ExcitationAdapter, MachineControl, OperatingPoint, RunMetrics, SimOptions,
    SimResult, linear_excitation_law, run_metrics, simulate,
};

/// The solved design of a scenario's derived law (only the case's loop is designed).
#[derive(Debug, Clone, Default)]
pub struct Designs {
    pub excitation: Option<Designed<Excitation>>,
    pub steam_valve: Option<Designed<SteamValve>>,
    /// The design file it came from (for messages).
    pub source: Option<PathBuf>,
}

impl Designs {
    /// The design file of a case's derived law: `controller.design`, or the paper's design of
    /// the case's loop (`data/design/`).
    pub fn design_file(case: &Case) -> Result<DesignFile, AnalysisError> {
        Ok(match (&case.controller.design, case.control_loop) {
            (Some(path), _) => DesignFile::load(path)?,
            (None, ControlLoop::Excitation) => PAPER_EXCITATION.load()?,
            (None, ControlLoop::SteamValve) => PAPER_STEAM_VALVE.load()?,
        })
    }

    /// The design `kinds` need on `case`: nothing unless [`ControllerKind::Derived`] is among
    /// them.
    pub fn load(case: &Case, kinds: &[ControllerKind]) -> Result<Self, AnalysisError> {
        if !kinds.contains(&ControllerKind::Derived) {
            return Ok(Self::default());
        }
        Self::from_file(case, &Self::design_file(case)?)
    }

    /// Designs the case's loop from `file` (e.g. with edited design constants).
    pub fn from_file(case: &Case, file: &DesignFile) -> Result<Self, AnalysisError> {
        let mut d = Self {
            source: Some(file.source.clone()),
            ..Self::default()
        };
        match case.control_loop {
            ControlLoop::Excitation => d.excitation = Some(file.interconnect::<Excitation>()?),
            ControlLoop::SteamValve => d.steam_valve = Some(file.interconnect::<SteamValve>()?),
        }
        Ok(d)
    }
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

/// One [`MachineControl`] per machine for `kind`: the derived law of the case's loop (from
/// `designs`), the printed (94), the droop governor or the open loop. Laws are evaluated as
/// `case.controller.evaluation`.
pub fn controls(
    case: &Case,
    prepared: &Prepared,
    kind: ControllerKind,
    designs: &Designs,
) -> Result<Vec<MachineControl>, AnalysisError> {
    let (plant, op) = (&prepared.study.plant, &prepared.op);
    let invalid = |key: String, problem: String| CaseError::Invalid {
        file: case.source.clone(),
        key,
        problem,
    };
    if let Some(problem) = kind.unsupported(case.control_loop, plant.n_machines()) {
        return Err(invalid("controller.run".into(), problem).into());
    }
    let governed = case.control_loop == ControlLoop::SteamValve && kind != ControllerKind::OpenLoop;
    if governed {
        // The turbine starts in equilibrium: the valve's steady opening and command must lie
        // inside its limits, or the run would start on a stop.
        for (k, (m, m0)) in plant.machines().iter().zip(&op.machines).enumerate() {
            let lim = &m.valve_limits;
            if !(lim.x_e_min..=lim.x_e_max).contains(&m0.x_e0)
                || !(lim.p_c_min..=lim.p_c_max).contains(&m0.p_c0)
            {
                return Err(invalid(
                    format!("machines[{k}].p_m"),
                    format!(
                        "infeasible initialization of `{}`: the steady valve opening X_e0 = P_m0/K_m = {:.4} (command P_c0 = {:.4}) lies outside the valve limits x_e = [{}, {}], p_c = [{}, {}]",
                        m.name, m0.x_e0, m0.p_c0, lim.x_e_min, lim.x_e_max, lim.p_c_min, lim.p_c_max
                    ),
                )
                .into());
            }
        }
    }
    let evaluation = case.controller.evaluation;
    let controller_error = |source| AnalysisError::Controller {
        file: case.source.clone(),
        design: designs
            .source
            .as_ref()
            .map_or_else(|| "no design".into(), |p| p.display().to_string()),
        source,
    };
    let missing = || {
        AnalysisError::Case(invalid(
            "controller.run".into(),
            "the derived law has no design".into(),
        ))
    };
    match kind {
        ControllerKind::OpenLoop => Ok(plant
            .machines()
            .iter()
            .map(|_| MachineControl::open_loop())
            .collect()),
        ControllerKind::Derived => match case.control_loop {
            ControlLoop::Excitation => {
                let design = designs.excitation.as_ref().ok_or_else(missing)?;
                excitation_controls(design, plant, op, evaluation, case.controller.parameter_check)
                    .map_err(controller_error)
            }
            ControlLoop::SteamValve => {
                let design = designs.steam_valve.as_ref().ok_or_else(missing)?;
                steam_valve_controls(design, plant, op, evaluation, case.controller.parameter_check)
                    .map_err(controller_error)
            }
        },
        ControllerKind::Printed94 => Ok(plant
            .machines()
            .iter()
            .zip(&op.machines)
            .zip(paper::printed_excitation_gains_94().iter().copied())
            .map(|((m, m0), g)| {
                let adapter = ExcitationAdapter::new(linear_excitation_law(g), m, m0);
                MachineControl::excitation(Box::new(adapter), evaluation)
            })
            .collect()),
        ControllerKind::Droop => Ok(op
            .machines
            .iter()
            .map(|m0| MachineControl::steam_valve(Box::new(ConstantCommand(m0.p_c0)), Evaluation::Continuous))
            .collect()),
    }
}

/// A simulated run of a scenario.
#[derive(Debug, Clone)]
pub struct Run {
    pub reading: LineReading,
    pub controller: ControllerKind,
    pub result: SimResult,
    pub metrics: RunMetrics,
    pub wall_time_s: f64,
}

/// `"reading single, controller derived"`: where a message comes from.
pub(crate) fn context(reading: LineReading, kind: ControllerKind) -> String {
    format!("reading {}, controller {}", reading.name(), kind.name())
}

/// Simulates the case's scenario for `prepared` with `kind`, with the file's solver settings
/// (`record_trace` overrides whether a trace is kept).
pub fn simulate_case(
    case: &Case,
    prepared: &Prepared,
    kind: ControllerKind,
    designs: &Designs,
    record_trace: bool,
) -> Result<Run, AnalysisError> {
    let controls = controls(case, prepared, kind, designs)?;
    let options = SimOptions {
        record_trace,
        ..case.options.clone()
    };
    let started = Instant::now();
    let result = simulate(
        &prepared.study.plant,
        &prepared.op,
        &controls,
        &prepared.study.scenario,
        &options,
    )
    .map_err(|source| AnalysisError::Simulation {
        file: case.source.clone(),
        context: context(prepared.study.reading, kind),
        source,
    })?;
    let wall_time_s = started.elapsed().as_secs_f64();
    let metrics = run_metrics(&result, &prepared.op, &case.metrics);
    Ok(Run {
        reading: prepared.study.reading,
        controller: kind,
        result,
        metrics,
        wall_time_s,
    })
}
