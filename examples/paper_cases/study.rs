//! `--valve-study`: the rows of `systems::analysis::valve_study` — the derived steam-valve law
//! (84) on cases 4–5 under every combination of valve, command range and controller sampling
//! — as a table (one row per run, then one line per combination with all verdicts) or, with
//! `--json`, one object `{ "valve_study": [row, …], "wall_time_s": … }`.

use std::time::Instant;

use serde_json::{Value, json};
use systems::analysis::valve_study;
use systems::analysis::valve_study::{REST_NUDGE_DEG, Row, StudyValve, grid};
use systems::cases::Case;
use systems::plant::Evaluation;

use super::Result;
use super::report::{per_machine, period};

/// Runs the study on the steam-valve cases among `cases` and prints it.
pub fn print(cases: &[Case], as_json: bool) -> Result<()> {
    let started = Instant::now();
    let rows = valve_study(cases)?;
    let total = started.elapsed().as_secs_f64();
    if as_json {
        let rows: Vec<Value> = rows.iter().map(row_json).collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({ "valve_study": rows, "wall_time_s": total }))?
        );
        return Ok(());
    }
    for (k, row) in rows.iter().enumerate() {
        print_row(row, k == 0);
    }
    println!();
    summary(&rows, &grid().0);
    println!("total wall time {total:.1} s");
    Ok(())
}

fn print_row(r: &Row, header: bool) {
    if header {
        println!(
            "{:<6} {:<7} {:<8} {:<7} {:>7} {:<22} {:>12} {:>14} {:>8} {:>7} {:>6} {:>17} {:>7}",
            "case",
            "reading",
            "valve",
            "P_c",
            "f_s Hz",
            "verdict",
            "max|dd| deg",
            "final dd deg",
            "tail dd",
            "tail Xe",
            "Xe Hz",
            "Xe range",
            "wall s"
        );
    }
    let fs = period(r.evaluation).map_or("cont".into(), |p| format!("{:.0}", 1.0 / p));
    let (max_dd, final_dd) = match &r.metrics {
        Some(m) => (
            per_machine(m, |x| x.max_abs_delta_dev_deg, 1),
            per_machine(m, |x| x.final_delta_offset_deg, 2),
        ),
        None => ("-".into(), "-".into()),
    };
    let range = if r.tail.x_e_min.is_finite() {
        format!("[{}, {}]", sig(r.tail.x_e_min), sig(r.tail.x_e_max))
    } else {
        "-".into()
    };
    println!(
        "{:<6} {:<7} {:<8} {:<7} {:>7} {:<22} {:>12} {:>14} {:>8.2} {:>7.3} {:>6.1} {:>17} {:>7.2}",
        r.case,
        if r.scenario == "rest" {
            "rest"
        } else {
            r.reading.name()
        },
        r.valve,
        r.command,
        fs,
        r.verdict(),
        max_dd,
        final_dd,
        r.tail.delta_pp_deg,
        r.tail.x_e_pp,
        r.tail.x_e_hz,
        range,
        r.seconds
    );
}

/// One line per (valve, command, sampling): the verdicts of every case and reading.
fn summary(rows: &[Row], valves: &[StudyValve]) {
    let column = |r: &Row| match r.scenario {
        "rest" => format!("{} at rest", r.case),
        _ => format!("{} {}", r.case, r.reading.name()),
    };
    let mut columns: Vec<String> = Vec::new();
    for r in rows {
        if !columns.contains(&column(r)) {
            columns.push(column(r));
        }
    }
    print!("{:<8} {:<7} {:>11}", "valve", "P_c", "sampling");
    for c in &columns {
        print!(" | {c:<22}");
    }
    println!();
    let mut done: Vec<(&str, &str, Evaluation)> = Vec::new();
    for r in rows {
        let key = (r.valve, r.command, r.evaluation);
        if done.contains(&key) {
            continue;
        }
        done.push(key);
        print!(
            "{:<8} {:<7} {:>11}",
            r.valve,
            r.command,
            short_sampling(r.evaluation)
        );
        for c in &columns {
            let cell = rows
                .iter()
                .find(|o| (o.valve, o.command, o.evaluation) == key && &column(o) == c)
                .map_or("-".into(), Row::verdict);
            print!(" | {cell:<22}");
        }
        println!();
    }
    println!("valves:");
    for v in valves {
        println!("  {:<8} {}", v.name, v.what);
    }
    println!("P_c: free = unlimited command; stroke = command clipped to the valve's stroke");
    println!(
        "held, cycle N°: no loss of synchronism, but a residual oscillation of N° peak-to-peak over the last second"
    );
    println!(
        "at rest: no fault, no disturbance, delta_1 + {REST_NUDGE_DEG}°; stays = within 1° of delta0 throughout"
    );
}

fn short_sampling(e: Evaluation) -> String {
    match e {
        Evaluation::Continuous => "cont".into(),
        Evaluation::Sampled { period } => format!("{:.0} Hz", 1.0 / period),
    }
}

fn row_json(r: &Row) -> Value {
    json!({
        "case": r.case,
        "reading": r.reading,
        "scenario": r.scenario,
        "valve": r.valve,
        "command": r.command,
        "sampling_period_s": period(r.evaluation),
        "verdict": r.verdict(),
        "metrics": r.metrics,
        "tail": r.tail,
        "error": r.error,
        "wall_time_s": r.seconds,
    })
}

/// Three significant digits, in exponent form where fixed notation gets long.
fn sig(v: f64) -> String {
    if v == 0.0 || (1e-2..1e4).contains(&v.abs()) {
        format!("{v:.3}")
    } else {
        format!("{v:.2e}")
    }
}
