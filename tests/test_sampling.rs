//! The closed loop with its laws sampled behind a zero-order hold
//! (`systems::analysis::sampling`, docs/analysis.md "`pgdsl modes --period`: the sampled loop"):
//! the held right-hand side against the continuous one, the sampled modes against the
//! continuous ones as the period shrinks, and the bound against what the simulations show on
//! IEEE 39 and NPCC.

use std::path::{Path, PathBuf};

use systems::analysis::run::controls;
use systems::analysis::{design, modes, prepare, sampled_modes, sampling_bound, simulate_case};
use systems::cases::{Case, ControllerKind, LineReading};
use systems::plant::{
    Evaluation, SampleKind, closed_loop_rhs, closed_loop_rhs_held, closed_loop_state,
    closed_loop_state_names, sampled_commands, sampled_inputs,
};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn scenario(name: &str) -> Case {
    Case::load(root().join("data/scenarios").join(name)).unwrap()
}

fn sampled(case: &Case, period: f64) -> Case {
    let mut c = case.clone();
    c.controller.evaluation = Evaluation::Sampled { period };
    c
}

/// Between samples the loop runs on held commands. With the commands a sample takes at the
/// same point, the held right-hand side is the continuous one, bit for bit; with other
/// commands it differs only in the rows the fields drive (`E'_q`, where the field is off its
/// limits).
#[test]
fn the_held_right_hand_side_with_the_sampled_commands_is_the_continuous_one() {
    let case = sampled(&scenario("ieee39_practical.toml"), 0.01);
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let designed = design(&case, &case.controller.run).unwrap();
    let plant = &prepared.study.plant;
    let op = &prepared.op;
    let controls = controls(&case, &prepared, ControllerKind::Derived, designed.as_ref()).unwrap();
    let inputs = sampled_inputs(&controls);
    assert_eq!(inputs.len(), 9, "{inputs:?}");
    assert!(inputs.iter().all(|(_, k)| *k == SampleKind::Field), "{inputs:?}");
    let net = plant.reduce_intact().unwrap();
    let t = prepared.study.scenario.t_start;
    let mut x = closed_loop_state(plant, &net, op, &controls, t, &op.state).unwrap();
    // Off the equilibrium, so that every term is at work.
    for (k, v) in x.iter_mut().enumerate() {
        *v += 1e-3 * ((k % 7) as f64 - 3.0);
    }
    let d = vec![0.0; plant.n_machines()];
    let mut continuous = vec![0.0; x.len()];
    closed_loop_rhs(plant, &net, op, &controls, &d, t, &x, &mut continuous).unwrap();
    let u = sampled_commands(plant, &net, op, &controls, t, &x).unwrap();
    let mut held = vec![0.0; x.len()];
    closed_loop_rhs_held(plant, &net, op, &controls, &d, t, &x, &u, &mut held).unwrap();
    assert_eq!(held, continuous);
    let other: Vec<f64> = u.iter().map(|v| v + 0.1).collect();
    closed_loop_rhs_held(plant, &net, op, &controls, &d, t, &x, &other, &mut held).unwrap();
    let names = closed_loop_state_names(plant, &controls);
    let changed: Vec<&str> = (0..x.len())
        .filter(|&k| held[k] != continuous[k])
        .map(|k| names[k].as_ref().unwrap().1.as_str())
        .collect();
    assert!(
        !changed.is_empty() && changed.iter().all(|n| n.ends_with("e_q_prime")),
        "{changed:?}"
    );
    // A wrong number of commands is a typed error, not a panic.
    let err = closed_loop_rhs_held(plant, &net, op, &controls, &d, t, &x, &u[1..], &mut held).unwrap_err();
    assert!(err.to_string().contains("need 9 held commands"), "{err}");
}

/// As the period shrinks, the one-period map's modes `ln z / h` tend to the continuous loop's
/// eigenvalues: at 10 µs the least stable ten agree to 1e-4 (the hold delays by h/2, which
/// moves a mode λ by about λ² h/2).
#[test]
fn the_sampled_modes_tend_to_the_continuous_ones() {
    let case = scenario("ieee39_practical.toml");
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let designed = design(&case, &case.controller.run).unwrap();
    let continuous = modes(&case, &prepared, ControllerKind::Derived, designed.as_ref(), 0).unwrap();
    let h = 1e-5;
    let s = sampled_modes(&case, &prepared, ControllerKind::Derived, designed.as_ref(), h, 0).unwrap();
    assert_eq!(
        (s.states, s.frozen_states),
        (continuous.states, continuous.frozen_states)
    );
    for (a, b) in s.modes.iter().zip(&continuous.modes).take(10) {
        let (da, db) = ((a.real - b.real), (a.imag - b.imag));
        let scale = b.real.hypot(b.imag).max(1.0);
        assert!(da.hypot(db) < 1e-4 * scale, "{a:?} against {b:?}");
    }
    assert!(s.spectral_radius < 1.0, "{}", s.spectral_radius);
}

/// NPCC's practical excitation design sampled at 100 Hz: its simulation has the fields of
/// 23_1, 23_2, 47_1, 48_1 and 61_1 alternate between their limits from one sample to the next,
/// and at 200 Hz it settles (docs/networks.md). The sampled loop is unstable at 100 Hz with
/// period-two modes (a negative multiplier: 50 Hz) carried by those machines' `E'_q`, and
/// stable at 200 Hz; the bound lies between.
#[test]
fn npcc_at_100_hz_has_the_period_two_modes_its_simulation_shows() {
    let case = scenario("npcc_practical.toml");
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let designed = design(&case, &case.controller.run).unwrap();
    let at =
        |h: f64| sampled_modes(&case, &prepared, ControllerKind::Derived, designed.as_ref(), h, 3).unwrap();
    let slow = at(0.01);
    let unstable: Vec<_> = slow.unstable().collect();
    assert_eq!(unstable.len(), 3, "{unstable:?}");
    let chattering = ["23_1", "23_2", "47_1", "48_1", "61_1"];
    for m in &unstable {
        assert!((m.frequency_hz - 50.0).abs() < 1e-9, "{m:?}");
        let top = &m.participation[0];
        assert!(
            chattering.contains(&top.machine.as_str()) && top.state.ends_with("e_q_prime"),
            "{m:?}"
        );
    }
    assert!(slow.spectral_radius > 1.2, "{}", slow.spectral_radius);
    let fast = at(0.005);
    assert_eq!(fast.unstable().count(), 0, "{:?}", fast.modes.first());
    let bound = sampling_bound(&case, &prepared, ControllerKind::Derived, designed.as_ref()).unwrap();
    let (stable, unstable) = (bound.stable_up_to.unwrap(), bound.unstable_from.unwrap());
    assert!(
        0.005 < stable && stable < unstable && unstable < 0.01,
        "{bound:?}"
    );
    assert!(unstable / stable <= 1.01 + 1e-12, "{bound:?}");
}

/// IEEE 39's practical design: the small-signal bound (measured 0.02095 s, 47.7 Hz) is where
/// the period-two mode's damping vanishes. Sampled 10 % faster, every field is off its limits
/// after the first swing (on them at most 1 s in all, measured 0.72 s); 5 % slower, that mode
/// keeps some field switching between its limits for most of the 10 s (measured 6.9 s). The
/// simulations part a few per cent inside the bound, where the mode is barely damped and the
/// fault's swing puts the fields on their limits: 0.68 s at 19.5 ms, 4.2 s at 20 ms
/// (docs/analysis.md). The open loop and the standard controls sample nothing and have no
/// bound.
#[test]
fn ieee39_s_sampling_bound_separates_its_simulations() {
    let case = scenario("ieee39_practical.toml");
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let designed = design(&case, &case.controller.run).unwrap();
    let bound = sampling_bound(&case, &prepared, ControllerKind::Derived, designed.as_ref()).unwrap();
    let h = bound.stable_up_to.unwrap();
    assert!((0.0205..0.0215).contains(&h), "{bound:?}");
    let failing = bound.failing_mode.as_ref().unwrap();
    assert!(
        (failing.frequency_hz - 0.5 / bound.unstable_from.unwrap()).abs() < 1e-6,
        "a period-two mode: {failing:?}"
    );
    let on_limit = |h: f64| {
        let run = simulate_case(
            &sampled(&case, h),
            &prepared,
            ControllerKind::Derived,
            designed.as_ref(),
            true,
        )
        .unwrap();
        assert!(run.metrics.stable, "{h}: {}", run.metrics.verdict());
        (run.metrics.machines.iter())
            .map(|m| m.time_on_field_limit)
            .fold(0.0, f64::max)
    };
    let (inside, outside) = (on_limit(0.9 * h), on_limit(1.05 * h));
    assert!(inside < 1.0, "{inside}");
    assert!(outside > 4.0, "{outside}");
    for kind in [ControllerKind::Standard, ControllerKind::OpenLoop] {
        let b = sampling_bound(&case, &prepared, kind, designed.as_ref()).unwrap();
        assert!(
            b.inputs.is_empty() && b.stable_up_to.is_none() && b.failing_mode.is_none(),
            "{b:?}"
        );
    }
}
