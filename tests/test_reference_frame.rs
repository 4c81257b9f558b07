//! The derived excitation laws on a network without an infinite bus over a long horizon
//! (docs/theory.md §8, "A frequency reference that follows the system"): their angle
//! reference turns at the nominal frequency, and the governors' droop leaves the system off
//! it after the fault.

use std::path::Path;

use systems::analysis::{design, prepare, simulate_case};
use systems::cases::{Case, ControllerKind, LineReading};

/// What a 120 s run of NPCC's practical scenario ends with: the largest `|ζ|` of the voltage
/// loops against their bound, the largest change of a designed machine's `V_t`, and the
/// settling time.
fn after_two_minutes(case: &Case) -> (f64, f64, Option<f64>) {
    let mut case = case.clone();
    case.horizon = 120.0;
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let designed = design(&case, &case.controller.run).unwrap();
    let run = simulate_case(&case, &prepared, ControllerKind::Derived, designed.as_ref(), true).unwrap();
    assert!(run.metrics.stable, "{}", run.metrics.verdict());
    let trace = &run.result.trace;
    let zetas: Vec<_> = trace.law_states.iter().filter(|s| s.name == "zeta").collect();
    assert_eq!(zetas.len(), 27);
    let zeta = (zetas.iter())
        .map(|s| s.values.last().unwrap().abs())
        .fold(0.0, f64::max);
    let v_t = (zetas.iter())
        .map(|s| {
            let v = &trace.machines[s.machine].v_t;
            (v[v.len() - 1] - v[0]).abs()
        })
        .fold(0.0, f64::max);
    (zeta, v_t, run.metrics.settling_time)
}

/// Held at the nominal frequency's frame, the laws read the system's post-fault frequency
/// offset (measured 0.0028 rad/s) as their own angle error growing without end. The voltage
/// loops move their references after it until one after another sits on its 20° bound
/// (23_2 from about 60 s, 21_1 from 100 s), and the terminal voltages leave their set points
/// (measured 0.023 p.u. at 120 s, growing): the field laws regulate the system's frequency
/// through the loads' voltage dependence. Measured against the frequency-following reference
/// (T_f = 10 s) with the reactive droop (X_c = 0.05), every ζ stays within 0.13 rad, every
/// V_t within 0.009 p.u. of its set point, and the run settles at 4.7 s as over 10 s.
#[test]
fn a_frequency_following_reference_keeps_the_voltage_loops_off_their_bounds() {
    let case =
        Case::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenarios/npcc_practical.toml")).unwrap();
    let bound = case.controller.voltage_loop.unwrap().range;
    let (zeta, v_t, settled) = after_two_minutes(&case);
    assert!(zeta > bound * (1.0 - 1e-6), "{zeta} against {bound}");
    assert!(v_t > 0.02, "{v_t}");
    assert!(settled.unwrap() > 60.0, "{settled:?}");
    let mut following = case.clone();
    following.controller.frequency_reference = Some(10.0);
    following.controller.voltage_loop.as_mut().unwrap().reactive_droop = 0.05;
    let (zeta, v_t, settled) = after_two_minutes(&following);
    assert!(zeta < bound / 2.0, "{zeta}");
    assert!(v_t < 0.01, "{v_t}");
    assert!(settled.unwrap() < 6.0, "{settled:?}");
}
