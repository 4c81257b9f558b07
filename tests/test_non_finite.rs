//! The runtime contract on non-finite inputs (issue 12): the plant and the analysis layer
//! refuse a NaN or infinite state, operating point, disturbance or time with a typed error
//! that names the state and the machine, instead of integrating NaN.

use std::path::Path;

use systems::analysis::{AnalysisError, prepare, simulate_case_from};
use systems::cases::{Case, ControllerKind, LineReading};
use systems::plant::{MachineControl, SimError, SimOptions, closed_loop_derivative, simulate_from};

fn smib() -> Case {
    Case::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenarios/smib_classical.toml")).unwrap()
}

#[test]
fn a_nan_initial_state_is_refused_by_the_plant() {
    let case = smib();
    let p = prepare(&case, LineReading::Single).unwrap();
    let controls = [MachineControl::open_loop()];
    for (k, bad) in [(0, f64::NAN), (1, f64::INFINITY), (2, f64::NEG_INFINITY)] {
        let mut x0 = p.op.state.clone();
        x0[k] = bad;
        let e = simulate_from(
            &p.study.plant,
            &p.op,
            &x0,
            &controls,
            &p.study.scenario,
            &SimOptions::default(),
        )
        .unwrap_err();
        let SimError::NonFiniteInput { what, value } = &e else {
            panic!("{e:?}");
        };
        assert!(what.contains("of machine #0"), "{e}");
        assert!(value.is_nan() == bad.is_nan(), "{e}");
    }
}

#[test]
fn a_nan_operating_point_disturbance_or_time_is_refused_pointwise() {
    let case = smib();
    let p = prepare(&case, LineReading::Single).unwrap();
    let plant = &p.study.plant;
    let net = plant.reduce_intact().unwrap();
    let controls = [MachineControl::open_loop()];
    let x = p.op.state.clone();
    let mut dx = vec![0.0; x.len()];
    // The finite point is fine.
    closed_loop_derivative(plant, &net, &p.op, &controls, &[0.0], 0.0, &x, &mut dx).unwrap();
    let refused = |op: &systems::plant::OperatingPoint, d: &[f64], t: f64, x: &[f64]| {
        let mut dx = vec![0.0; x.len()];
        match closed_loop_derivative(plant, &net, op, &controls, d, t, x, &mut dx) {
            Err(SimError::NonFiniteInput { what, .. }) => what,
            other => panic!("{other:?}"),
        }
    };
    let mut op = p.op.clone();
    op.machines[0].e_f0 = f64::NAN;
    assert!(refused(&op, &[0.0], 0.0, &x).contains("e_f0"));
    assert!(refused(&p.op, &[f64::INFINITY], 0.0, &x).contains("disturbance"));
    assert!(refused(&p.op, &[0.0], f64::NAN, &x).contains("time"));
    let mut nan_x = x.clone();
    nan_x[1] = f64::NAN;
    assert!(refused(&p.op, &[0.0], 0.0, &nan_x).contains("state `omega`"));
}

#[test]
fn the_analysis_layer_reports_the_scenario_and_the_run() {
    let case = smib();
    let p = prepare(&case, LineReading::Single).unwrap();
    let mut x0 = p.op.state.clone();
    x0[0] = f64::NAN;
    let e = simulate_case_from(&case, &p, ControllerKind::OpenLoop, None, &x0, false).unwrap_err();
    assert!(
        matches!(&e, AnalysisError::Simulation { source, .. } if matches!(**source, SimError::NonFiniteInput { .. })),
        "{e:?}"
    );
    let message = e.to_string();
    assert!(message.contains("smib_classical.toml"), "{message}");
    assert!(message.contains("controller open_loop"), "{message}");
    assert!(message.contains("state `delta` of machine #0"), "{message}");
}
