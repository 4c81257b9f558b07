//! The steam-valve study: the derived steam-valve law (84) on the steam-valve scenarios under
//! every combination of valve (position and rate limits), command range and controller
//! sampling of [`grid()`] — each scenario edited and run through [`simulate_case_from`], as
//! every run is.
//!
//! Each combination runs the fault of every case and reading, and once more "at rest": the
//! first case's operating point with no fault and no disturbance, `δ_1` nudged by
//! [`REST_NUDGE_DEG`] — does the loop hold its own equilibrium? The runs are independent and
//! spread over the cores; the rows come back in job order.

use std::time::Instant;

use rayon::prelude::*;

use super::AnalysisError;
use super::run::{design, ideal_valve_options, prepare, simulate_case_from};
use crate::cases::{Case, ControlLoop, ControllerKind, LineReading};
use crate::design_file::DesignedLoop;
use crate::plant::{
    Disturbance, Evaluation, RunMetrics, SimOptions, StateVar, Trace, ValveLimits, state_index,
};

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

/// The residual oscillation of `trace` from `t_from` on.
pub fn tail(trace: &Trace, t_from: f64) -> Tail {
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
pub const REST_NUDGE_DEG: f64 = 0.05;

/// A residual oscillation of more than this (degrees peak-to-peak over the last second)
/// counts as a limit cycle, not as chattering around a settled state.
const LIMIT_CYCLE_DEG: f64 = 2.0;

impl Row {
    /// A short verdict: `settled`, `held, chatter`, `held, cycle 61°`, `lost 0.69 s`, or the
    /// solver's failure.
    pub fn verdict(&self) -> String {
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
                None => m.verdict(),
            },
            (None, None) => "error".into(),
        }
    }
}

/// One job of the study.
struct Job<'a> {
    case: &'a Case,
    reading: LineReading,
    rest: bool,
    valve: &'a StudyValve,
    command: (&'static str, bool),
    evaluation: Evaluation,
}

/// `case` with the job's valve, command range, sampling and solver settings (and, at rest,
/// no fault and no disturbance).
fn edited(job: &Job<'_>) -> Result<Case, AnalysisError> {
    let mut case = job.case.clone();
    let op0 = prepare(&case, job.reading)?.op;
    for (m, m0) in case.machines.iter_mut().zip(&op0.machines) {
        let mut l = (job.valve.limits)(m0.x_e0);
        if job.command.1 {
            // The position command inside the stroke (the whole [0, 1] if there is none).
            (l.p_c_min, l.p_c_max) = if l.x_e_min.is_finite() {
                (l.x_e_min, l.x_e_max)
            } else {
                (0.0, 1.0)
            };
        }
        m.valve_limits = l;
    }
    case.controller.evaluation = job.evaluation;
    // The paper's idealization needs microsecond steps; every other combination runs with
    // the stiffness test on and a step budget, so that a chattering relay in continuous
    // time gives up in a fraction of a second instead of minutes.
    let ideal = job.valve.name == "ideal" && !job.command.1 && job.evaluation == Evaluation::Continuous;
    case.options = if ideal {
        ideal_valve_options(&case.options)
    } else {
        SimOptions {
            max_steps_per_segment: 200_000,
            ..case.options
        }
    };
    if job.rest {
        case.fault = None;
        case.disturbance = Disturbance::none();
    }
    Ok(case)
}

fn run_job(job: &Job<'_>, design: Option<&DesignedLoop>) -> Result<Row, AnalysisError> {
    let case = edited(job)?;
    let prepared = prepare(&case, job.reading)?;
    let mut x0 = prepared.op.state.clone();
    if job.rest {
        x0[state_index(0, StateVar::Delta)] += REST_NUDGE_DEG.to_radians();
    }
    let started = Instant::now();
    let outcome = simulate_case_from(&case, &prepared, ControllerKind::Derived, design, &x0, true);
    let (metrics, tail, error, seconds) = match outcome {
        Ok(run) => (
            Some(run.metrics),
            tail(&run.result.trace, case.horizon - 1.0),
            None,
            run.wall_time_s,
        ),
        // A failed run is a result of the study (a stiff relay, a step budget), not an error.
        Err(AnalysisError::Simulation { source, .. }) => (
            None,
            Tail::default(),
            Some(source.to_string()),
            started.elapsed().as_secs_f64(),
        ),
        Err(e) => return Err(e),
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

/// Runs the study on the steam-valve scenarios among `cases` (the design is the first
/// case's): every fault job of every case and reading, then the jobs at rest of the first
/// case, each (valve, command, sampling) combination in [`grid()`] order.
pub fn valve_study(cases: &[Case]) -> Result<Vec<Row>, AnalysisError> {
    let cases: Vec<&Case> = cases
        .iter()
        .filter(|c| c.control_loop == ControlLoop::SteamValve)
        .collect();
    let Some(first) = cases.first() else {
        return Ok(Vec::new());
    };
    let design = design(first, &[ControllerKind::Derived])?;
    let (valves, commands, sampling) = grid();
    let mut jobs = Vec::new();
    let faults = cases.iter().map(|case| (*case, false, &case.readings[..]));
    let at_rest = (*first, true, &first.readings[..1]);
    for (case, rest, readings) in faults.chain([at_rest]) {
        for &reading in readings {
            for valve in &valves {
                for &command in &commands {
                    for &evaluation in &sampling {
                        jobs.push(Job {
                            case,
                            reading,
                            rest,
                            valve,
                            command,
                            evaluation,
                        });
                    }
                }
            }
        }
    }
    jobs.par_iter().map(|job| run_job(job, design.as_ref())).collect()
}
