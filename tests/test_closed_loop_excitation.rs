//! The excitation cases (1–3 of Section 5) in closed loop with the derived law (49) through
//! (62), both readings of the faulted line, checked against physics stated at each test: a law
//! within `−3 ≤ E_f ≤ 6` can at best hold the field at its ceiling through the first swing;
//! where that bound holds the case, the derived law must hold it and settle, and its steady
//! state must satisfy the equilibrium relations of (2), (3), (62) and the law — including the
//! saturation the controller ignores. Also: each machine's command is a function of its own
//! local measurement only, and mismatched designs are typed errors.

mod closed_loop;

use closed_loop::*;

/// Field forcing: `E_f0` until `t_on`, the ceiling `E_f,max` from then on.
struct Ceiling {
    t_on: f64,
    e_f0: f64,
    e_f_max: f64,
}

impl FieldController for Ceiling {
    fn field_voltage(&self, m: &LocalMeasurement, _z: &[f64]) -> f64 {
        if m.t < self.t_on { self.e_f0 } else { self.e_f_max }
    }
}

fn ceiling(study: &Study, op: &OperatingPoint, t_on: f64) -> Vec<MachineControl> {
    op.machines
        .iter()
        .zip(study.plant.machines())
        .map(|(m0, m)| {
            let law = Ceiling {
                t_on,
                e_f0: m0.e_f0,
                e_f_max: m.field_limits.e_f_max,
            };
            MachineControl::excitation(Box::new(law), Evaluation::Continuous)
        })
        .collect()
}

/// **Cases 1–3, derived excitation law.** The best any field within its limits can do for the
/// first swing of an accelerating machine is the ceiling from the fault on (its electrical
/// power `E'_q V sin δ / X` grows with `E'_q`, and `E'_q` rises fastest there — the classical
/// argument for bang-bang field forcing). So, per case and reading:
/// - if the ceiling run loses synchronism, the derived law must lose it too, and it must be
///   at the ceiling for (nearly) the whole time from the fault to the loss — it *is* the
///   ceiling run then (case 1, single reading: gen 1 alone on its line to the infinite bus
///   until reclosing);
/// - otherwise the derived law is a stabilizing design with room to act: it must hold the
///   case — in particular wherever the open loop loses synchronism — and settle within 1° of
///   its final angle by the horizon.
#[test]
fn excitation_holds_every_case_the_field_ceiling_can_hold() {
    let mut held_where_open_loop_lost = 0;
    let mut settled = 0;
    for k in 1..=3 {
        let case = paper_case(k).unwrap();
        let t_on = case.fault.as_ref().unwrap().t_on;
        for reading in READINGS {
            let label = format!("case {k} {}", reading.name());
            let (study, op) = prepared(&case, reading);
            let bound = run(&study, &op, &ceiling(&study, &op, t_on));
            let derived = run(&study, &op, &derived_excitation(&study, &op));
            let open: Vec<_> = (0..2).map(|_| MachineControl::open_loop()).collect();
            let open = run(&study, &op, &open);
            let m = run_metrics(&derived, &op, &MetricsOptions::default());
            match bound.outcome {
                Outcome::LostSynchronism(b) => {
                    let Outcome::LostSynchronism(l) = derived.outcome else {
                        panic!("{label}: no admissible field holds it, yet the derived law did")
                    };
                    assert_eq!(l.machine, b.machine, "{label}");
                    let forcing = m.machines[l.machine].time_on_field_limit / (l.t - t_on);
                    assert!(forcing > 0.9, "{label}: at the ceiling {forcing:.2} of the time");
                }
                Outcome::Completed => {
                    assert!(derived.is_stable(), "{label}: {:?}", derived.outcome);
                    assert!(
                        m.settled,
                        "{label}: not within 1° of its final angle by the horizon"
                    );
                    settled += 1;
                    if !open.is_stable() {
                        held_where_open_loop_lost += 1;
                    }
                }
            }
        }
    }
    // The paper's cases make the controller matter: it holds runs the open loop loses.
    assert!(held_where_open_loop_lost >= 2, "{held_where_open_loop_lost}");
    assert!(settled >= 5, "{settled}");
}

/// **The steady state under the persistent disturbance.** At rest (`ω = 0`, constant
/// states) with the disturbance `d` of (2) in force and `P_m = P_m0` held:
/// - (2) gives `P_e − P_m0 = 2H d/ω0` exactly, and every `ω_i = 0`: on an infinite-bus system
///   the disturbance cannot leave a frequency offset, only an angle offset;
/// - (3) with `E'_q' = 0` and (62) give `v_f = ΔP_e + S(E'_q) I_q`: the saturation the law
///   ignores must be supplied by a standing `v_f`;
/// - the law is linear, `v_f = g_δ Δδ + g_ω ω + g_P ΔP_e`, so the angle offset is the
///   quasi-static estimate `Δδ = [(1 − g_P) 2H d/ω0 + S(E'_q) I_q] / g_δ`.
///
/// The paper's horizon (6 s) is extended to 30 s so that the run is at rest.
#[test]
fn excitation_steady_state_is_the_quasi_static_estimate() {
    let design = paper_excitation_design().unwrap();
    let gains: Vec<[f64; 3]> = design
        .controllers
        .iter()
        .map(|c| {
            let e = |k: usize| {
                let mut x = [0.0; 3];
                x[k] = 1.0;
                c.control(&x)
            };
            [e(0), e(1), e(2)]
        })
        .collect();
    let mut checked = 0;
    for k in 1..=3 {
        let case = paper_case(k).unwrap();
        for reading in READINGS {
            let (mut study, op) = prepared(&case, reading);
            study.scenario.horizon = 30.0;
            let r = run(&study, &op, &derived_excitation(&study, &op));
            if !r.is_stable() {
                continue; // case 1 single: see the test above
            }
            let label = format!("case {k} {}", reading.name());
            let last = r.trace.len() - 1;
            for (i, (tr, m)) in r.trace.machines.iter().zip(study.plant.machines()).enumerate() {
                let d = case.disturbance.d[i];
                let dp_e = 2.0 * m.h * d / case.omega0;
                assert!(
                    tr.omega[last].abs() < 1e-6,
                    "{label}: ω = {} rad/s",
                    tr.omega[last]
                );
                assert!(!tr.limits[last].field, "{label}: E_f on its limit at rest");
                let p_e_offset = tr.p_e[last] - op.machines[i].p_m0;
                assert!(
                    (p_e_offset - dp_e).abs() < 1e-7,
                    "{label}: ΔP_e {p_e_offset} vs {dp_e}"
                );
                let s = m.saturation_value(tr.e_q_prime[last], study.plant.saturation_enabled());
                let [g_delta, _, g_p] = gains[i];
                let estimate = ((1.0 - g_p) * dp_e + s * tr.i_q[last]) / g_delta;
                let offset = (tr.delta_deg[last] - op.machines[i].delta0.to_degrees()).to_radians();
                assert!(
                    (offset - estimate).abs() < 1e-6,
                    "{label} gen {}: Δδ = {offset} rad, quasi-static {estimate} rad",
                    i + 1
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 5, "every held excitation run is checked");
}

/// **Decentralization, structurally.** Machine `i`'s command is its controller applied to
/// machine `i`'s own measurement and nothing else:
/// - the command the plant applies equals the controller evaluated on the local
///   measurement rebuilt from machine `i`'s trace row alone;
/// - states of machine `j` that do not enter machine `i`'s measurement (ω_j, P_mj, X_ej for
///   the excitation loop; all of machine `j`'s states for the steam-valve loop, whose law
///   reads no network quantity) leave machine `i`'s command bit for bit unchanged, while
///   they do change machine `j`'s own command;
/// - machine `j`'s angle reaches machine `i`'s excitation only through the physical network,
///   i.e. through machine `i`'s own `P_e, Q_e, I_d, I_q`.
#[test]
fn each_controller_uses_only_its_own_measurements() {
    let case = paper_case(1).unwrap();
    let (study, op) = prepared(&case, LineReading::Double);
    let controls = derived_excitation(&study, &op);
    let x = perturbed(&op);
    let base = samples(&study, &op, &controls, &x);
    for (i, c) in controls.iter().enumerate() {
        let FieldInput::Law { controller, .. } = &c.field else {
            panic!("a field law")
        };
        assert_eq!(
            controller.field_voltage(&measurement(0.2, &base[i]), &[]),
            base[i].e_f_command
        );
    }
    for var in [StateVar::Omega, StateVar::Pm, StateVar::Xe, StateVar::Delta] {
        let mut y = x.clone();
        y[state_index(1, var)] += 0.05;
        let moved = samples(&study, &op, &controls, &y);
        let FieldInput::Law { controller, .. } = &controls[0].field else {
            unreachable!()
        };
        let own = controller.field_voltage(&measurement(0.2, &moved[0]), &[]);
        assert_eq!(moved[0].e_f_command, own, "{var:?}");
        if var == StateVar::Delta {
            assert_ne!(
                moved[0].e_f_command, base[0].e_f_command,
                "δ_2 reaches gen 1 via the network"
            );
        } else {
            assert_eq!(
                moved[0].e_f_command, base[0].e_f_command,
                "{var:?} of gen 2 is not gen 1's"
            );
        }
        if var != StateVar::Pm && var != StateVar::Xe {
            assert_ne!(
                moved[1].e_f_command, base[1].e_f_command,
                "{var:?} is gen 2's own"
            );
        }
    }

    let case = paper_case(4).unwrap();
    let (study, op) = prepared(&case, LineReading::Double);
    let controls = derived_steam_valve(&study, &op, Evaluation::Continuous);
    let base = samples(&study, &op, &controls, &x);
    for (i, c) in controls.iter().enumerate() {
        let TurbineInput::Governor { controller, .. } = &c.turbine else {
            panic!("a valve law")
        };
        assert_eq!(
            controller.valve_command(&measurement(0.2, &base[i])),
            base[i].p_c_command
        );
    }
    for var in StateVar::ALL {
        let mut y = x.clone();
        y[state_index(1, var)] += 1e-4;
        let moved = samples(&study, &op, &controls, &y);
        assert_eq!(
            moved[0].p_c_command, base[0].p_c_command,
            "{var:?} of gen 2 is not gen 1's"
        );
        if var != StateVar::EqPrime {
            assert_ne!(
                moved[1].p_c_command, base[1].p_c_command,
                "{var:?} is gen 2's own"
            );
        }
    }
}

/// Typed errors: a design for another number of machines, for other machine data, and a
/// sampling period that is not a period.
#[test]
fn mismatched_designs_are_typed_errors() {
    let case = paper_case(2).unwrap();
    let (study, op) = prepared(&case, LineReading::Single);
    let mut file = systems::design_file::PAPER_EXCITATION.load().unwrap();
    file.machines.truncate(1);
    for m in &mut file.machines {
        m.bounds.values_mut().for_each(|b| b.truncate(1));
    }
    let one = file.design().unwrap();
    // A design of gen1 alone drives gen1 (by name); gen2 runs open loop.
    let controls = derived_controls(
        &one,
        &study.plant,
        &op,
        Evaluation::Continuous,
        ParameterCheck::Exact,
    )
    .unwrap();
    assert_eq!(controls.len(), 2);
    assert_eq!(controls[0].evaluations().0, Some(Evaluation::Continuous));
    assert_eq!(controls[1].evaluations(), (None, None));
    // A design machine that is not in the plant, with fewer subsystems than machines.
    file.machines[0].name = "gen7".into();
    let err = derived_controls(
        &file.design().unwrap(),
        &study.plant,
        &op,
        Evaluation::Continuous,
        ParameterCheck::Exact,
    )
    .err()
    .unwrap();
    assert_eq!(
        err,
        ControllerError::UnknownMachine {
            name: "gen7".into(),
            known: "gen1, gen2".into(),
        }
    );

    let design = paper_design(ControlLoop::Excitation).unwrap();
    let heavier = study.plant.with_machine_data(|m| m.h *= 1.1).unwrap();
    let err = derived_controls(
        &design,
        &heavier,
        &op,
        Evaluation::Continuous,
        ParameterCheck::Exact,
    )
    .err()
    .unwrap();
    assert!(
        matches!(
            err,
            ControllerError::ParameterMismatch {
                machine: 0,
                parameter: "h",
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("gen1"), "{err}");
    assert!(
        derived_controls(
            &design,
            &heavier,
            &op,
            Evaluation::Continuous,
            ParameterCheck::ModelError
        )
        .is_ok()
    );

    let valve = paper_design(ControlLoop::SteamValve).unwrap();
    let slower = study.plant.with_machine_data(|m| m.t_m = 0.5).unwrap();
    let err = derived_controls(
        &valve,
        &slower,
        &op,
        Evaluation::Continuous,
        ParameterCheck::Exact,
    )
    .err()
    .unwrap();
    assert!(
        matches!(err, ControllerError::ParameterMismatch { parameter: "t_m", .. }),
        "{err}"
    );
    let err = derived_controls(
        &valve,
        &study.plant,
        &op,
        Evaluation::Sampled { period: 0.0 },
        ParameterCheck::Exact,
    )
    .err()
    .unwrap();
    assert_eq!(err, ControllerError::InvalidPeriod { period: 0.0 });
}
