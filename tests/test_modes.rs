//! The small-signal modes of a scenario's closed loop (`systems::analysis::modes`,
//! docs/analysis.md "`pgdsl modes`: modes of the closed loop"): against the closed form of a
//! single machine on an infinite bus, and against what the simulations of IEEE 39 show.

use std::path::{Path, PathBuf};

use systems::analysis::{ModalAnalysis, design, modes, prepare};
use systems::cases::{Case, ControllerKind, LineReading};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn analysis(scenario: &str, kind: ControllerKind, described: usize) -> ModalAnalysis {
    let case = Case::load(root().join("data/scenarios").join(scenario)).unwrap();
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let designed = design(&case, &case.controller.run).unwrap();
    modes(&case, &prepared, kind, designed.as_ref(), described).unwrap()
}

/// The paper's machine with `x_d = x'_d` on an infinite bus, its field and turbine held: the
/// turbine and valve are frozen (left out), `E'_q` decays alone at `−1/T'd0`, and the swing is
/// `δ'' = −(ω0/2H) (E'_q V cos δ0 / X) δ`, undamped (D = 0), with `X = x'_d + 0.8 ∥ 0.8`.
#[test]
fn a_machine_on_an_infinite_bus_has_its_closed_form_modes() {
    let case = Case::load(root().join("data/scenarios/smib_classical.toml")).unwrap();
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let a = modes(&case, &prepared, ControllerKind::OpenLoop, None, 2).unwrap();
    let (m, op) = (&case.machines[0], &prepared.op.machines[0]);
    let x = m.x_d_prime + 0.4;
    let k_s = op.e_q_prime0 * op.delta0.cos() / x;
    let swing = (case.omega0 * k_s / (2.0 * m.h)).sqrt();
    assert_eq!((a.states, a.frozen_states), (3, 2), "{a:?}");
    assert!(a.residual < 1e-12, "{a:?}");
    assert_eq!(a.modes.len(), 2, "{a:?}");
    let (pair, decay) = (&a.modes[0], &a.modes[1]);
    assert!(
        pair.real.abs() < 1e-7 && (pair.imag / swing - 1.0).abs() < 1e-7,
        "{pair:?} against ±j{swing}"
    );
    assert!(
        (decay.real + 1.0 / m.t_d0).abs() < 1e-7 && decay.imag == 0.0,
        "{decay:?}"
    );
    assert_eq!(a.unstable().count(), 0, "an undamped swing is not unstable");
    // The swing is shared by δ and ω, the decay is E'_q's own.
    let names = |m: &systems::analysis::Mode| -> Vec<String> {
        m.participation.iter().map(|p| p.state.clone()).collect()
    };
    assert_eq!(names(pair)[..2], ["delta", "omega"]);
    assert!((pair.participation[0].factor - 0.5).abs() < 1e-6, "{pair:?}");
    assert_eq!(names(decay)[0], "e_q_prime");
}

/// IEEE 39 with the practical design: on the one-axis machines it was made for, every mode of
/// the derived closed loop is stable (the run settles); on GENROU machines the field loop is
/// unstable at the steady state itself, its fastest modes carried by `E'_q` and the d-axis
/// damper flux `ψ_kd` (the run is a limit cycle between the field limits), while the standard
/// controls are stable on both.
#[test]
fn the_practical_design_is_stable_on_its_model_and_unstable_on_genrou() {
    let one_axis = analysis("ieee39_practical.toml", ControllerKind::Derived, 1);
    assert_eq!(one_axis.unstable().count(), 0, "{:?}", &one_axis.modes[..3]);
    let genrou = analysis("ieee39_practical_detailed.toml", ControllerKind::Derived, 1);
    let unstable: Vec<_> = genrou.unstable().collect();
    assert!(!unstable.is_empty());
    let fastest = unstable[0];
    assert!(fastest.real > 100.0, "{fastest:?}");
    let states: Vec<&str> = fastest.participation.iter().map(|p| p.state.as_str()).collect();
    assert!(
        states[..2].contains(&"machine.e_q_prime") && states[..2].contains(&"machine.psi_kd"),
        "{fastest:?}"
    );
    for scenario in ["ieee39_practical.toml", "ieee39_practical_detailed.toml"] {
        let standard = analysis(scenario, ControllerKind::Standard, 0);
        assert_eq!(
            standard.unstable().count(),
            0,
            "{scenario}: {:?}",
            &standard.modes[..3]
        );
    }
}

/// NPCC's practical scenario has two pairs of designed machines on one bus (23_1 and 23_2,
/// 54_1 and 54_2): their voltage loops' two integrators regulate one voltage, and the
/// difference of their ζ is a zero mode. With a reactive droop `X_c` in the voltage error
/// (`[controller.voltage_loop] reactive_droop`, docs/theory.md §8) the two zero modes leave
/// and only the reference angle of a network without an infinite bus stays. In the run, the
/// fault leaves 23_1 and 23_2 with reactive powers pulled apart by 1.7 p.u. that nothing
/// brings back (measured +0.94 and −0.76 p.u. at 10 s); with the droop both end within
/// 0.02 p.u. of their prefault values, and the run settles sooner.
#[test]
fn a_reactive_droop_fixes_the_split_of_two_machines_on_one_bus() {
    let case = Case::load(root().join("data/scenarios/npcc_practical.toml")).unwrap();
    let mut droop = case.clone();
    let vl = droop.controller.voltage_loop.as_mut().unwrap();
    assert_eq!(vl.reactive_droop, 0.0);
    vl.reactive_droop = 0.05;
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let designed = design(&case, &case.controller.run).unwrap();
    let zero_modes = |c: &Case| {
        let a = modes(c, &prepared, ControllerKind::Derived, designed.as_ref(), 0).unwrap();
        assert_eq!(a.unstable().count(), 0, "{:?}", a.modes.first());
        a.modes.iter().filter(|m| m.damping_ratio.is_none()).count()
    };
    assert_eq!(zero_modes(&case), 3);
    assert_eq!(zero_modes(&droop), 1);
    // Each machine's change of reactive power at 10 s, 23_1's and 23_2's, and the settling time.
    let run = |c: &Case| {
        let run =
            systems::analysis::simulate_case(c, &prepared, ControllerKind::Derived, designed.as_ref(), true)
                .unwrap();
        assert!(run.metrics.settled, "{}", run.metrics.verdict());
        let at = |name: &str| {
            let k = (prepared.study.plant.machines().iter())
                .position(|m| m.name == name)
                .unwrap();
            let q = &run.result.trace.machines[k].q_e;
            q[q.len() - 1] - q[0]
        };
        (at("23_1"), at("23_2"), run.metrics.settling_time.unwrap())
    };
    let (q1, q2, _) = run(&case);
    assert!((q1 - q2).abs() > 1.5, "{q1} {q2}");
    // Measured 0.0168 and 0.0004 p.u., settled at 4.70 s (5.17 s without the droop).
    let (q1, q2, settled) = run(&droop);
    assert!(q1.abs() < 0.02 && q2.abs() < 0.02, "{q1} {q2}");
    assert!(settled < 5.0, "{settled}");
}

/// NPCC's practical design on GENROU machines (`npcc_practical_detailed.toml`): every mode of
/// the derived closed loop is stable, as the data put no right-half-plane zero in the field's
/// path (docs/models.md §7), while the standard controls keep the slow unstable mode of the two
/// IEEEX1 on bus 23.
#[test]
fn npcc_practical_design_is_stable_on_genrou() {
    let derived = analysis("npcc_practical_detailed.toml", ControllerKind::Derived, 1);
    assert_eq!(derived.unstable().count(), 0, "{:?}", derived.modes.first());
    let standard = analysis("npcc_practical_detailed.toml", ControllerKind::Standard, 1);
    let unstable: Vec<_> = standard.unstable().collect();
    assert_eq!(unstable.len(), 1, "{unstable:?}");
    assert!(
        unstable[0].participation[0].machine.starts_with("23_"),
        "{unstable:?}"
    );
}
