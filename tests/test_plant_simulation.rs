//! Segment-by-segment integration: exact switching instants, zero-order holds, limits,
//! loss of synchronism, typed errors.

use std::sync::{Arc, Mutex};

use systems::cases::{LineReading, paper_case};
use systems::plant::{
    BusId, Evaluation, EventAction, Fault, FieldController, FieldLimits, LineData, LineId, LocalMeasurement,
    MachineControl, MachineData, MetricsOptions, NetworkBuilder, OperatingPoint, Outcome, Plant, Quantity,
    Scenario, Setpoint, SimError, SimOptions, Solver, ValveController, ValveLimits, run_metrics, simulate,
};

const X_G: f64 = 0.3;
const X_L: f64 = 0.8;

fn smib(valve_limits: ValveLimits) -> (Plant, OperatingPoint, BusId, LineId) {
    let mut nb = NetworkBuilder::new();
    let bus = nb.add_bus("S").unwrap();
    let inf = nb.add_infinite_bus("inf", 1.0, 0.0).unwrap();
    let line = nb.add_line(LineData::reactance("a", bus, inf, X_L)).unwrap();
    nb.add_line(LineData::reactance("b", bus, inf, X_L)).unwrap();
    let machine = MachineData {
        name: "m".into(),
        bus,
        x_d: X_G,
        x_d_prime: X_G,
        x_t: 0.0,
        r_a: 0.0,
        x_ad: None,
        t_d0: 5.0,
        h: 4.0,
        d: 2.0,
        t_m: 0.3,
        t_e: 0.1,
        r: 0.05,
        k_m: 1.0,
        k_e: 1.0,
        k_c: 1.0,
        saturation: None,
        field_limits: FieldLimits::default(),
        valve_limits,
    };
    let plant = Plant::new(nb.build().unwrap(), vec![machine], 314.159).unwrap();
    let op = plant.initialize(&[Setpoint { p_m: 0.8, v_t: 1.0 }]).unwrap();
    (plant, op, bus, line)
}

/// Evaluations seen by a probing controller: (t, δ, E' = P_e/I_q, P_e).
type EvalLog = Arc<Mutex<Vec<(f64, f64, f64, f64)>>>;

/// Records every evaluation and returns a constant E_f.
struct Probe {
    e_f: f64,
    log: EvalLog,
}

impl FieldController for Probe {
    fn field_voltage(&self, m: &LocalMeasurement, _z: &[f64]) -> f64 {
        self.log
            .lock()
            .unwrap()
            .push((m.t, m.delta, m.p_e / m.i_q, m.p_e));
        self.e_f
    }
}

/// Every right-hand-side evaluation uses the network in force on its own segment: the
/// measured `P_e` matches the prefault formula strictly before the fault and the fault-on
/// formula strictly inside the fault: no solver stage straddles a switching time.
#[test]
fn no_stage_straddles_a_switching_time() {
    let (plant, op, bus, _) = smib(ValveLimits::default());
    let (t_on, t_off) = (0.1, 0.2);
    let mut sc = Scenario::new(0.5);
    let id = sc.add_fault(Fault::at_bus(bus));
    sc.at(t_on, EventAction::FaultOn(id));
    sc.at(t_off, EventAction::FaultOff(id));
    let log = Arc::new(Mutex::new(Vec::new()));
    let probe = Probe {
        e_f: op.machines[0].e_f0,
        log: log.clone(),
    };
    let controls = [MachineControl::excitation(
        Box::new(probe),
        Evaluation::Continuous,
    )];
    let run = simulate(&plant, &op, &controls, &sc, &SimOptions::default()).unwrap();
    assert!(run.is_stable());
    let log = log.lock().unwrap();
    let mut inside = 0;
    for &(t, delta, e, p_e) in log.iter() {
        let p_pre = e / (X_G + X_L / 2.0) * delta.sin();
        if t < t_on || t > t_off {
            assert!(
                (p_e - p_pre).abs() < 1e-12,
                "t = {t}: P_e = {p_e}, prefault {p_pre}"
            );
        } else if t > t_on && t < t_off {
            assert!(
                p_e.abs() < 1e-12,
                "t = {t}: bolted terminal fault must give P_e = 0, got {p_e}"
            );
            inside += 1;
        }
    }
    assert!(inside > 10);
    // The trace has both sides of each switching instant at exactly that time.
    for ts in [t_on, t_off] {
        let rows: Vec<usize> = (0..run.trace.len()).filter(|&k| run.trace.t[k] == ts).collect();
        assert!(rows.len() >= 2, "t = {ts} must be a segment boundary");
        let p = &run.trace.machines[0].p_e;
        assert!(
            (p[rows[0]] - p[*rows.last().unwrap()]).abs() > 0.1,
            "P_e jumps at {ts}"
        );
    }
}

/// A sampled controller is evaluated exactly at `k·T` and held: the applied E_f changes
/// only at sample instants.
#[test]
fn zero_order_hold_samples_on_the_grid() {
    let case = paper_case(2).unwrap();
    let study = case.study(LineReading::Double).unwrap();
    let op = study.plant.initialize(&study.setpoints).unwrap();
    let period = 0.01;
    let logs: Vec<_> = (0..2).map(|_| Arc::new(Mutex::new(Vec::new()))).collect();
    struct Wobble {
        e_f0: f64,
        log: EvalLog,
    }
    impl FieldController for Wobble {
        fn field_voltage(&self, m: &LocalMeasurement, _z: &[f64]) -> f64 {
            self.log.lock().unwrap().push((m.t, 0.0, 0.0, 0.0));
            self.e_f0 + 5.0 * m.omega
        }
    }
    let controls: Vec<_> = (0..2)
        .map(|i| {
            MachineControl::excitation(
                Box::new(Wobble {
                    e_f0: op.machines[i].e_f0,
                    log: logs[i].clone(),
                }),
                Evaluation::Sampled { period },
            )
        })
        .collect();
    let mut sc = study.scenario.clone();
    sc.horizon = 1.5;
    let run = simulate(&study.plant, &op, &controls, &sc, &SimOptions::default()).unwrap();
    for log in &logs {
        for &(t, ..) in log.lock().unwrap().iter() {
            let k = (t / period).round();
            assert!((t - k * period).abs() < 1e-12, "sample at {t} is off the grid");
        }
        assert_eq!(log.lock().unwrap().len(), 150, "samples at 0, 0.01, …, 1.49");
    }
    let tr = &run.trace;
    for k in 1..tr.len() {
        let changed = tr.machines[0].e_f[k] != tr.machines[0].e_f[k - 1];
        if changed {
            let t = tr.t[k];
            assert!(
                ((t / period).round() * period - t).abs() < 1e-12,
                "E_f changed at {t}"
            );
        }
    }
}

/// Losing synchronism stops the run and reports when and which machine; everything finite.
#[test]
fn loss_of_synchronism_is_reported() {
    let (plant, op, bus, _) = smib(ValveLimits::default());
    let mut sc = Scenario::new(5.0);
    let id = sc.add_fault(Fault::at_bus(bus));
    sc.at(0.1, EventAction::FaultOn(id));
    sc.at(0.6, EventAction::FaultOff(id));
    let run = simulate(
        &plant,
        &op,
        &[MachineControl::open_loop()],
        &sc,
        &SimOptions::default(),
    )
    .unwrap();
    match run.outcome {
        Outcome::LostSynchronism(l) => {
            assert_eq!(l.machine, 0);
            assert!(l.t > 0.1 && l.t < 5.0);
            assert!((l.threshold_deg - 180.0).abs() < 1e-12);
            assert!(run.t_final >= l.t && run.t_final < 5.0);
        }
        Outcome::Completed => panic!("a 0.5 s terminal fault must lose synchronism"),
    }
    assert!(run.final_state.iter().all(|v| v.is_finite()));
    assert!(run.trace.machines[0].delta_deg.iter().all(|v| v.is_finite()));
    let m = run_metrics(&run, &op, &MetricsOptions::default());
    assert!(!m.stable && !m.settled && m.settling_time.is_none());
}

/// A run without its trace keeps no summary: whether it settled is unknown, so it has no
/// settling time and is not `settled` (the empty fold over its machines used to read −∞,
/// "settled before the start"); with the trace the same run has one.
#[test]
fn a_run_without_its_trace_is_never_settled() {
    let (plant, op, _, line) = smib(ValveLimits::default());
    let mut sc = Scenario::new(5.0);
    sc.at(0.1, EventAction::OpenLine(line));
    for record_trace in [false, true] {
        let options = SimOptions {
            record_trace,
            ..SimOptions::default()
        };
        let run = simulate(&plant, &op, &[MachineControl::open_loop()], &sc, &options).unwrap();
        let m = run_metrics(&run, &op, &MetricsOptions::default());
        assert!(m.stable);
        match record_trace {
            false => assert!(!m.settled && m.settling_time.is_none(), "{:?}", m.settling_time),
            true => assert!(m.settling_time.is_some_and(|t| t.is_finite() && t > 0.1)),
        }
    }
}

/// A controller returning NaN is a typed error naming the machine and the quantity.
#[test]
fn non_finite_control_is_a_typed_error() {
    let (plant, op, _, _) = smib(ValveLimits::default());
    struct Broken;
    impl FieldController for Broken {
        fn field_voltage(&self, m: &LocalMeasurement, _z: &[f64]) -> f64 {
            if m.t > 0.3 { f64::NAN } else { 1.5 }
        }
    }
    let controls = [MachineControl::excitation(
        Box::new(Broken),
        Evaluation::Continuous,
    )];
    let err = simulate(
        &plant,
        &op,
        &controls,
        &Scenario::new(1.0),
        &SimOptions::default(),
    )
    .unwrap_err();
    match err {
        SimError::NonFinite { t, machine, quantity } => {
            assert_eq!((machine, quantity), (0, Quantity::FieldCommand));
            assert!(t > 0.3 && t < 0.31, "t = {t}");
        }
        other => panic!("expected NonFinite, got {other}"),
    }
    let sampled = [MachineControl::excitation(
        Box::new(Broken),
        Evaluation::Sampled { period: 0.1 },
    )];
    let err = simulate(&plant, &op, &sampled, &Scenario::new(1.0), &SimOptions::default()).unwrap_err();
    assert!(matches!(err, SimError::NonFinite { machine: 0, .. }), "{err}");
    assert!(
        matches!(err, SimError::NonFinite { t, .. } if (0.3..0.31).contains(&t)),
        "{err}"
    );
}

#[test]
fn inconsistent_schedules_are_rejected_with_index_and_time() {
    let (plant, op, _, line) = smib(ValveLimits::default());
    let mut sc = Scenario::new(1.0);
    sc.at(0.2, EventAction::OpenLine(line));
    sc.at(0.3, EventAction::OpenLine(line));
    let err = simulate(
        &plant,
        &op,
        &[MachineControl::open_loop()],
        &sc,
        &SimOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(&err, SimError::InvalidEvent { index: 1, t, .. } if *t == 0.3),
        "{err}"
    );
    assert!(err.to_string().contains("already open"), "{err}");
    let mut sc = Scenario::new(1.0);
    sc.at(0.2, EventAction::FaultOn(systems::plant::FaultId(3)));
    let err = simulate(
        &plant,
        &op,
        &[MachineControl::open_loop()],
        &sc,
        &SimOptions::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("fault table"), "{err}");
}

/// Valve command stepped to 2 then to 0 by a sampled controller (ZOH instants are segment
/// boundaries): the valve stops at X_e = 1 without winding up, moves at the rate limit,
/// and turns around at once when the command drops.
#[test]
fn valve_is_a_rate_limited_non_windup_integrator() {
    let limits = ValveLimits {
        rate_open: 2.0,
        rate_close: 2.0,
        ..ValveLimits::default()
    };
    let (plant, op, _, _) = smib(limits);
    struct Step;
    impl ValveController for Step {
        fn valve_command(&self, m: &LocalMeasurement) -> f64 {
            if m.t < 0.1 {
                0.8
            } else if m.t < 1.0 {
                2.0
            } else {
                0.0
            }
        }
    }
    let controls = [MachineControl::steam_valve(
        Box::new(Step),
        Evaluation::Sampled { period: 0.05 },
    )];
    let run = simulate(
        &plant,
        &op,
        &controls,
        &Scenario::new(1.2),
        &SimOptions {
            sync_loss_threshold_deg: 1e6,
            ..SimOptions::default()
        },
    )
    .unwrap();
    let tr = &run.trace;
    let x_e = &tr.machines[0].x_e;
    let worst = x_e.iter().fold(0.0f64, |a, &v| a.max(v));
    assert!(worst <= 1.0 + 1e-9, "valve beyond its stop: {worst}");
    // Opening from 0.8 at 2 p.u./s reaches the stop after 0.1 s.
    let at = |t: f64| {
        let k = tr.t.iter().position(|&s| s >= t).unwrap();
        x_e[k]
    };
    assert!(
        (at(0.15) - 0.9).abs() < 1e-6,
        "rate-limited opening, X_e(0.15) = {}",
        at(0.15)
    );
    assert!((at(0.9) - 1.0).abs() < 1e-9, "held at the stop");
    // No windup: closing starts immediately at the rate limit.
    assert!((at(1.05) - 0.9).abs() < 1e-6, "X_e(1.05) = {}", at(1.05));
    let m = run_metrics(&run, &op, &MetricsOptions::default());
    let mm = &m.machines[0];
    assert!((mm.time_on_valve_position_limit - 0.8).abs() < 0.02, "{mm:?}");
    assert!(mm.time_on_valve_rate_limit > 0.15, "{mm:?}");
}

/// The two solvers agree on a paper case.
#[test]
fn dopri5_and_dop853_agree() {
    let case = paper_case(2).unwrap();
    let study = case.study(LineReading::Single).unwrap();
    let op = study.plant.initialize(&study.setpoints).unwrap();
    let open: Vec<_> = (0..2).map(|_| MachineControl::open_loop()).collect();
    let finals: Vec<Vec<f64>> = [Solver::Dopri5, Solver::Dop853]
        .into_iter()
        .map(|solver| {
            let o = SimOptions {
                solver,
                rtol: 1e-10,
                atol: 1e-12,
                ..SimOptions::default()
            };
            simulate(&study.plant, &op, &open, &study.scenario, &o)
                .unwrap()
                .final_state
        })
        .collect();
    for (a, b) in finals[0].iter().zip(&finals[1]) {
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
}

/// A very high-gain continuous valve law makes the closed loop stiff: feeding the valve
/// position back with gain K puts an eigenvalue at −(1 + K)/T_e ≈ −1e8 s⁻¹. The explicit
/// solver reports it as a typed error with the time, instead of grinding on.
#[test]
fn stiff_continuous_loop_is_reported() {
    let (plant, op, _, _) = smib(ValveLimits::unlimited());
    struct HighGain {
        p_c0: f64,
        x_e0: f64,
    }
    impl ValveController for HighGain {
        fn valve_command(&self, m: &LocalMeasurement) -> f64 {
            self.p_c0 - 1e7 * (m.x_e - self.x_e0)
        }
    }
    let law = HighGain {
        p_c0: op.machines[0].p_c0,
        x_e0: op.machines[0].x_e0,
    };
    let controls = [MachineControl::steam_valve(Box::new(law), Evaluation::Continuous)];
    let mut sc = Scenario::new(1.0);
    sc.disturbance = systems::plant::Disturbance::step(vec![0.3], 0.1);
    match simulate(&plant, &op, &controls, &sc, &SimOptions::default()) {
        Err(SimError::Solver { failure, t, .. }) => {
            assert_eq!(failure, systems::plant::SolverFailure::Stiff);
            assert!((0.1..1.0).contains(&t), "t = {t}");
        }
        Err(other) => panic!("expected a stiffness report, got {other}"),
        Ok(run) => panic!(
            "expected a stiffness report, got {:?} at {}",
            run.outcome, run.t_final
        ),
    }
}

/// A field law with a state of its own (`z' = r`, `z(0) = 1`): the plant integrates it beside
/// its own states, from the law's initial value, continuously also when the command is
/// sampled, and keeps it out of `final_state`. A state whose derivative is not a number is a
/// typed error naming it.
#[test]
fn a_field_law_s_own_states_are_integrated_with_the_plant() {
    let (plant, op, _, _) = smib(ValveLimits::default());
    struct Clock {
        e_f0: f64,
        rate: f64,
    }
    impl FieldController for Clock {
        fn field_voltage(&self, _m: &LocalMeasurement, z: &[f64]) -> f64 {
            self.e_f0 + 1e-3 * z[0]
        }
        fn n_states(&self) -> usize {
            1
        }
        fn state_names(&self) -> Vec<&'static str> {
            vec!["clock"]
        }
        fn initial_states(&self, _m: &LocalMeasurement, z: &mut [f64]) {
            z[0] = 1.0;
        }
        fn state_derivatives(&self, _m: &LocalMeasurement, _z: &[f64], dz: &mut [f64]) {
            dz[0] = self.rate;
        }
    }
    let e_f0 = op.machines[0].e_f0;
    for evaluation in [Evaluation::Continuous, Evaluation::Sampled { period: 0.1 }] {
        let controls = [MachineControl::excitation(
            Box::new(Clock { e_f0, rate: 2.0 }),
            evaluation,
        )];
        let run = simulate(
            &plant,
            &op,
            &controls,
            &Scenario::new(1.0),
            &SimOptions::default(),
        )
        .unwrap();
        assert_eq!(run.final_state.len(), plant.n_states());
        // The state itself is in the trace (and the CSV, `clock_1`), continuous either way.
        let [clock] = &run.trace.law_states[..] else {
            panic!("one law state in the trace: {:?}", run.trace.law_states);
        };
        assert_eq!((clock.machine, clock.name.as_str()), (0, "clock"));
        for (&t, &z) in run.trace.t.iter().zip(&clock.values) {
            assert!((z - (1.0 + 2.0 * t)).abs() < 1e-12, "{evaluation:?} at {t}: {z}");
        }
        let mut csv = Vec::new();
        run.trace.write_csv(&mut csv).unwrap();
        let csv = String::from_utf8(csv).unwrap();
        assert!(csv.lines().next().unwrap().ends_with(",clock_1"), "{csv:.300}");
        // Rows spaced and the trace thinned to its memory bound: the state stays row for row.
        let bounded = SimOptions {
            record_interval: 0.02,
            max_trace_bytes: 12 * systems::plant::row_bytes(1, 1),
            ..SimOptions::default()
        };
        let thin = simulate(&plant, &op, &controls, &Scenario::new(1.0), &bounded).unwrap();
        assert!(thin.trace.len() <= 64 && thin.trace.len() < run.trace.len() / 2);
        assert_eq!(thin.trace.law_states[0].values.len(), thin.trace.len());
        for (&t, &z) in thin.trace.t.iter().zip(&thin.trace.law_states[0].values) {
            assert!((z - (1.0 + 2.0 * t)).abs() < 1e-12, "thinned, at {t}: {z}");
        }
        let (t, cmd) = (&run.trace.t, &run.trace.machines[0].e_f_command);
        for (&t, &c) in t.iter().zip(cmd) {
            // Held at the last sample when sampled: z then was 1 + 2 (k·0.1). A sample
            // instant has a row on either side of the new sample; both are skipped.
            let t_seen = match evaluation {
                Evaluation::Continuous => t,
                Evaluation::Sampled { period } => {
                    if ((t / period).round() - t / period).abs() < 1e-9 && t > 0.0 {
                        continue;
                    }
                    (t / period).floor() * period
                }
            };
            let expected = e_f0 + 1e-3 * (1.0 + 2.0 * t_seen);
            assert!(
                (c - expected).abs() < 1e-12,
                "{evaluation:?} at {t}: {c} vs {expected}"
            );
        }
    }
    let controls = [MachineControl::excitation(
        Box::new(Clock { e_f0, rate: f64::NAN }),
        Evaluation::Continuous,
    )];
    let err = simulate(
        &plant,
        &op,
        &controls,
        &Scenario::new(1.0),
        &SimOptions::default(),
    )
    .unwrap_err();
    match err {
        SimError::NonFinite {
            machine, quantity, ..
        } => {
            assert_eq!((machine, quantity), (0, Quantity::LawState("clock")));
            assert!(err.to_string().contains("the field law's state `clock`"), "{err}");
        }
        other => panic!("expected NonFinite, got {other}"),
    }
}

/// A law's state named like a machine column, or twice, still gets a column of its own.
#[test]
fn law_state_columns_never_share_a_name() {
    let (plant, op, _, _) = smib(ValveLimits::default());
    struct Named(f64);
    impl FieldController for Named {
        fn field_voltage(&self, _m: &LocalMeasurement, _z: &[f64]) -> f64 {
            self.0
        }
        fn n_states(&self) -> usize {
            4
        }
        fn state_names(&self) -> Vec<&'static str> {
            vec!["omega", "zeta", "zeta"]
        }
    }
    let controls = [MachineControl::excitation(
        Box::new(Named(op.machines[0].e_f0)),
        Evaluation::Continuous,
    )];
    let run = simulate(
        &plant,
        &op,
        &controls,
        &Scenario::new(0.1),
        &SimOptions::default(),
    )
    .unwrap();
    let names: Vec<&str> = run.trace.law_states.iter().map(|z| z.name.as_str()).collect();
    assert_eq!(names, ["omega0", "zeta", "zeta2", "state3"]);
    let columns = run.trace.column_names(&run.trace.numbered_suffixes());
    let mut unique = columns.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), columns.len(), "{columns:?}");
}
