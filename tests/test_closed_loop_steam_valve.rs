//! The steam-valve cases (4–5 of Section 5) in closed loop with the derived law (84) on the
//! case files' physical valve, checked against physics stated at each test: the valve's stops
//! and the command range are never left; the law is a relay outside a linear region computed
//! from its own gradient; it closes the valves while the fault accelerates the machines; where
//! a one-machine model with the valve closing at full speed turns the first swing back, the
//! closed loop does too. The paper's idealization: the unlimited continuous loop is
//! exponentially stable with eigenvalues near −1e6 s⁻¹, and sampling it at any practical rate
//! makes it diverge within a few samples; the law is conditionally stable, so saturation
//! destabilizes it.

mod closed_loop;

use closed_loop::*;

/// The derived steam-valve law's linear region in `δ`: the command range over `|∂u/∂δ|` at
/// the origin (a central difference of the generated law).
fn linear_region_rad(design: &pgdsl::Designed<systems::models::SteamValve>, i: usize, range: f64) -> f64 {
    let c = &design.controllers[i];
    let h = 1e-10;
    let du = (c.control(&[h, 0.0, 0.0, 0.0]) - c.control(&[-h, 0.0, 0.0, 0.0])) / (2.0 * h);
    range / du.abs()
}

/// **Cases 4–5, derived steam-valve law on the case files' valve, sampled as chosen.**
/// Physics of every run, both readings:
/// - the valve never leaves its stroke, the applied command never leaves its range, and the
///   valve moves no faster than its rate limits;
/// - the law is a relay: the command range divided by `|∂u/∂δ|` at the origin is a linear
///   region of nanoradians, while the fault swings the angles by degrees within
///   milliseconds, so after the fault the command is on a limit almost all the time;
/// - during the fault every machine accelerates (`ω > 0`, `δ > δ0`), where the law's
///   dominant terms `−(∂u/∂δ Δδ + ∂u/∂ω ω)` are negative: every valve is closing at t1.
#[test]
fn steam_valve_law_is_a_relay_within_the_physical_valve() {
    let design = paper_steam_valve_design().unwrap();
    for k in [4, 5] {
        let case = paper_case(k).unwrap();
        let fault = case.fault.clone().unwrap();
        for reading in READINGS {
            let label = format!("case {k} {}", reading.name());
            let (study, op) = prepared(&case, reading);
            let r = run(
                &study,
                &op,
                &derived_steam_valve(&study, &op, STEAM_VALVE_EVALUATION),
            );
            let m = run_metrics(&r, &op, &MetricsOptions::default());
            let tr = &r.trace;
            for (i, (mt, machine)) in tr.machines.iter().zip(study.plant.machines()).enumerate() {
                let lim = machine.valve_limits;
                let eps = 1e-9;
                assert!(
                    mt.x_e
                        .iter()
                        .all(|&x| x >= lim.x_e_min - eps && x <= lim.x_e_max + eps),
                    "{label}"
                );
                assert!(
                    mt.p_c
                        .iter()
                        .all(|&p| p >= lim.p_c_min - eps && p <= lim.p_c_max + eps),
                    "{label}"
                );
                for (w, x) in tr.t.windows(2).zip(mt.x_e.windows(2)) {
                    let dt = w[1] - w[0];
                    if dt > 1e-6 {
                        let speed = (x[1] - x[0]) / dt;
                        assert!(
                            speed <= 1.02 * lim.rate_open && speed >= -1.02 * lim.rate_close,
                            "{label}: valve speed {speed} p.u./s at t = {}",
                            w[0]
                        );
                    }
                }
                let width = linear_region_rad(&design, i, lim.p_c_max - lim.p_c_min);
                assert!(width < 1e-6, "{label}: linear region {width} rad");
                let on_limit = m.machines[i].time_on_valve_command_limit / (r.t_final - fault.t_on);
                assert!(
                    on_limit > 0.9,
                    "{label} gen {}: command on a limit {on_limit:.2}",
                    i + 1
                );
                let j1 = tr.t.iter().position(|&t| t >= fault.t_open).unwrap();
                assert!(
                    mt.omega[j1 - 1] > 0.0,
                    "{label}: the fault accelerates gen {}",
                    i + 1
                );
                assert!(
                    mt.x_e[j1 - 1] < op.machines[i].x_e0,
                    "{label}: gen {} valve must be closing during the fault",
                    i + 1
                );
            }
        }
    }
}

/// Single-machine model of machine `i` in the single reading, decoupled from the other
/// machine until reclosing (see `test_plant_cases.rs`): constant `E'_q`, the fault-on and
/// line-open transfer reactances by hand, and the valve closing as fast as it can
/// (`P_c = 0`, rate limit, stop at 0) through the turbine lag. Returns whether `ω` turns
/// back to zero before `|δ − δ0|` reaches 180° (the first swing is held) before reclosing.
fn first_swing_held_by_fast_valving(case: &Case, op: &OperatingPoint, i: usize) -> bool {
    let fault = case.fault.as_ref().unwrap();
    let FaultPlace::Line { lambda, .. } = fault.place else {
        unreachable!("faults on line 1-2")
    };
    let line = |name: &str| case.network.lines().iter().find(|l| l.name == name).unwrap().x;
    let x3 = [line("1-3"), line("2-3")][i];
    let m = &case.machines[i];
    let m0 = &op.machines[i];
    let x_g = m.x_d_prime + m.x_t;
    let lam = if i == 0 { lambda } else { 1.0 - lambda };
    let (y_g, y_3, y_f) = (1.0 / x_g, 1.0 / x3, 1.0 / (lam * line("1-2")));
    let p_f = m0.e_q_prime0 * y_g * y_3 / (y_g + y_3 + y_f);
    let p_o = m0.e_q_prime0 / (x_g + x3);
    let lim = m.valve_limits;
    let (mut t, mut delta, mut w, mut p_m, mut x_e) = (fault.t_on, m0.delta0, 0.0, m0.p_m0, m0.x_e0);
    let d = case.disturbance.d[i];
    let dt = 1e-5;
    while t < fault.t_reclose.unwrap() {
        let p = if t < fault.t_open { p_f } else { p_o };
        let w_dot = case.omega0 / (2.0 * m.h) * (p_m - p * delta.sin()) - m.d / (2.0 * m.h) * w + d;
        let free = (-(m.k_e / (m.r * case.omega0)) * w - x_e + lim.p_c_min) / m.t_e;
        let x_dot = if x_e <= lim.x_e_min {
            0.0
        } else {
            free.max(-lim.rate_close)
        };
        let p_dot = (m.k_m * x_e - p_m) / m.t_m;
        delta += dt * w;
        w += dt * w_dot;
        x_e = (x_e + dt * x_dot).max(lim.x_e_min);
        p_m += dt * p_dot;
        t += dt;
        if (delta - m0.delta0).abs() >= std::f64::consts::PI {
            return false;
        }
        if t > fault.t_open && w < 0.0 {
            return true;
        }
    }
    false
}

/// **Case 5: the first swing is held by fast valving.** The open loop loses it (see
/// `test_plant_cases.rs`); the law closes the valves at full speed while the machines
/// accelerate (previous test). Where the one-machine model with that valve action turns the
/// first swing back before reclosing, the closed loop must reach its first peak (`ω` back
/// through zero) in synchronism — in both readings, since the double reading keeps the
/// healthy circuit and is never the more severe.
#[test]
fn case5_first_swing_is_held_by_fast_valving() {
    let case = paper_case(5).unwrap();
    let fault = case.fault.clone().unwrap();
    let (_, op) = prepared(&case, LineReading::Single);
    let predicted: Vec<usize> = (0..2)
        .filter(|&i| first_swing_held_by_fast_valving(&case, &op, i))
        .collect();
    assert!(
        predicted.contains(&0),
        "fast valving must save gen 1's first swing"
    );
    for reading in READINGS {
        let (study, op) = prepared(&case, reading);
        let r = run(
            &study,
            &op,
            &derived_steam_valve(&study, &op, STEAM_VALVE_EVALUATION),
        );
        let tr = &r.trace;
        for &i in &predicted {
            let peak =
                tr.t.iter()
                    .zip(&tr.machines[i].omega)
                    .position(|(&t, &w)| t > fault.t_open && w < 0.0)
                    .map(|k| tr.t[k]);
            let Some(t_peak) = peak else {
                panic!("case 5 {}: gen {} never turns back", reading.name(), i + 1)
            };
            if let Outcome::LostSynchronism(l) = r.outcome {
                assert!(
                    l.t > t_peak,
                    "case 5 {}: lost at {} before the first peak",
                    reading.name(),
                    l.t
                );
            }
        }
    }
}

/// The closed-loop Jacobian at the operating point by central differences.
fn jacobian(study: &Study, op: &OperatingPoint, controls: &[MachineControl]) -> DMatrix<f64> {
    let net = study.plant.reduce_intact().unwrap();
    let n = study.plant.n_states();
    let d = vec![0.0; study.plant.n_machines()];
    let f = |x: &[f64]| {
        let mut dx = vec![0.0; n];
        closed_loop_derivative(&study.plant, &net, op, controls, &d, 0.0, x, &mut dx).unwrap();
        dx
    };
    let mut j = DMatrix::zeros(n, n);
    for c in 0..n {
        let h = 1e-7 * op.state[c].abs().max(1.0);
        let (mut xp, mut xm) = (op.state.clone(), op.state.clone());
        xp[c] += h;
        xm[c] -= h;
        let (fp, fm) = (f(&xp), f(&xm));
        for r in 0..n {
            j[(r, c)] = (fp[r] - fm[r]) / (2.0 * h);
        }
    }
    j
}

/// **The paper's idealization** — the valve (5) without any limit, the law evaluated
/// continuously — linearized at the operating point of case 4:
/// - the operating point is an equilibrium of the closed loop (`u(0) = 0`, `E_f = E_f0`);
/// - every eigenvalue has a negative real part (the design is stabilizing), and the fastest
///   is of order 1e6 s⁻¹ (`docs/plant.md` §1): an explicit solver needs microsecond steps;
/// - a zero-order hold of period `T` multiplies that mode by about `1 − λT` per sample, so
///   with `|λ| T ≫ 2` the sampled loop diverges within a few samples of the fault, at any
///   practical rate (here 1 kHz).
#[test]
fn unlimited_steam_valve_loop_is_stable_only_in_continuous_time() {
    let case = paper_case(4).unwrap();
    let (mut study, op) = prepared(&case, LineReading::Single);
    study.plant = study
        .plant
        .with_machine_data(|m| m.valve_limits = ValveLimits::unlimited())
        .unwrap();
    let controls = derived_steam_valve(&study, &op, Evaluation::Continuous);
    let net = study.plant.reduce_intact().unwrap();
    let mut dx = vec![0.0; op.state.len()];
    closed_loop_derivative(
        &study.plant,
        &net,
        &op,
        &controls,
        &[0.0, 0.0],
        0.0,
        &op.state,
        &mut dx,
    )
    .unwrap();
    assert!(dx.iter().all(|v| v.abs() < 1e-9), "not an equilibrium: {dx:?}");
    let eig = jacobian(&study, &op, &controls).complex_eigenvalues();
    let max_re = eig.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    let fastest = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
    println!(
        "eigenvalues: {:?}",
        eig.iter().map(|l| (l.re, l.im)).collect::<Vec<_>>()
    );
    assert!(max_re < 0.0, "unstable linearization: max Re λ = {max_re}");
    assert!((1e5..1e8).contains(&fastest), "fastest |λ| = {fastest}");

    let period = 1e-3;
    assert!(fastest * period > 100.0);
    let controls = derived_steam_valve(&study, &op, Evaluation::Sampled { period });
    let t_on = case.fault.as_ref().unwrap().t_on;
    match simulate(
        &study.plant,
        &op,
        &controls,
        &study.scenario,
        &SimOptions::default(),
    ) {
        Ok(r) => match r.outcome {
            Outcome::LostSynchronism(l) => assert!(l.t < t_on + 20.0 * period, "lost at {}", l.t),
            Outcome::Completed => panic!("the sampled unlimited loop must diverge"),
        },
        Err(e) => assert!(e.to_string().contains("non-finite"), "{e}"),
    }
}

/// The steam-valve law scaled by `kappa` (`P_c = P_c0 + κ u(x)`), continuous.
fn scaled_steam_valve(op: &OperatingPoint, kappa: f64) -> Vec<MachineControl> {
    let design = paper_steam_valve_design().unwrap();
    design
        .controllers
        .iter()
        .zip(&op.machines)
        .map(|(c, m0)| {
            let c = c.clone();
            let law = ValveAdapter::new(Box::new(move |x: &[f64; 4]| kappa * c.control(x)), m0);
            MachineControl::steam_valve(Box::new(law), Evaluation::Continuous)
        })
        .collect()
}

/// **Why no physical valve holds the operating point: the law is conditionally stable.**
/// Linearized at the operating point of cases 4 and 5 with the law scaled by κ, the loop is
/// stable at the design gain (κ = 1) and with the droop alone (κ = 0), but unstable for
/// gains in between. A valve whose command saturates passes, for an oscillation of angle
/// amplitude `a`, the describing-function gain `κ_eff ≈ 4 (ΔP_c/2) / (π |∂u/∂δ| a)`; with
/// `|∂u/∂δ| ≈ 1e8` and a stroke `ΔP_c = 1`, amplitudes from a thousandth of a degree to tens
/// of degrees put `κ_eff` in the unstable band. So the case file's valve cannot hold even
/// the undisturbed operating point: nudged by the smallest angle whose `κ_eff` is unstable
/// (hundredths of a degree), with no fault and no disturbance, the swing must grow beyond
/// the 1° band.
#[test]
fn steam_valve_law_is_conditionally_stable_so_saturation_destabilizes_it() {
    let design = paper_steam_valve_design().unwrap();
    for k in [4, 5] {
        let case = paper_case(k).unwrap();
        let (mut study, op) = prepared(&case, LineReading::Single);
        let physical = study.clone();
        study.plant = study
            .plant
            .with_machine_data(|m| m.valve_limits = ValveLimits::unlimited())
            .unwrap();
        let abscissa = |kappa: f64| {
            let eig = jacobian(&study, &op, &scaled_steam_valve(&op, kappa)).complex_eigenvalues();
            eig.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)
        };
        assert!(abscissa(1.0) < 0.0, "case {k}: design gain");
        assert!(abscissa(0.0) < 0.0, "case {k}: droop alone");
        let unstable: Vec<f64> = (1..=10)
            .map(|e| 10f64.powi(-e))
            .filter(|&kappa| abscissa(kappa) > 0.0)
            .collect();
        assert!(!unstable.is_empty(), "case {k}: no unstable gain between 0 and 1");
        // The describing-function gain over 1e-3° … 10° of swing meets the unstable band.
        let du = linear_region_rad(&design, 0, 1.0).recip();
        let kappa_eff = |a_deg: f64| 2.0 / (std::f64::consts::PI * du * a_deg.to_radians());
        let (hi, lo) = (kappa_eff(1e-3), kappa_eff(10.0));
        assert!(
            unstable.iter().any(|&u| (lo..=hi).contains(&u)),
            "case {k}: κ_eff in [{lo:e}, {hi:e}]"
        );

        let mut study = physical;
        study.scenario.events.clear();
        study.scenario.disturbance = systems::plant::Disturbance::none();
        study.scenario.horizon = 5.0;
        // The smallest amplitude whose κ_eff is unstable: the largest unstable κ scanned.
        let nudge = 2.0 / (std::f64::consts::PI * du * unstable[0]);
        assert!(
            nudge.to_degrees() < 1.0,
            "case {k}: nudge {}°",
            nudge.to_degrees()
        );
        let mut x0 = op.state.clone();
        x0[state_index(0, StateVar::Delta)] += nudge;
        let controls = derived_steam_valve(&study, &op, STEAM_VALVE_EVALUATION);
        let r = systems::plant::simulate_from(
            &study.plant,
            &op,
            &x0,
            &controls,
            &study.scenario,
            &SimOptions::default(),
        )
        .unwrap();
        let m = run_metrics(&r, &op, &MetricsOptions::default());
        let swing = m
            .machines
            .iter()
            .map(|x| x.max_abs_delta_dev_deg)
            .fold(0.0, f64::max);
        assert!(swing > 1.0, "case {k}: the operating point held within {swing}°");
    }
}
