//! Initialization by Newton from (P_m, V_t): the paper's angles and an exact equilibrium.

use systems::cases::{LineReading, paper_case};
use systems::plant::{
    ConstantCommand, Evaluation, InitError, MachineControl, MachineState, Setpoint, closed_loop_derivative,
};

fn angles_deg(k: usize) -> (Vec<f64>, Vec<f64>) {
    let case = paper_case(k).unwrap();
    let study = case.study(LineReading::Single).unwrap();
    let op = study.plant.initialize(&study.setpoints).unwrap();
    let computed = op.machines.iter().map(|m| m.delta0.to_degrees()).collect();
    let printed = case.printed_delta0_deg.iter().map(|d| d.unwrap()).collect();
    (computed, printed)
}

/// docs/plant.md §3: the convention (δ of E'_q w.r.t. the infinite bus, V_t behind x'_d)
/// reproduces case 3 to 0.01° and case 2 within the rounding of its printed P_m, V_t.
#[test]
fn paper_angles_come_back_out() {
    let (c3, p3) = angles_deg(3);
    for (c, p) in c3.iter().zip(&p3) {
        assert!((c - p).abs() < 0.02, "case 3: computed {c:.4}°, printed {p}°");
    }
    let (c2, p2) = angles_deg(2);
    for (c, p) in c2.iter().zip(&p2) {
        assert!((c - p).abs() < 0.1, "case 2: computed {c:.4}°, printed {p}°");
    }
    // Case 1's printed triples are slightly inconsistent (docs/theory.md §6): 0.3–0.5°.
    let (c1, p1) = angles_deg(1);
    for (c, p) in c1.iter().zip(&p1) {
        assert!((c - p).abs() < 0.6, "case 1: computed {c:.4}°, printed {p}°");
    }
}

/// At the initial state every derivative vanishes: open loop (constant E_f, constant P_m)
/// and with the governor at its equilibrium command, saturation on and off, every case.
#[test]
fn initial_state_is_an_equilibrium() {
    for k in 1..=5 {
        let case = paper_case(k).unwrap();
        for saturation in [true, false] {
            let study = case.study(LineReading::Double).unwrap();
            let plant = study.plant.with_saturation(saturation);
            let op = plant.initialize(&study.setpoints).unwrap();
            assert!(op.residual <= 1e-12);
            let net = plant.reduce_intact().unwrap();
            let d = vec![0.0; plant.n_machines()];
            let mut dx = vec![0.0; plant.n_states()];
            let open: Vec<_> = (0..2).map(|_| MachineControl::open_loop()).collect();
            closed_loop_derivative(&plant, &net, &op, &open, &d, 0.0, &op.state, &mut dx).unwrap();
            let worst = dx.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert!(worst < 1e-10, "case {k} sat {saturation}: max |x'| = {worst:e}");
            // Case 1 (P_m10 = 1.10, K_m = 1) needs X_e0 = 1.1: beyond a fully open valve
            // (0 ≤ X_e ≤ 1), so its turbine cannot sit in equilibrium under a governor.
            let valve_ok =
                op.machines.iter().zip(plant.machines()).all(|(m, data)| {
                    (data.valve_limits.x_e_min..=data.valve_limits.x_e_max).contains(&m.x_e0)
                });
            assert_eq!(valve_ok, k != 1, "case {k}");
            if !valve_ok {
                continue;
            }
            let governed: Vec<_> = op
                .machines
                .iter()
                .map(|m| {
                    MachineControl::steam_valve(Box::new(ConstantCommand(m.p_c0)), Evaluation::Continuous)
                })
                .collect();
            closed_loop_derivative(&plant, &net, &op, &governed, &d, 0.0, &op.state, &mut dx).unwrap();
            let worst = dx.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert!(worst < 1e-10, "case {k} governed: max |x'| = {worst:e}");
        }
    }
}

/// The steady-state relations of §3, checked term by term.
#[test]
fn steady_state_relations() {
    let case = paper_case(2).unwrap();
    let study = case.study(LineReading::Single).unwrap();
    let op = study.plant.initialize(&study.setpoints).unwrap();
    for (i, (m, data)) in op.machines.iter().zip(study.plant.machines()).enumerate() {
        let s = MachineState::read(&op.state, i);
        assert_eq!(s.omega, 0.0);
        assert!((m.p_e0 - study.setpoints[i].p_m).abs() < 1e-12);
        assert!((m.v_t0 - study.setpoints[i].v_t).abs() < 1e-12);
        let sat = data.saturation.unwrap();
        let e_q0 = m.e_q_prime0 + (data.x_d - data.x_d_prime) * m.i_d0;
        assert!((m.e_q0 - e_q0).abs() < 1e-14);
        let b_over_a = sat.b() / sat.a();
        assert!((m.e_f0 - (e_q0 + b_over_a * m.e_q_prime0.powf(sat.n()))).abs() < 1e-12);
        assert!((m.x_e0 - m.p_m0 / data.k_m).abs() < 1e-15);
        assert!((m.p_c0 - m.x_e0).abs() < 1e-15);
        // Over-excited generators deliver reactive power: Q_e = E'_q I_d > 0.
        assert!(m.q_e0 > 0.0 && (m.q_e0 - m.e_q_prime0 * m.i_d0).abs() < 1e-12);
    }
}

/// No steady state: an error that says so, never a garbage operating point.
#[test]
fn infeasible_setpoints_are_typed_errors() {
    let case = paper_case(3).unwrap();
    let study = case.study(LineReading::Single).unwrap();
    let too_much = [Setpoint { p_m: 4.0, v_t: 1.0 }, Setpoint { p_m: 4.0, v_t: 1.0 }];
    let err = study.plant.initialize(&too_much).unwrap_err();
    assert!(
        matches!(
            err,
            InitError::NoConvergence { .. }
                | InitError::Infeasible { .. }
                | InitError::SingularJacobian { .. }
        ),
        "{err:?}"
    );
    let err = study.plant.initialize(&too_much[..1]).unwrap_err();
    assert_eq!(err, InitError::SetpointCount { expected: 2, got: 1 });
    // A high voltage at a heavy load needs more field voltage than the limit 6 allows.
    let high = [Setpoint { p_m: 1.5, v_t: 1.6 }, Setpoint { p_m: 1.5, v_t: 1.6 }];
    match study.plant.initialize(&high) {
        Err(InitError::Infeasible { problem, .. }) => assert!(problem.contains("E_f0"), "{problem}"),
        other => panic!("expected an infeasible field voltage, got {other:?}"),
    }
}
