//! Open-loop runs (constant E_f, constant P_m) of the paper's five cases, both readings of
//! the faulted line, end to end. The verdicts are predicted here from physics, not copied
//! from a run:
//!
//! **Single reading: the machines decouple until reclosing.** With line 1–2 a single
//! circuit, its bolted fault node is grounded during the fault and the line is open after
//! t1, so from t0 to t2 bus 1 and bus 2 are connected only through their own lines to the
//! infinite bus: each generator is exactly a single machine on an infinite bus. With the
//! EMF held at E'_q0 (T'd0 ≈ 7 s ≫ 1 s) its transfer limits follow from the reactances by
//! hand: fault on `P_f = E' y_g y_3 / (y_g + y_3 + y_f)` (y_f = 1/(λ_i x12) to the
//! grounded fault node, λ_1 = λ, λ_2 = 1 − λ), line open `P_o = E' / (x_g + x_3)`. Equal
//! areas then compare the kinetic energy gained by t1, `(H/ω0) ω(t1)²`, with the
//! decelerating area of the line-open system up to its unstable equilibrium
//! `δ_u = π − asin(P_m/P_o)`:
//! - ratio ≥ 2 and the one-machine trajectory (with its damping and disturbance) passes δ_u
//!   before reclosing ⇒ that machine loses synchronism;
//! - ratio ≤ 1/4 for every machine ⇒ the first swing is far inside the line-open stability
//!   region, later swings are damped (D > 0), and reclosing restores the prefault network
//!   that holds the equilibrium with a larger margin ⇒ stable;
//! - in between the classical picture is too close to call; no verdict is asserted.
//!
//! **Double reading is never more severe.** It keeps the healthy circuit (2·x12) in every
//! stage, so every stage's network is stronger than in the single reading: stable (single)
//! ⇒ stable (double).
//!
//! **Invariants of every run:** nothing moves before t0 (exact steady state); during the
//! fault every machine accelerates (the fault lowers P_e below P_m); a machine that loses
//! synchronism runs ahead (δ − δ0 > +180°), never backwards.

use systems::cases::{Case, LineReading, paper_case};
use systems::plant::{MachineControl, MetricsOptions, Outcome, SimOptions, run_metrics, simulate};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Prediction {
    Loses(usize),
    Stable,
    TooClose,
}

/// The single-reading prediction from the decoupled one-machine models.
fn single_reading_prediction(case: &Case) -> Prediction {
    let study = case.study(LineReading::Single).unwrap();
    let op = study.plant.initialize(&study.setpoints).unwrap();
    let fault = case.fault.as_ref().unwrap();
    let lambda = match fault.place {
        systems::cases::FaultPlace::Line { lambda, .. } => lambda,
        _ => unreachable!("the paper's faults are on line 1-2"),
    };
    let line = |name: &str| case.network.lines().iter().find(|l| l.name == name).unwrap().x;
    let x12 = line("1-2");
    let x3 = [line("1-3"), line("2-3")];
    let mut ratios = Vec::new();
    for (i, m) in case.machines.iter().enumerate() {
        let e = op.machines[i].e_q_prime0;
        let p_m = op.machines[i].p_m0;
        let x_g = m.x_d_prime + m.x_t;
        let lam_i = if i == 0 { lambda } else { 1.0 - lambda };
        let (y_g, y_3, y_f) = (1.0 / x_g, 1.0 / x3[i], 1.0 / (lam_i * x12));
        let p_f = e * y_g * y_3 / (y_g + y_3 + y_f);
        let p_o = e / (x_g + x3[i]);
        let delta_u = std::f64::consts::PI - (p_m / p_o).asin();
        // One-machine swing equation, RK2 at 10 µs, from t0 to t2.
        let d = case.disturbance.d[i];
        let acc = |t: f64, delta: f64, w: f64| {
            let p = if t < fault.t_open { p_f } else { p_o };
            case.omega0 / (2.0 * m.h) * (p_m - p * delta.sin()) - m.d / (2.0 * m.h) * w + d
        };
        let (mut t, mut delta, mut w) = (fault.t_on, op.machines[i].delta0, 0.0);
        let dt = 1e-5;
        let mut ratio = None;
        let mut passed = false;
        while t < fault.t_reclose.unwrap() {
            if ratio.is_none() && t >= fault.t_open {
                let ke = m.h / case.omega0 * w * w;
                let a_dec = p_o * (delta.cos() - delta_u.cos()) - p_m * (delta_u - delta);
                ratio = Some(ke / a_dec);
            }
            let k1 = acc(t, delta, w);
            let (dm, wm) = (delta + 0.5 * dt * w, w + 0.5 * dt * k1);
            let k2 = acc(t + 0.5 * dt, dm, wm);
            delta += dt * wm;
            w += dt * k2;
            t += dt;
            passed |= delta > delta_u;
        }
        let ratio = ratio.unwrap();
        if ratio >= 2.0 && passed {
            return Prediction::Loses(i);
        }
        ratios.push(ratio);
    }
    if ratios.iter().all(|&r| r <= 0.25) {
        Prediction::Stable
    } else {
        Prediction::TooClose
    }
}

#[test]
fn open_loop_verdicts_follow_the_physics() {
    let open: Vec<_> = (0..2).map(|_| MachineControl::open_loop()).collect();
    let mut asserted = 0;
    for k in 1..=5 {
        let case = paper_case(k).unwrap();
        let fault = case.fault.clone().unwrap();
        let prediction = single_reading_prediction(&case);
        let mut single_stable = None;
        for reading in [LineReading::Single, LineReading::Double] {
            let study = case.study(reading).unwrap();
            let op = study.plant.initialize(&study.setpoints).unwrap();
            let run = simulate(&study.plant, &op, &open, &study.scenario, &SimOptions::default()).unwrap();
            let tr = &run.trace;
            let metrics = run_metrics(&run, &op, &MetricsOptions::default());
            let label = format!("case {k} {}", reading.name());
            // Steady before the fault.
            for (i, m) in tr.machines.iter().enumerate() {
                for (j, &t) in tr.t.iter().enumerate() {
                    if t <= fault.t_on {
                        assert!(
                            (m.delta_deg[j] - op.machines[i].delta0.to_degrees()).abs() < 1e-9,
                            "{label}"
                        );
                        assert!(m.omega[j].abs() < 1e-9, "{label}");
                    }
                }
            }
            // Acceleration during the fault.
            let j1 = tr.t.iter().position(|&t| t >= fault.t_open).unwrap();
            for (i, m) in tr.machines.iter().enumerate() {
                assert!(
                    m.omega[j1] > 0.0,
                    "{label}: machine {i} must accelerate during the fault"
                );
            }
            // Forward loss of synchronism.
            if let Outcome::LostSynchronism(l) = run.outcome {
                let last = tr.len() - 1;
                let dev = tr.machines[l.machine].delta_deg[last] - op.machines[l.machine].delta0.to_degrees();
                assert!(dev > 180.0, "{label}: runs ahead, got {dev}");
                assert!(l.t > fault.t_on && l.t < case.horizon);
            }
            assert!(metrics.machines.iter().all(|m| m.max_abs_omega.is_finite()));
            match reading {
                LineReading::Single => {
                    single_stable = Some(run.is_stable());
                    match prediction {
                        Prediction::Loses(i) => {
                            asserted += 1;
                            match run.outcome {
                                Outcome::LostSynchronism(l) => assert_eq!(l.machine, i, "{label}"),
                                Outcome::Completed => panic!("{label}: machine {i} must lose synchronism"),
                            }
                        }
                        Prediction::Stable => {
                            asserted += 1;
                            assert!(run.is_stable(), "{label}: predicted stable");
                        }
                        Prediction::TooClose => {}
                    }
                }
                LineReading::Double => {
                    if single_stable == Some(true) {
                        asserted += 1;
                        assert!(
                            run.is_stable(),
                            "{label}: stronger than the stable single reading"
                        );
                    }
                }
            }
        }
    }
    // The physics must actually decide most runs, or this test says little.
    assert!(asserted >= 6, "only {asserted} verdicts were predicted");
}
