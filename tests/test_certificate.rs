//! The certificate along simulated trajectories of the full plant (1)–(13):
//! with field limits and saturation disabled, the excitation closed loop
//! keeps its dissipation inequality at every recorded instant where the
//! plant's true interconnection obeys the declared bound (93); with the
//! limits of Section 5 enabled, the instants where they bind are reported.

use systems::cases::{LineReading, paper_case};
use systems::certificate;
use systems::design_file::PAPER_EXCITATION;
use systems::models::Excitation;
use systems::plant::{
    Evaluation, ExcitationAdapter, FieldLimits, MachineControl, Plant, Scenario, SimOptions, simulate,
};

/// Case 2 (the moderate operating point) with the derived excitation law on
/// every machine; `limits` and `saturation` switch the unmodelled effects.
fn run(limits: bool, saturation: bool) -> certificate::Certificate {
    let case = paper_case(2).expect("case 2 loads");
    let study = case.study(LineReading::Single).expect("study");
    let plant: Plant = study
        .plant
        .with_machine_data(|m| {
            if !limits {
                m.field_limits = FieldLimits::unlimited();
            }
        })
        .expect("plant")
        .with_saturation(saturation);
    let op = plant.initialize(&study.setpoints).expect("initial state");
    let design = PAPER_EXCITATION.load().expect("design file");
    let designed = design.interconnect::<Excitation>().expect("design");
    let controls: Vec<MachineControl> = designed
        .controllers
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let c = c.clone();
            let law = Box::new(move |x: &[f64; 3]| c.control(x));
            let adapter = ExcitationAdapter::new(law, &plant.machines()[i], &op.machines[i]);
            MachineControl::excitation(Box::new(adapter), Evaluation::Continuous)
        })
        .collect();
    let scenario: Scenario = Scenario {
        horizon: 3.0,
        ..study.scenario.clone()
    };
    let result = simulate(&plant, &op, &controls, &scenario, &SimOptions::default()).expect("simulation");
    assert!(
        result.is_stable(),
        "the derived law holds case 2: {:?}",
        result.outcome
    );
    certificate::excitation(
        &plant,
        &op,
        &designed,
        &[0, 1],
        &[None, None],
        &result.trace,
        &scenario.disturbance,
    )
    .expect("certificate")
}

#[test]
fn dissipation_holds_where_its_assumptions_hold() {
    let cert = run(false, false);
    for (i, m) in cert.machines.iter().enumerate() {
        let exceeded: f64 = m.bound_exceeded.iter().map(|iv| iv.end - iv.start).sum();
        println!(
            "machine {}: {} samples, worst slack {:.3e} where assumed ({} violations); bound (93) exceeded {exceeded:.3} s in {} interval(s); limits never bind: {}",
            i + 1,
            m.samples,
            m.worst_slack,
            m.violations,
            m.bound_exceeded.len(),
            m.limits_binding.is_empty()
        );
        assert_eq!(
            m.violations,
            0,
            "machine {}: the certificate fails where it should hold",
            i + 1
        );
        assert!(m.limits_binding.is_empty(), "limits are disabled");
        // Not vacuous: most of the run satisfies the assumptions.
        assert!(m.worst_slack.is_finite(), "some instants satisfy the assumptions");
    }
    println!(
        "L2: ∫|y|² = {:.3e}, ∫|d|² = {:.3e}, ratio {:.3e} beside μ = {:.3e}",
        cert.l2.output_energy, cert.l2.disturbance_energy, cert.l2.ratio, cert.l2.mu
    );
}

#[test]
fn binding_limits_are_reported_not_hidden() {
    let cert = run(true, true);
    let bound: usize = cert.machines.iter().map(|m| m.limits_binding.len()).sum();
    for (i, m) in cert.machines.iter().enumerate() {
        let binding: f64 = m.limits_binding.iter().map(|iv| iv.end - iv.start).sum();
        println!(
            "machine {}: limits bind {binding:.3} s in {} interval(s); violations {} where assumed, {} overall",
            i + 1,
            m.limits_binding.len(),
            m.violations,
            m.violations_all
        );
    }
    // The derived law is high-gain: a three-phase fault drives its field command past the
    // paper's −3 ≤ E_f ≤ 6 (the unlimited run above needs far more), so the limits must bind.
    assert!(
        bound > 0,
        "the field limits bind during the fault and must be reported"
    );
}

/// The certificate says why the bound (93) is exceeded: without saturation the model's own
/// interconnection (16) is all there is; with it, the prefault steady state (where the bound
/// is zero) is over the bound by the saturation term alone.
#[test]
fn the_reason_for_an_exceeded_bound_is_reported() {
    for m in &run(false, false).machines {
        assert_eq!(m.bound_exceeded_by.saturation, 0);
    }
    let with = run(false, true);
    for m in &with.machines {
        let by = m.bound_exceeded_by;
        assert!(by.saturation > 0, "{by:?}");
        let instants = m.bound_exceeded.len();
        assert!(instants > 0);
    }
}
