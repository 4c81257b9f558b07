//! Shared by the closed-loop tests: the paper's cases prepared, the derived controllers put
//! on them, and sampling the closed loop at a state.
#![allow(dead_code, unused_imports)]

pub use systems::cases::{Case, FaultPlace, LineReading, Study, paper_case};
pub use systems::controllers::{
    ControllerError, EXCITATION_EVALUATION, ParameterCheck, STEAM_VALVE_EVALUATION, derived_controls,
    paper_design, paper_excitation_design, paper_steam_valve_design,
};
pub use systems::design_file::ControlLoop;
pub use systems::plant::nalgebra::DMatrix;
pub use systems::plant::{
    Evaluation, FieldController, FieldInput, LocalMeasurement, MachineControl, MachineSample, MetricsOptions,
    OperatingPoint, Outcome, SimOptions, SimResult, StateVar, TurbineInput, ValveAdapter, ValveLimits,
    closed_loop_derivative, run_metrics, simulate, state_index,
};

pub const READINGS: [LineReading; 2] = [LineReading::Single, LineReading::Double];

/// A case's plant and scenario for one reading, initialized.
pub fn prepared(case: &Case, reading: LineReading) -> (Study, OperatingPoint) {
    let study = case.study(reading).unwrap();
    let op = study.plant.initialize(&study.setpoints).unwrap();
    (study, op)
}

pub fn run(study: &Study, op: &OperatingPoint, controls: &[MachineControl]) -> SimResult {
    simulate(
        &study.plant,
        op,
        controls,
        &study.scenario,
        &SimOptions::default(),
    )
    .unwrap()
}

pub fn derived_excitation(study: &Study, op: &OperatingPoint) -> Vec<MachineControl> {
    let design = paper_design(ControlLoop::Excitation).unwrap();
    derived_controls(
        &design,
        &study.plant,
        op,
        EXCITATION_EVALUATION,
        ParameterCheck::Exact,
    )
    .unwrap()
}

pub fn derived_steam_valve(
    study: &Study,
    op: &OperatingPoint,
    evaluation: Evaluation,
) -> Vec<MachineControl> {
    let design = paper_design(ControlLoop::SteamValve).unwrap();
    derived_controls(&design, &study.plant, op, evaluation, ParameterCheck::Exact).unwrap()
}

/// A perturbed state around the operating point, every machine and state moved.
pub fn perturbed(op: &OperatingPoint) -> Vec<f64> {
    let mut x = op.state.clone();
    for (k, v) in x.iter_mut().enumerate() {
        *v += 1e-3 * (1.0 + k as f64);
    }
    x
}

pub fn samples(
    study: &Study,
    op: &OperatingPoint,
    controls: &[MachineControl],
    x: &[f64],
) -> Vec<MachineSample> {
    let net = study.plant.reduce_intact().unwrap();
    let mut dx = vec![0.0; x.len()];
    closed_loop_derivative(&study.plant, &net, op, controls, &[0.3, 0.3], 0.2, x, &mut dx).unwrap()
}

pub fn measurement(t: f64, s: &MachineSample) -> LocalMeasurement {
    LocalMeasurement {
        t,
        delta: s.delta,
        omega: s.omega,
        p_e: s.p_e,
        q_e: s.q_e,
        i_d: s.i_d,
        i_q: s.i_q,
        p_m: s.p_m,
        x_e: s.x_e,
        v_t: s.v_t,
        e_q_prime: s.e_q_prime,
    }
}
