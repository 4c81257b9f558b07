//! The derived excitation laws on a network without an infinite bus over a long horizon
//! (docs/theory.md §8, "A frequency reference that follows the system"): their angle
//! reference turns at the nominal frequency, and the governors' droop leaves the system off
//! it after the fault.

use std::path::Path;

use systems::analysis::{design, prepare, simulate_case};
use systems::cases::{Case, ControllerKind, LineReading};

/// What a 120 s run of NPCC's practical scenario ends with: the largest `|ζ|` of the voltage
/// loops over the whole run and from 5 s on, the largest change of a designed machine's `V_t`
/// from 20 s on, and the settling time.
fn after_two_minutes(case: &Case) -> (f64, f64, f64, Option<f64>) {
    let mut case = case.clone();
    case.horizon = 120.0;
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let designed = design(&case, &case.controller.run).unwrap();
    let run = simulate_case(&case, &prepared, ControllerKind::Derived, designed.as_ref(), true).unwrap();
    assert!(run.metrics.stable, "{}", run.metrics.verdict());
    let trace = &run.result.trace;
    let after = |t0: f64| trace.t.iter().position(|&t| t >= t0).unwrap();
    let zetas: Vec<_> = trace.law_states.iter().filter(|s| s.name == "zeta").collect();
    assert_eq!(zetas.len(), 27);
    let largest = |from: usize| {
        (zetas.iter())
            .flat_map(|s| s.values[from..].iter())
            .fold(0.0_f64, |m, v| m.max(v.abs()))
    };
    let from = after(20.0);
    let v_t = (zetas.iter())
        .flat_map(|s| {
            let v = &trace.machines[s.machine].v_t;
            v[from..].iter().map(move |x| (x - v[0]).abs())
        })
        .fold(0.0, f64::max);
    (largest(0), largest(after(5.0)), v_t, run.metrics.settling_time)
}

/// Held to the nominal frequency's frame, the laws read the system's post-fault frequency
/// offset as their own angle error growing without end. They hold the system near nominal
/// through the loads' voltage dependence (0.003 rad/s from 10 s), their voltage loops move
/// their references after the angle until one after another sits on its 20° bound (23_2 from
/// about 60 s, 21_1 from 100 s), and the terminal voltages leave their set points (measured
/// 0.023 p.u. at 120 s, growing). With the frequency-following reference (T_f = 10 s) and the
/// reactive droop (X_c = 0.05) no ζ reaches its bound (measured 0.30 rad at most, in the fault),
/// from 5 s on every ζ stays within 0.124 rad (T_f ω_s: docs/theory.md §8), from 20 s on every
/// V_t within 0.0084 p.u. of its set point, and the run settles at 4.7 s as over 10 s.
#[test]
fn a_frequency_following_reference_keeps_the_voltage_loops_off_their_bounds() {
    let case =
        Case::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenarios/npcc_practical.toml")).unwrap();
    let bound = case.controller.voltage_loop.unwrap().range;
    let (zeta, _, v_t, settled) = after_two_minutes(&case);
    assert!(zeta > bound * (1.0 - 1e-6), "{zeta} against {bound}");
    assert!(v_t > 0.02, "{v_t}");
    assert!(settled.unwrap() > 60.0, "{settled:?}");
    let mut following = case.clone();
    following.controller.frequency_reference = Some(10.0);
    following.controller.voltage_loop.as_mut().unwrap().reactive_droop = 0.05;
    let (zeta, late, v_t, settled) = after_two_minutes(&following);
    assert!(zeta < bound * 0.9, "{zeta}");
    assert!(late < 0.125, "{late}");
    assert!(v_t < 0.009, "{v_t}");
    assert!(settled.unwrap() < 5.0, "{settled:?}");
}

/// The library calls check their settings themselves (the scenario loader is not the only
/// caller): a typed error names the setting, nothing panics.
#[test]
fn the_loop_settings_are_checked_by_the_library_calls() {
    use systems::controllers::{
        VoltageLoop, open_loop_controls, with_frequency_reference, with_voltage_loop,
    };
    let case =
        Case::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenarios/smib_classical.toml")).unwrap();
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let plant = &prepared.study.plant;
    let controls = || open_loop_controls(plant);
    let good = VoltageLoop {
        time_constant: 0.2,
        range: 0.35,
        reactive_droop: 0.0,
    };
    assert!(with_voltage_loop(controls(), plant, &prepared.op, good).is_ok());
    for (vl, what) in [
        (
            VoltageLoop {
                time_constant: 0.0,
                ..good
            },
            "time constant",
        ),
        (
            VoltageLoop {
                range: f64::NAN,
                ..good
            },
            "range",
        ),
        (
            VoltageLoop {
                reactive_droop: -0.1,
                ..good
            },
            "reactive droop",
        ),
    ] {
        let err = with_voltage_loop(controls(), plant, &prepared.op, vl)
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains(what), "{err}");
    }
    let err = with_frequency_reference(controls(), f64::INFINITY)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("frequency reference's time constant"), "{err}");
    assert_eq!(with_frequency_reference(controls(), 10.0).unwrap().len(), 1);
}
