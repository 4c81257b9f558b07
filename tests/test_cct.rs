//! Critical clearing times (`systems::analysis::cct`): against the equal-area criterion on the
//! classical single machine (the scenario file `data/scenarios/smib_classical.toml`, the
//! system of `tests/test_plant_smib.rs`), the bracket checks and the non-monotonicity report
//! of the search, the sequence's rules for the reclosing, and closed loop against open loop
//! on the paper's cases where the physics orders them.

use std::path::{Path, PathBuf};

use systems::analysis::{
    Cct, CctOptions, CctStatus, ClearingSequence, Prepared, Reclosing, case_cct, controls,
    critical_clearing_time, design, prepare,
};
use systems::cases::{Case, ControlLoop, ControllerKind, FaultPlace, LineReading, paper_case};
use systems::design_file::DesignedLoop;
use systems::plant::{
    EventAction, LossOfSynchronism, MachineControl, Outcome, Scenario, SimOptions, simulate,
};

const READINGS: [LineReading; 2] = [LineReading::Single, LineReading::Double];

fn smib_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenarios/smib_classical.toml")
}

/// Time after `t_on` at which the fault-on trajectory (the fault never cleared) reaches
/// `angle` (rad), interpolated between recorded steps.
fn time_to_angle(case: &Case, p: &Prepared, angle: f64) -> f64 {
    let t_on = case.fault.as_ref().unwrap().t_on;
    let mut sc = Scenario::new(t_on + 1.0);
    let id = sc.add_fault(p.study.scenario.faults[0]);
    sc.at(t_on, EventAction::FaultOn(id));
    let opts = SimOptions {
        max_step: 1e-4,
        ..case.options.clone()
    };
    let run = simulate(&p.study.plant, &p.op, &[MachineControl::open_loop()], &sc, &opts).unwrap();
    let (t, d) = (&run.trace.t, &run.trace.machines[0].delta_deg);
    let target = angle.to_degrees();
    let k = d
        .iter()
        .position(|&v| v >= target)
        .expect("the fault-on trajectory reaches δ_cr");
    t[k - 1] + (target - d[k - 1]) / (d[k] - d[k - 1]) * (t[k] - t[k - 1]) - t_on
}

/// Equal areas: `(P_post − P_f) cos δ_cr = P_m (δ_max − δ0) + P_post cos δ_max − P_f cos δ0`,
/// `δ_max = π − asin(P_m/P_post)`.
fn critical_angle(p_m: f64, p_f: f64, p_post: f64, delta0: f64) -> f64 {
    let delta_max = std::f64::consts::PI - (p_m / p_post).asin();
    ((p_m * (delta_max - delta0) + p_post * delta_max.cos() - p_f * delta0.cos()) / (p_post - p_f)).acos()
}

fn smib_cct(case: &Case) -> (Prepared, Cct) {
    let p = prepare(case, LineReading::Single).unwrap();
    let cct = case_cct(case, &p, ControllerKind::OpenLoop, None, &CctOptions::default()).unwrap();
    (p, cct)
}

/// The classical machine: `E'_q` is constant, so the swing equation is exactly the textbook
/// one. Fault in the middle of line a cleared by opening it (permanent outage): transfer
/// reactances by hand — prefault `x'_d + x_L/2`, fault on `y_g y_L/(y_g + y_L + y_f)` with
/// `y_f = 1/(λ x_L)`, postfault `x'_d + x_L`. The bisection's CCT must lie within its tolerance
/// below the time the fault-on trajectory takes to the equal-area critical angle.
#[test]
fn smib_line_fault_cct_is_the_equal_area_clearing_time() {
    let case = Case::load(smib_path()).unwrap();
    let (p, cct) = smib_cct(&case);
    let m = &case.machines[0];
    let x_g = m.x_d_prime + m.x_t;
    let x_l = case.network.lines()[0].x;
    let FaultPlace::Line { lambda, .. } = case.fault.as_ref().unwrap().place else {
        panic!("a line fault")
    };
    let (e, delta0, p_m) = (
        p.op.machines[0].e_q_prime0,
        p.op.machines[0].delta0,
        p.op.machines[0].p_m0,
    );
    assert!(
        (p_m - e / (x_g + x_l / 2.0) * delta0.sin()).abs() < 1e-10,
        "prefault P_max"
    );
    let (y_g, y_l, y_f) = (1.0 / x_g, 1.0 / x_l, 1.0 / (lambda * x_l));
    let p_f = e * y_g * y_l / (y_g + y_l + y_f);
    let p_post = e / (x_g + x_l);
    let delta_cr = critical_angle(p_m, p_f, p_post, delta0);
    let t_eac = time_to_angle(&case, &p, delta_cr);
    println!(
        "SMIB line fault: δ_cr = {:.4}°, equal-area clearing time {t_eac:.6} s, bisection {:?} bracket [{:?}, {:?}] in {} runs",
        delta_cr.to_degrees(),
        cct.status,
        cct.cct,
        cct.unstable_from,
        cct.runs()
    );
    assert_eq!(cct.status, CctStatus::Found);
    let (lo, hi) = (cct.cct.unwrap(), cct.unstable_from.unwrap());
    assert!(hi - lo <= CctOptions::default().tolerance);
    assert!(
        lo - 1e-6 <= t_eac && t_eac <= hi + 1e-6,
        "equal-area {t_eac:.6} s outside the bracket [{lo:.6}, {hi:.6}]"
    );
    assert!(!cct.non_monotonic);
}

/// A bolted fault at the machine's bus, removed without a line outage: `P_e = 0` while it
/// lasts, so `δ = δ0 + (ω0 P_m/4H) t²` and the CCT has the closed form
/// `sqrt(4H (δ_cr − δ0)/(ω0 P_m))` with the prefault network after clearing.
#[test]
fn smib_bus_fault_cct_has_the_closed_form() {
    let text = std::fs::read_to_string(smib_path())
        .unwrap()
        .replace("line = \"a\"\nlambda = 0.5", "bus = \"S\"");
    let case = Case::parse(&text, &smib_path()).unwrap();
    let (p, cct) = smib_cct(&case);
    let m = &case.machines[0];
    let x_pre = m.x_d_prime + m.x_t + 0.5 * case.network.lines()[0].x;
    let (e, delta0, p_m) = (
        p.op.machines[0].e_q_prime0,
        p.op.machines[0].delta0,
        p.op.machines[0].p_m0,
    );
    let delta_cr = critical_angle(p_m, 0.0, e / x_pre, delta0);
    let t_closed = (4.0 * m.h * (delta_cr - delta0) / (case.omega0 * p_m)).sqrt();
    println!(
        "SMIB bus fault: closed form {t_closed:.6} s, bisection [{:?}, {:?}]",
        cct.cct, cct.unstable_from
    );
    let (lo, hi) = (cct.cct.unwrap(), cct.unstable_from.unwrap());
    assert!(lo - 1e-6 <= t_closed && t_closed <= hi + 1e-6);
}

/// At its own duration the sequence is the case's scenario: same events, same horizon.
#[test]
fn the_nominal_duration_reproduces_every_case_scenario() {
    for k in 1..=5 {
        let case = paper_case(k).unwrap();
        for reading in READINGS {
            let study = case.study(reading).unwrap();
            let seq = ClearingSequence::from_study(&case, &study, Reclosing::KeepOpenInterval).unwrap();
            let sc = seq.scenario(seq.nominal_duration);
            let mut a = sc.events.clone();
            let mut b = study.scenario.events.clone();
            for v in [&mut a, &mut b] {
                v.sort_by(|x, y| x.t.total_cmp(&y.t));
            }
            assert_eq!(sc.faults, study.scenario.faults, "case {k} {reading:?}");
            assert_eq!(a.len(), b.len());
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.action, y.action);
                assert!((x.t - y.t).abs() < 1e-12, "case {k}: {x:?} vs {y:?}");
            }
            assert!((sc.horizon - study.scenario.horizon).abs() < 1e-12);
        }
    }
}

fn reclose_time(sc: &Scenario) -> Option<f64> {
    sc.events
        .iter()
        .find(|e| matches!(e.action, EventAction::CloseLine(_)))
        .map(|e| e.t)
}

/// Case 1: fault at 0.1 s, open at 0.25 s, reclose at 1.0 s, horizon 6 s.
#[test]
fn the_reclosing_and_the_horizon_move_as_documented() {
    let case = paper_case(1).unwrap();
    let study = case.study(LineReading::Single).unwrap();
    let keep = ClearingSequence::from_study(&case, &study, Reclosing::KeepOpenInterval).unwrap();
    let fixed = ClearingSequence::from_study(&case, &study, Reclosing::KeepTime).unwrap();
    let sc = keep.scenario(0.3);
    // Cleared at 0.4 s: the 0.75 s open interval and the 5.75 s after clearing are kept.
    assert!((reclose_time(&sc).unwrap() - 1.15).abs() < 1e-12);
    assert!((sc.horizon - 6.15).abs() < 1e-12);
    assert_eq!(keep.max_duration(), f64::INFINITY);
    let sc = fixed.scenario(0.3);
    assert!((reclose_time(&sc).unwrap() - 1.0).abs() < 1e-12);
    assert!((fixed.max_duration() - 0.9).abs() < 1e-12);
    // Zero duration: the clearing action alone at t_on, after the fault in event order.
    let sc = keep.scenario(0.0);
    let at_t_on: Vec<EventAction> = sc
        .events
        .iter()
        .filter(|e| e.t == 0.1)
        .map(|e| e.action)
        .collect();
    assert!(matches!(
        at_t_on[..],
        [
            EventAction::FaultOn(_),
            EventAction::OpenLine(_),
            EventAction::FaultOff(_)
        ]
    ));
}

/// The fault duration of a scenario built by a sequence.
fn duration(sc: &Scenario) -> f64 {
    let t = |f: fn(&EventAction) -> bool| sc.events.iter().find(|e| f(&e.action)).unwrap().t;
    t(|a| matches!(a, EventAction::FaultOff(_))) - t(|a| matches!(a, EventAction::FaultOn(_)))
}

fn loss() -> Option<LossOfSynchronism> {
    Some(LossOfSynchronism {
        t: 1.0,
        machine: 0,
        threshold_deg: 180.0,
    })
}

/// The search on given stability maps: a bracket that fails at either end is reported, and
/// stability regained after a loss is flagged while the first boundary is found.
#[test]
fn the_bracket_is_checked_and_non_monotonicity_reported() {
    let case = paper_case(2).unwrap();
    let seq = ClearingSequence::from_study(
        &case,
        &case.study(LineReading::Single).unwrap(),
        Reclosing::default(),
    )
    .unwrap();
    let opts = CctOptions::default();
    let search = |stable: fn(f64) -> bool| {
        critical_clearing_time(&seq, &opts, |sc| {
            Ok::<_, ()>(if stable(duration(sc)) { None } else { loss() })
        })
        .unwrap()
    };
    let c = search(|_| false);
    assert_eq!((c.status, c.cct), (CctStatus::UnstableWithoutFault, None));
    let c = search(|_| true);
    assert_eq!((c.status, c.cct), (CctStatus::AtLeastUpper, Some(opts.upper)));
    let c = search(|d| d < 0.2345);
    assert_eq!(c.status, CctStatus::Found);
    assert!(c.cct.unwrap() <= 0.2345 && 0.2345 <= c.unstable_from.unwrap());
    assert!(c.unstable_from.unwrap() - c.cct.unwrap() <= opts.tolerance);
    assert!(!c.non_monotonic);
    let c = search(|d| d < 0.2345 || (0.55..0.65).contains(&d));
    assert!(c.non_monotonic, "stable again at 0.6 s");
    assert!(
        c.regained.iter().any(|d| (d - 0.6).abs() < 1e-12),
        "{:?}",
        c.regained
    );
    assert!(c.cct.unwrap() <= 0.2345 && 0.2345 <= c.unstable_from.unwrap());
    let bad = CctOptions {
        tolerance: 0.0,
        ..opts
    };
    let e = critical_clearing_time(&seq, &bad, |_| Ok::<_, ()>(None)).unwrap_err();
    assert!(matches!(
        e,
        systems::analysis::CctError::Options { option: "tol", .. }
    ));
}

/// A tolerance below the floor is rejected with the floor named; and the bisection ends when
/// the bracket's ends are adjacent floats, even where the float spacing exceeds the tolerance
/// (durations of 1e12 s): it used to loop for ever there.
#[test]
fn the_bisection_always_ends() {
    let seq = ClearingSequence::from_study(
        &paper_case(1).unwrap(),
        &prepare(&paper_case(1).unwrap(), LineReading::Single)
            .unwrap()
            .study,
        Reclosing::default(),
    )
    .unwrap();
    let tiny = CctOptions {
        tolerance: 2e-17,
        ..CctOptions::default()
    };
    match critical_clearing_time(&seq, &tiny, |_| Ok::<_, ()>(None)).unwrap_err() {
        systems::analysis::CctError::Options { option, problem } => {
            assert_eq!(option, "tol");
            assert!(problem.contains("below 1e-6 s"), "{problem}");
        }
        e => panic!("{e:?}"),
    }
    let huge = CctOptions {
        tolerance: systems::analysis::cct::MIN_TOLERANCE,
        upper: 1e12,
        ..CctOptions::default()
    };
    let boundary = 5e11 + 0.3;
    let runs = std::sync::atomic::AtomicUsize::new(0);
    let c = critical_clearing_time(&seq, &huge, |sc| {
        runs.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let duration = sc.horizon - seq.post_clearing - seq.t_on;
        Ok::<_, ()>(
            (duration > boundary).then_some(systems::plant::LossOfSynchronism {
                t: 1.0,
                machine: 0,
                threshold_deg: 180.0,
            }),
        )
    })
    .unwrap();
    let runs = runs.into_inner();
    assert!(runs < 200, "{runs} runs");
    let (lo, hi) = (c.cct.unwrap(), c.unstable_from.unwrap());
    assert!(
        lo <= boundary + 1e-3 && hi >= boundary - 1e-3 && hi - lo < 1e-3,
        "[{lo}, {hi}]"
    );
}

/// `∂u/∂x_k` of subsystem `i`'s generated law at the origin, by a step deep inside its linear
/// region (the steam-valve law saturates beyond nanoradians).
fn law_slope(design: &DesignedLoop, i: usize, k: usize) -> f64 {
    const H: f64 = 1e-13;
    match (design.excitation(), design.steam_valve()) {
        (Some(d), _) => {
            let mut x = [0.0; 3];
            x[k] = H;
            (d.controllers[i].control(&x) - d.controllers[i].control(&[0.0; 3])) / H
        }
        (_, Some(d)) => {
            let mut x = [0.0; 4];
            x[k] = H;
            (d.controllers[i].control(&x) - d.controllers[i].control(&[0.0; 4])) / H
        }
        _ => unreachable!("a derived design"),
    }
}

/// Whether the open loop's loss at `duration` is a first-swing loss: the machine that falls out
/// of step never swings back (ω > 0) between the fault and the loss.
fn first_swing_loss(case: &Case, p: &Prepared, duration: f64) -> bool {
    let seq = ClearingSequence::from_study(case, &p.study, Reclosing::default()).unwrap();
    let open = controls(case, p, ControllerKind::OpenLoop, None).unwrap();
    let run = simulate(
        &p.study.plant,
        &p.op,
        &open,
        &seq.scenario(duration),
        &case.options,
    )
    .unwrap();
    let Outcome::LostSynchronism(l) = run.outcome else {
        return false;
    };
    let t_on = seq.t_on;
    run.trace
        .t
        .iter()
        .zip(&run.trace.machines[l.machine].omega)
        .filter(|(t, _)| **t > t_on + 1e-3 && **t < l.t)
        .all(|(_, w)| *w > 0.0)
}

/// CCT of the derived law against the open loop on the paper's cases, asserted only where the
/// physics orders them — and each premise is checked here, not assumed:
///
/// - **excitation (cases 1–3): field forcing.** The derived law (49) through (62) is linear with
///   `g_δ > 0`, `g_ω > 0`, `g_P < 0` (checked from the generated law): while a fault accelerates
///   the machine and collapses `P_e`, every term demands more field, so `E_f` goes to its
///   ceiling (6 against `E_f0` ≈ 1.5–2.6) within milliseconds, `E'_q` rises during and after the
///   fault and with it the post-fault transfer capability — a larger decelerating area than the
///   open loop's constant `E_f0` for the same fault. So `CCT_derived > CCT_open` on every case
///   and reading.
/// - **steam valve (cases 4–5): fast valving.** The law (84) closes the valve when the angle
///   and speed rise (`∂u/∂δ < 0`, `∂u/∂ω < 0`, checked), so `P_m` falls behind `T_m` during
///   the first swing: a smaller accelerating area. That orders the CCTs only where the open
///   loop's limit *is* a first-swing loss (checked at its first unstable duration). After the
///   first swing the law is a relay with a limit cycle of tens of degrees (docs/cases.md), which
///   no argument bounds, so where the open loop is lost on a later swing nothing is asserted.
#[test]
fn closed_loop_cct_exceeds_open_loop_where_the_physics_says_so() {
    let options = CctOptions {
        tolerance: 2e-3,
        ..CctOptions::default()
    };
    println!("case   reading  derived CCT s   open-loop CCT s   asserted");
    for k in 1..=5 {
        let case = paper_case(k).unwrap();
        let the_design = design(&case, &[ControllerKind::Derived]).unwrap().unwrap();
        for reading in READINGS {
            let p = prepare(&case, reading).unwrap();
            let derived = case_cct(&case, &p, ControllerKind::Derived, Some(&the_design), &options).unwrap();
            let open = case_cct(&case, &p, ControllerKind::OpenLoop, None, &options).unwrap();
            let lower = |c: &Cct| c.cct.unwrap_or(0.0);
            let (premise, why) = match case.control_loop {
                ControlLoop::Excitation => {
                    let forcing = (0..2).all(|i| {
                        law_slope(&the_design, i, 0) > 0.0
                            && law_slope(&the_design, i, 1) > 0.0
                            && law_slope(&the_design, i, 2) < 0.0
                    });
                    (forcing, "field forcing")
                }
                ControlLoop::SteamValve => {
                    let closes = (0..2)
                        .all(|i| law_slope(&the_design, i, 0) < 0.0 && law_slope(&the_design, i, 1) < 0.0);
                    let first = open.unstable_from.is_some_and(|d| first_swing_loss(&case, &p, d));
                    (
                        closes && first,
                        if first {
                            "fast valving, first-swing loss"
                        } else {
                            "open loop lost on a later swing"
                        },
                    )
                }
                ControlLoop::SteamValveAccel => unreachable!("the paper's cases 1-5 use the paper's loops"),
            };
            println!(
                "case{k}  {:<7}  {:>8.4} {:<6} {:>8.4} {:<6}   {} ({why})",
                reading.name(),
                lower(&derived),
                if derived.status == CctStatus::AtLeastUpper {
                    "(>=)"
                } else {
                    ""
                },
                lower(&open),
                if open.status == CctStatus::AtLeastUpper {
                    "(>=)"
                } else {
                    ""
                },
                if premise { "yes" } else { "no" }
            );
            assert!(
                !derived.non_monotonic && !open.non_monotonic,
                "case {k} {reading:?}: monotonic on the scan"
            );
            if case.control_loop == ControlLoop::Excitation {
                assert!(
                    premise,
                    "case {k}: the derived excitation law must force the field"
                );
            }
            if premise {
                assert_eq!(
                    open.status,
                    CctStatus::Found,
                    "case {k} {reading:?}: the open loop's CCT is bracketed"
                );
                assert!(
                    lower(&derived) > open.unstable_from.unwrap(),
                    "case {k} {reading:?}: CCT derived {:?} vs open loop [{:?}, {:?}]",
                    derived.cct,
                    open.cct,
                    open.unstable_from
                );
            }
        }
    }
}
