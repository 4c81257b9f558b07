//! The summary of the main runs: one JSON object (`--json`) or a table.

use pgdsl_suite::scenario::RunOutput;
use serde_json::{Value, json};
use systems::cases::Case;
use systems::plant::{Evaluation, MachineMetrics, OperatingPoint, RunMetrics, ValveLimits};

/// Per machine: the operating point (computed and printed `δ0`, `E'_q0`, `E_f0`, …) and the
/// run's metrics.
fn machines(case: &Case, op: &OperatingPoint, metrics: &RunMetrics) -> Value {
    let machines = op
        .machines
        .iter()
        .zip(&metrics.machines)
        .enumerate()
        .map(|(i, (m0, m))| {
            json!({
                "name": case.machines[i].name,
                "delta0_deg": m0.delta0.to_degrees(),
                "delta0_printed_deg": case.printed_delta0_deg[i],
                "eq_prime0": m0.e_q_prime0,
                "ef0": m0.e_f0,
                "p_m0": m0.p_m0,
                "v_t0": m0.v_t0,
                "x_e0": m0.x_e0,
                "max_abs_delta_dev_deg": m.max_abs_delta_dev_deg,
                "max_abs_omega": m.max_abs_omega,
                "settling_time_s": m.settling_time.filter(|_| metrics.settled),
                "final_delta_offset_deg": m.final_delta_offset_deg,
                "final_omega": m.final_omega,
                "final_p_e_offset": m.final_p_e_offset,
                "final_v_t_offset": m.final_v_t_offset,
                "time_on_field_limit_s": m.time_on_field_limit,
                "time_on_valve_position_limit_s": m.time_on_valve_position_limit,
                "time_on_valve_rate_limit_s": m.time_on_valve_rate_limit,
                "time_on_valve_command_limit_s": m.time_on_valve_command_limit,
            })
        })
        .collect();
    Value::Array(machines)
}

/// The whole report: `{ "cases": [{ …, "runs": [{ …, "machines": [ … ] }] }], … }`.
pub fn json(cases: &[(Case, Vec<RunOutput>)], total: f64) -> Value {
    let cases: Vec<Value> = cases
        .iter()
        .map(|(case, runs)| {
            json!({
                "case": case.name,
                "title": case.title,
                "control_loop": case.control_loop,
                "horizon_s": case.horizon,
                "runs": runs.iter().map(|RunOutput { run: r, op, .. }| {
                    let valve = (case.control_loop.drives_valve())
                        .then(|| r.valve_limits.iter().copied().map(limits).collect::<Vec<_>>());
                    json!({
                        "reading": r.reading,
                        "controller": r.controller.name(),
                        "label": r.controller.label(case.control_loop, case.controller.evaluation),
                        "closed_loop": r.controller.is_derived(),
                        "stable": r.metrics.stable,
                        "settled": r.metrics.settled,
                        "lost_synchronism": r.metrics.lost_synchronism,
                        "settling_time_s": r.metrics.settling_time.filter(|_| r.metrics.settled),
                        "t_final_s": r.metrics.t_final,
                        "sampling_period_s": r.evaluation.and_then(period),
                        "valve_limits": valve,
                        "machines": machines(case, op, &r.metrics),
                        "wall_time_s": r.wall_time_s,
                    })
                }).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({ "cases": cases, "wall_time_s": total })
}

/// Valve limits as JSON; an infinite bound is `null` (no limit).
pub fn limits(l: ValveLimits) -> Value {
    let f = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    json!({
        "x_e": [f(l.x_e_min), f(l.x_e_max)],
        "rate_open_pu_per_s": f(l.rate_open),
        "rate_close_pu_per_s": f(l.rate_close),
        "p_c": [f(l.p_c_min), f(l.p_c_max)],
    })
}

/// The sampling period of a ZOH controller, `None` for continuous evaluation.
pub fn period(e: Evaluation) -> Option<f64> {
    match e {
        Evaluation::Continuous => None,
        Evaluation::Sampled { period } => Some(period),
    }
}

/// `a/b` over the machines.
pub fn per_machine(m: &RunMetrics, f: impl Fn(&MachineMetrics) -> f64, digits: usize) -> String {
    m.machines
        .iter()
        .map(|x| format!("{:.*}", digits, f(x)))
        .collect::<Vec<_>>()
        .join("/")
}

pub fn table(cases: &[(Case, Vec<RunOutput>)], total: f64) {
    println!(
        "{:<6} {:<7} {:<13} {:<26} {:<15} {:>13} {:>12} {:>8} {:>13} {:>13} {:>10} {:>8}",
        "case",
        "reading",
        "controller",
        "delta0 deg (printed)",
        "verdict",
        "max|dd| deg",
        "max|w| rad/s",
        "settle s",
        "final dd deg",
        "final w rad/s",
        "lim s",
        "wall ms"
    );
    for (case, runs) in cases {
        for RunOutput { run: r, op, .. } in runs {
            let d0: Vec<String> = op
                .machines
                .iter()
                .zip(&case.printed_delta0_deg)
                .map(|(m, p)| {
                    format!(
                        "{:.2}({})",
                        m.delta0.to_degrees(),
                        p.map_or("-".into(), |p| format!("{p}"))
                    )
                })
                .collect();
            let m = &r.metrics;
            println!(
                "{:<6} {:<7} {:<13} {:<26} {:<15} {:>13} {:>12} {:>8} {:>13} {:>13} {:>10} {:>8.1}",
                case.name,
                r.reading.name(),
                r.controller.name(),
                d0.join(" "),
                m.verdict(),
                per_machine(m, |x| x.max_abs_delta_dev_deg, 1),
                per_machine(m, |x| x.max_abs_omega, 2),
                m.settling_time
                    .filter(|_| m.settled)
                    .map_or("-".into(), |s| format!("{s:.2}")),
                per_machine(m, |x| x.final_delta_offset_deg, 2),
                per_machine(m, |x| x.final_omega, 3),
                per_machine(m, |x| case.control_loop.time_on_input_limit(x), 2),
                r.wall_time_s * 1e3,
            );
        }
    }
    println!("dd = delta - delta0, w = omega; a/b = gen 1/gen 2");
    println!(
        "held = no loss of synchronism (|dd| < 180 deg) up to the horizon; settled = within 1 deg of the final"
    );
    println!("angle for the last second; settle s = time from which it stays there");
    println!("lim s: time on the input limit (excitation: E_f clipped; steam valve: valve at a stop)");
    println!("total wall time {total:.2} s");
}
