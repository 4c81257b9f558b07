//! Runs are bounded by construction: the metrics and verdicts come from every accepted step
//! whatever the trace keeps; the solver's record and the trace stay within their memory
//! bounds however long a segment is; what cannot finish is refused before it starts.

use systems::analysis::{design, prepare, simulate_case};
use systems::cases::{Case, ControllerKind, LineReading, paper_case};
use systems::plant::{RunMetrics, SimError};

fn run(case: &Case, kind: ControllerKind) -> systems::analysis::Run {
    let prepared = prepare(case, LineReading::Single).unwrap();
    let design = design(case, &[kind]).unwrap();
    simulate_case(case, &prepared, kind, design.as_ref(), true).unwrap()
}

fn same_metrics(a: &RunMetrics, b: &RunMetrics) {
    assert_eq!(a.stable, b.stable);
    assert_eq!(a.lost_synchronism, b.lost_synchronism);
    assert_eq!(a.settling_time, b.settling_time);
    assert_eq!(a.machines, b.machines);
}

/// `solver.record_interval` and the trace's memory bound thin the trace, never the metrics:
/// a run recorded every 50 ms, or held to a few hundred rows, has the metrics of the run
/// recorded at every step, to the bit.
#[test]
fn metrics_do_not_depend_on_what_the_trace_keeps() {
    for k in [2, 3] {
        let case = paper_case(k).unwrap();
        for kind in [ControllerKind::Derived, ControllerKind::OpenLoop] {
            let full = run(&case, kind);
            let mut coarse = case.clone();
            coarse.options.record_interval = 0.05;
            let coarse_run = run(&coarse, kind);
            assert!(coarse_run.result.trace.len() < full.result.trace.len() / 5);
            same_metrics(&coarse_run.metrics, &full.metrics);
            let mut small = case.clone();
            small.options.max_trace_bytes = 200 * systems::plant::row_bytes(case.machines.len(), 0);
            let small_run = run(&small, kind);
            assert!(
                small_run.result.trace.len() <= 200,
                "{}",
                small_run.result.trace.len()
            );
            assert!(small_run.result.trace.min_spacing > 0.0);
            same_metrics(&small_run.metrics, &full.metrics);
            // The thinned trace still spans the run, first row to last.
            let (t, tf) = (&small_run.result.trace.t, &full.result.trace.t);
            assert_eq!((t[0], t.last()), (tf[0], tf.last()));
        }
    }
}

/// A segment of a million steps is integrated in stretches (the solver's record of each at
/// most 64 MiB) and lands where one call of tight steps lands.
#[test]
fn a_long_segment_runs_in_stretches() {
    let mut case = paper_case(2).unwrap();
    case.horizon = 2.0;
    case.options.max_step = 1e-6;
    case.options.max_steps_per_segment = 5_000_000;
    case.options.stiffness_check_interval = None;
    case.options.record_interval = 1e-3;
    let stretch = systems::plant::stretch_steps(10);
    let fine = run(&case, ControllerKind::OpenLoop);
    assert!(
        fine.result.stats.accepted_steps > 2 * u64::from(stretch),
        "{} steps",
        fine.result.stats.accepted_steps
    );
    let mut reference = paper_case(2).unwrap();
    reference.horizon = 2.0;
    reference.options.rtol = 1e-12;
    reference.options.atol = 1e-13;
    let reference = run(&reference, ControllerKind::OpenLoop);
    for (a, b) in fine.result.final_state.iter().zip(&reference.result.final_state) {
        assert!((a - b).abs() < 1e-8, "{a} vs {b}");
    }
}

/// A step size no budget can carry to the end of a segment is refused at once, naming the
/// option and the numbers.
#[test]
fn a_segment_that_cannot_finish_is_refused_before_it_starts() {
    let mut case = paper_case(2).unwrap();
    case.options.max_step = 1e-7;
    case.options.max_steps_per_segment = 1_000_000;
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let started = std::time::Instant::now();
    let e = simulate_case(&case, &prepared, ControllerKind::OpenLoop, None, true).unwrap_err();
    assert!(started.elapsed().as_secs_f64() < 5.0);
    let systems::analysis::AnalysisError::Simulation { source, .. } = &e else {
        panic!("{e}")
    };
    assert!(
        matches!(
            **source,
            SimError::InvalidOption {
                option: "max_step",
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("more than max_steps_per_segment = 1000000"),
        "{e}"
    );
}
