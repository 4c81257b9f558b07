//! `--valve-study`: the derived steam-valve law (84) on cases 4–5 under every combination of
//! valve (position and rate limits), command range and controller sampling of [`grid`].
//!
//! Each combination runs the fault of every case and reading, and once more "at rest": the
//! first case's operating point with no fault and no disturbance, `δ_1` nudged by 0.05° —
//! does the loop hold its own equilibrium? Prints one row per run and then one line
//! per combination with all verdicts; with `--json`, one object
//! `{ "valve_study": [row, …], "wall_time_s": … }`.
//! The runs are independent and are spread over the available cores.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use serde_json::{Value, json};
use systems::cases::{Case, ControlLoop, LineReading, Study, paper_case};
use systems::controllers::{ParameterCheck, steam_valve_controls};
use systems::plant::{
    Disturbance, Evaluation, MetricsOptions, RunMetrics, SimOptions, StateVar, Trace, ValveLimits,
    run_metrics, simulate_from, state_index,
};

use super::report::{per_machine, period, verdict};
use super::{Designs, Result, stiff_options};

/// A valve of the study: position and rate limits as a function of the machine's steady
/// opening `X_e0` (the command range is set separately).
pub struct StudyValve {
    pub name: &'static str,
    pub what: &'static str,
    pub limits: fn(f64) -> ValveLimits,
}

/// `0 ≤ X_e ≤ 1` with rates `[open, close]` (p.u./s; infinite: none).
fn stroke(open: f64, close: f64) -> ValveLimits {
    ValveLimits {
        x_e_min: 0.0,
        x_e_max: 1.0,
        rate_open: open,
        rate_close: close,
        ..ValveLimits::unlimited()
    }
}

/// The valves, command ranges (`true`: `P_c` clipped to the valve's stroke) and sampling of
/// the study.
pub fn grid() -> (Vec<StudyValve>, Vec<(&'static str, bool)>, Vec<Evaluation>) {
    let valves = vec![
        StudyValve {
            name: "ideal",
            what: "no limit: the linear (5) of the paper",
            limits: |_| ValveLimits::unlimited(),
        },
        StudyValve {
            name: "stroke",
            what: "0 <= X_e <= 1, no rate limit",
            limits: |_| stroke(f64::INFINITY, f64::INFINITY),
        },
        StudyValve {
            name: "fast",
            what: "0 <= X_e <= 1, +-10 p.u./s (fast electro-hydraulic both ways)",
            limits: |_| stroke(10.0, 10.0),
        },
        StudyValve {
            name: "ieeeg1",
            what: "0 <= X_e <= 1, open 1, close 10 p.u./s (IEEEG1 typical)",
            limits: |_| stroke(1.0, 10.0),
        },
        StudyValve {
            name: "slow",
            what: "0 <= X_e <= 1, open 0.1, close 1 p.u./s (mechanical-hydraulic)",
            limits: |_| stroke(0.1, 1.0),
        },
        StudyValve {
            name: "band0.1",
            what: "X_e0 - 0.1 <= X_e <= X_e0 + 0.1, open 1, close 10 p.u./s",
            limits: |x_e0| ValveLimits {
                x_e_min: (x_e0 - 0.1).max(0.0),
                x_e_max: (x_e0 + 0.1).min(1.0),
                ..stroke(1.0, 10.0)
            },
        },
    ];
    let commands = vec![("free", false), ("stroke", true)];
    let sampling = vec![
        Evaluation::Continuous,
        Evaluation::Sampled { period: 1e-3 },
        Evaluation::Sampled { period: 5e-3 },
        Evaluation::Sampled { period: 20e-3 },
    ];
    (valves, commands, sampling)
}

/// `continuous` or `200 Hz ZOH`.
pub fn sampling_label(e: Evaluation) -> String {
    match e {
        Evaluation::Continuous => "continuous".into(),
        Evaluation::Sampled { period } => format!("{:.0} Hz ZOH", 1.0 / period),
    }
}

/// The residual oscillation in the last second of a run, and the valve's range.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Tail {
    /// Largest peak-to-peak of `δ` over the machines (degrees).
    pub delta_pp_deg: f64,
    /// Largest peak-to-peak of the valve opening `X_e`.
    pub x_e_pp: f64,
    /// Largest peak-to-peak of the applied command `P_c`.
    pub p_c_pp: f64,
    /// Frequency of that `X_e` oscillation (Hz), from its crossings of the mean.
    pub x_e_hz: f64,
    /// Range of the valve opening over the whole run, all machines.
    pub x_e_min: f64,
    pub x_e_max: f64,
}

fn tail(trace: &Trace, t_from: f64) -> Tail {
    let k0 = trace.t.iter().position(|&t| t >= t_from).unwrap_or(trace.len());
    let span = trace.t.last().map_or(0.0, |t| t - t_from).max(1e-9);
    let pp = |v: &[f64]| {
        let s = &v[k0..];
        s.iter().copied().fold(f64::NEG_INFINITY, f64::max) - s.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let crossings = |v: &[f64]| {
        let s = &v[k0..];
        let mean = s.iter().sum::<f64>() / s.len().max(1) as f64;
        s.windows(2)
            .filter(|w| (w[0] - mean) * (w[1] - mean) < 0.0)
            .count()
    };
    let mut out = Tail {
        x_e_min: f64::INFINITY,
        x_e_max: f64::NEG_INFINITY,
        ..Tail::default()
    };
    for m in &trace.machines {
        out.x_e_min = m.x_e.iter().copied().fold(out.x_e_min, f64::min);
        out.x_e_max = m.x_e.iter().copied().fold(out.x_e_max, f64::max);
    }
    if k0 + 1 >= trace.len() {
        return out;
    }
    for m in &trace.machines {
        out.delta_pp_deg = out.delta_pp_deg.max(pp(&m.delta_deg));
        let x_pp = pp(&m.x_e);
        if x_pp > out.x_e_pp {
            out.x_e_pp = x_pp;
            out.x_e_hz = crossings(&m.x_e) as f64 / (2.0 * span);
        }
        out.p_c_pp = out.p_c_pp.max(pp(&m.p_c));
    }
    out
}

/// One run of the study.
pub struct Row {
    pub case: String,
    pub reading: LineReading,
    /// `"fault"`: the case's fault sequence and disturbance; `"rest"`: the perturbed
    /// operating point alone.
    pub scenario: &'static str,
    pub valve: &'static str,
    pub command: &'static str,
    pub evaluation: Evaluation,
    pub metrics: Option<RunMetrics>,
    pub tail: Tail,
    pub error: Option<String>,
    pub seconds: f64,
}

/// The angle nudge of the runs at rest (degrees).
const REST_NUDGE_DEG: f64 = 0.05;

/// A residual oscillation of more than this (degrees peak-to-peak over the last second)
/// counts as a limit cycle, not as chattering around a settled state.
const LIMIT_CYCLE_DEG: f64 = 2.0;

impl Row {
    /// A short verdict: `settled`, `held, chatter`, `held, cycle 61°`, `lost 0.69 s`, or the
    /// solver's failure.
    fn verdict(&self) -> String {
        match (&self.metrics, &self.error) {
            (_, Some(e)) if e.contains("stiff") => "solver: stiff".into(),
            (_, Some(e)) if e.contains("underflow") => "solver: step underflow".into(),
            (_, Some(e)) if e.contains("too many steps") => "solver: step budget".into(),
            (_, Some(e)) if e.contains("non-finite") => "non-finite".into(),
            (_, Some(_)) => "error".into(),
            (Some(m), None) if self.scenario == "rest" => {
                let swing = m
                    .machines
                    .iter()
                    .map(|x| x.max_abs_delta_dev_deg)
                    .fold(0.0, f64::max);
                match m.lost_synchronism {
                    Some(l) => format!("lost {:.2} s", l.t),
                    None if swing < 1.0 => format!("stays ({swing:.1e}°)"),
                    None => format!("leaves: cycle {:.0}°", self.tail.delta_pp_deg),
                }
            }
            (Some(m), None) => match m.lost_synchronism {
                Some(l) => format!("lost {:.2} s", l.t),
                None if self.tail.delta_pp_deg > LIMIT_CYCLE_DEG => {
                    format!("held, cycle {:.0}°", self.tail.delta_pp_deg)
                }
                None if m.settled && self.tail.x_e_pp > 0.01 => "settled, chatter".into(),
                None if m.settled => "settled".into(),
                None => verdict(m),
            },
            (None, None) => unreachable!("a row has metrics or an error"),
        }
    }
}

struct Job<'a> {
    case: &'a Case,
    reading: LineReading,
    rest: bool,
    base: &'a Study,
    valve: &'a StudyValve,
    command: (&'static str, bool),
    evaluation: Evaluation,
}

fn run_job(job: &Job<'_>, designs: &Designs) -> Result<Row> {
    let op0 = job.base.plant.initialize(&job.base.setpoints)?;
    let mut study = job.base.clone();
    let mut k = 0;
    study.plant = study.plant.with_machine_data(|m| {
        let mut l = (job.valve.limits)(op0.machines[k].x_e0);
        if job.command.1 {
            // The position command inside the stroke (the whole [0, 1] if there is none).
            (l.p_c_min, l.p_c_max) = if l.x_e_min.is_finite() {
                (l.x_e_min, l.x_e_max)
            } else {
                (0.0, 1.0)
            };
        }
        m.valve_limits = l;
        k += 1;
    })?;
    let op = study.plant.initialize(&study.setpoints)?;
    let controls = steam_valve_controls(
        &designs.steam_valve,
        &study.plant,
        &op,
        job.evaluation,
        ParameterCheck::Exact,
    )?;
    // The paper's idealization needs microsecond steps; every other combination runs with
    // the stiffness test on and a step budget, so that a chattering relay in continuous
    // time gives up in a fraction of a second instead of minutes.
    let ideal = job.valve.name == "ideal" && !job.command.1 && job.evaluation == Evaluation::Continuous;
    let options = if ideal {
        stiff_options()
    } else {
        SimOptions {
            max_steps_per_segment: 200_000,
            ..SimOptions::default()
        }
    };
    let mut x0 = op.state.clone();
    if job.rest {
        study.scenario.events.clear();
        study.scenario.disturbance = Disturbance::none();
        x0[state_index(0, StateVar::Delta)] += REST_NUDGE_DEG.to_radians();
    }
    let t0 = Instant::now();
    let outcome = simulate_from(&study.plant, &op, &x0, &controls, &study.scenario, &options);
    let seconds = t0.elapsed().as_secs_f64();
    let (metrics, tail, error) = match outcome {
        Ok(result) => (
            Some(run_metrics(&result, &op, &MetricsOptions::default())),
            tail(&result.trace, job.case.horizon - 1.0),
            None,
        ),
        Err(e) => (None, Tail::default(), Some(e.to_string())),
    };
    Ok(Row {
        case: job.case.name.clone(),
        reading: job.reading,
        scenario: if job.rest { "rest" } else { "fault" },
        valve: job.valve.name,
        command: job.command.0,
        evaluation: job.evaluation,
        metrics,
        tail,
        error,
        seconds,
    })
}

/// Runs the study and prints it.
pub fn run(case_numbers: &[usize], as_json: bool, designs: &Designs) -> Result<()> {
    let (valves, commands, sampling) = grid();
    let numbers = if case_numbers.is_empty() {
        vec![4, 5]
    } else {
        case_numbers.to_vec()
    };
    let mut cases = Vec::new();
    for k in numbers {
        let case = paper_case(k)?;
        if case.control_loop == ControlLoop::SteamValve {
            let studies = case
                .readings
                .iter()
                .map(|&r| Ok((r, case.study(r)?)))
                .collect::<Result<Vec<_>>>()?;
            cases.push((case, studies));
        }
    }
    let mut jobs = Vec::new();
    let at_rest = cases.first().map(|(case, studies)| (case, true, &studies[..1]));
    let faults = cases.iter().map(|(case, studies)| (case, false, &studies[..]));
    for (case, rest, studies) in faults.chain(at_rest) {
        for (reading, base) in studies {
            for valve in &valves {
                for &command in &commands {
                    for &evaluation in &sampling {
                        jobs.push(Job {
                            case,
                            reading: *reading,
                            rest,
                            base,
                            valve,
                            command,
                            evaluation,
                        });
                    }
                }
            }
        }
    }
    let started = Instant::now();
    let rows = run_parallel(&jobs, designs)?;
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
    summary(&rows, &valves);
    println!("total wall time {total:.1} s");
    Ok(())
}

/// Every job once, on all cores, results in job order.
fn run_parallel(jobs: &[Job<'_>], designs: &Designs) -> Result<Vec<Row>> {
    let next = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<std::result::Result<Row, String>>>> =
        Mutex::new((0..jobs.len()).map(|_| None).collect());
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(k) else { break };
                    let row = run_job(job, designs).map_err(|e| e.to_string());
                    rows.lock().expect("a worker panicked")[k] = Some(row);
                }
            });
        }
    });
    rows.into_inner()
        .expect("a worker panicked")
        .into_iter()
        .map(|r| r.expect("every job ran").map_err(Into::into))
        .collect()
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
