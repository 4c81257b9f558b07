//! What the step cap and the tolerances of a scenario cost in time and accuracy
//! (docs/performance.md, "Networks with their standard models and controls" and "The
//! practical scenarios' tolerances").
//!
//! `cargo run --release --example step_cap -- data/scenarios/npcc.toml [derived]` runs the
//! scenario's `standard` controller (or the one named) over 10 s at a few (rtol, max_step)
//! pairs (atol = rtol / 100), with the rest of the scenario's `[solver]` settings, and
//! compares each with a reference run at rtol 1e-11 and a 1 ms cap: the largest difference of
//! the angles (relative to the centre of inertia, or to the infinite bus), terminal voltages
//! and field voltages at the run's own points, the reference linearly interpolated, 20 ms
//! either side of the fault's instants left out (the traces jump there); and the settling
//! times of the runs that settle. Each timing is the best of five runs.

use std::process::ExitCode;

use systems::analysis::{Run, design, prepare, simulate_case};
use systems::cases::{Case, ControllerKind, LineReading};

/// (rtol, max_step) pairs compared with the reference.
const SETTINGS: [(f64, f64); 7] = [
    (1e-8, 5e-3),
    (1e-8, 1e-2),
    (1e-8, 2e-2),
    (1e-7, 1e-2),
    (1e-6, 1e-2),
    (1e-7, 5e-2),
    (1e-6, 5e-2),
];

fn timed_run(
    path: &str,
    kind: ControllerKind,
    rtol: f64,
    max_step: f64,
) -> Result<(f64, Run, Vec<f64>), String> {
    let mut case = Case::load(path).map_err(|e| e.to_string())?;
    case.horizon = 10.0;
    case.options.rtol = rtol;
    case.options.atol = rtol * 1e-2;
    case.options.max_step = max_step;
    let prepared = prepare(&case, LineReading::Single).map_err(|e| e.to_string())?;
    let switching = prepared.study.scenario.events.iter().map(|e| e.t).collect();
    let designed = design(&case, &case.controller.run).map_err(|e| e.to_string())?;
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..5 {
        let started = std::time::Instant::now();
        let run =
            simulate_case(&case, &prepared, kind, designed.as_ref(), true).map_err(|e| e.to_string())?;
        best = best.min(started.elapsed().as_secs_f64());
        last = Some(run);
    }
    Ok((best, last.expect("five runs"), switching))
}

/// `y(s)` linearly interpolated on the increasing `t`.
fn interpolate(t: &[f64], y: &[f64], s: f64) -> f64 {
    let k = t.partition_point(|&v| v <= s).clamp(1, t.len() - 1);
    let (t0, t1) = (t[k - 1], t[k]);
    if t1 == t0 {
        y[k]
    } else {
        y[k - 1] + (y[k] - y[k - 1]) * (s - t0) / (t1 - t0)
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let kind = match args.get(1).map(String::as_str) {
        None | Some("standard") => Some(ControllerKind::Standard),
        Some("derived") => Some(ControllerKind::Derived),
        Some(_) => None,
    };
    let (Some(path), Some(kind), true) = (args.first(), kind, args.len() <= 2) else {
        eprintln!("usage: step_cap SCENARIO.toml [standard|derived]");
        return ExitCode::FAILURE;
    };
    match compare(path, kind) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}

fn compare(path: &str, kind: ControllerKind) -> Result<(), String> {
    let (_, reference, _) = timed_run(path, kind, 1e-11, 1e-3)?;
    let r = &reference.result.trace;
    // A settling time counts only for a run that settles (`RunMetrics::settled`).
    let settle = |run: &Run| {
        run.metrics
            .settling_time
            .filter(|_| run.metrics.settled)
            .map_or("unsettled".into(), |s| format!("{s:.3}"))
    };
    println!(
        "{path}: the {} run over 10 s against rtol 1e-11, max_step 1 ms (settled: {})",
        kind.name(),
        settle(&reference)
    );
    println!("rtol   max_step  best ms   steps  evals  max|dδ| deg  max|dV_t|  max|dE_fd|  settled s");
    for (rtol, max_step) in SETTINGS {
        let (best, run, switching) = timed_run(path, kind, rtol, max_step)?;
        let tr = &run.result.trace;
        let kept = |t: f64| t > 0.0 && switching.iter().all(|s| (t - s).abs() >= 2e-2);
        let (mut dd, mut dv, mut de) = (0.0f64, 0.0f64, 0.0f64);
        for (i, (m, mr)) in tr.machines.iter().zip(&r.machines).enumerate() {
            // Relative to the centre of inertia, or to the infinite bus where there is one.
            let a = tr.delta_rel_coi_deg(i).unwrap_or_else(|| m.delta_deg.clone());
            let b = r.delta_rel_coi_deg(i).unwrap_or_else(|| mr.delta_deg.clone());
            for (k, &t) in tr.t.iter().enumerate().filter(|(_, t)| kept(**t)) {
                dd = dd.max((a[k] - interpolate(&r.t, &b, t)).abs());
                dv = dv.max((m.v_t[k] - interpolate(&r.t, &mr.v_t, t)).abs());
                de = de.max((m.e_f[k] - interpolate(&r.t, &mr.e_f, t)).abs());
            }
        }
        let s = run.result.stats;
        println!(
            "{rtol:<6.0e} {max_step:<9} {:<9.1} {:<6} {:<6} {dd:<12.1e} {dv:<10.1e} {de:<11.1e} {}",
            best * 1e3,
            s.accepted_steps,
            s.evaluations,
            settle(&run)
        );
    }
    Ok(())
}
