//! Summary figures of a run: verdict, excursions, settling, final offsets, time on limits.

use serde::Serialize;

use super::init::OperatingPoint;
use super::sim::{LossOfSynchronism, Outcome, SimResult};

/// Settings of the settling test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricsOptions {
    /// "Settled" band around the final angle (degrees); docs/plant.md: 1°.
    pub settle_band_deg: f64,
    /// A run counts as settled when its angles have stayed in the band for at least this
    /// long before the end (s).
    pub settle_window: f64,
}

impl Default for MetricsOptions {
    fn default() -> Self {
        Self {
            settle_band_deg: 1.0,
            settle_window: 1.0,
        }
    }
}

/// Figures of one machine. Angles are relative to the infinite bus, or — on a network
/// without one ([`crate::Trace::coi`]) — relative to the centre of inertia:
/// `δ` below then reads `δ − δ_COI`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MachineMetrics {
    /// `max |δ − δ0|` (degrees).
    pub max_abs_delta_dev_deg: f64,
    /// `max |ω|` (rad/s).
    pub max_abs_omega: f64,
    /// First time after which `|δ(t) − δ(t_final)| ≤ band` for good (s); `None` if unstable.
    pub settling_time: Option<f64>,
    /// `δ(t_final) − δ0` (degrees).
    pub final_delta_offset_deg: f64,
    pub final_omega: f64,
    /// `P_e(t_final) − P_m0`.
    pub final_p_e_offset: f64,
    /// `V_t(t_final) − V_t0`.
    pub final_v_t_offset: f64,
    /// Time (s) with the field voltage clipped.
    pub time_on_field_limit: f64,
    /// Time (s) with the valve at a position stop.
    pub time_on_valve_position_limit: f64,
    /// Time (s) with the valve at its rate limit.
    pub time_on_valve_rate_limit: f64,
    /// Time (s) with the valve command clipped.
    pub time_on_valve_command_limit: f64,
}

/// Figures of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunMetrics {
    /// No loss of synchronism within the horizon.
    pub stable: bool,
    pub lost_synchronism: Option<LossOfSynchronism>,
    pub t_final: f64,
    /// Latest machine settling time.
    pub settling_time: Option<f64>,
    /// Stable, and all angles within the band for the last `settle_window` seconds.
    pub settled: bool,
    pub machines: Vec<MachineMetrics>,
}

impl RunMetrics {
    /// A short verdict: `lost g2 0.970s` (machine and time of the loss of synchronism),
    /// `held, settled` or `held, unsettled` — "held" meaning through the horizon `t_final`,
    /// not beyond it.
    pub fn verdict(&self) -> String {
        self.verdict_naming(|k| format!("g{}", k + 1))
    }

    /// [`verdict`](Self::verdict) with the lost machine called `name(index)`, e.g. by its
    /// network name: `lost 31_1 1.599s`.
    pub fn verdict_naming(&self, name: impl Fn(usize) -> String) -> String {
        match &self.lost_synchronism {
            Some(l) => format!("lost {} {:.3}s", name(l.machine), l.t),
            None if self.settled => "held, settled".into(),
            None => "held, unsettled".into(),
        }
    }
}

/// The metrics of a run, from its summary of every accepted point ([`RunSummary`](super::RunSummary)): the same
/// whatever the trace kept. A run simulated without a trace ([`super::SimOptions::record_trace`]
/// off) has no summary: it has no machine figures and no settling time, and it is never
/// `settled` (whether it settles is unknown, not true).
pub fn run_metrics(result: &SimResult, op: &OperatingPoint, options: &MetricsOptions) -> RunMetrics {
    let summary = &result.summary;
    let stable = matches!(result.outcome, Outcome::Completed);
    let lost = match result.outcome {
        Outcome::LostSynchronism(l) => Some(l),
        Outcome::Completed => None,
    };
    let machines: Vec<MachineMetrics> = summary
        .machines
        .iter()
        .zip(&op.machines)
        .enumerate()
        .map(|(i, (m, m0))| MachineMetrics {
            max_abs_delta_dev_deg: m.max_abs_delta_dev_deg,
            max_abs_omega: m.max_abs_omega,
            settling_time: if stable {
                summary.settling_time(i, options.settle_band_deg)
            } else {
                None
            },
            final_delta_offset_deg: m.last_delta_deg - m.delta0_deg,
            final_omega: m.last_omega,
            final_p_e_offset: m.last_p_e - m0.p_m0,
            final_v_t_offset: m.last_v_t - m0.v_t0,
            time_on_field_limit: m.time_on[0],
            time_on_valve_position_limit: m.time_on[1],
            time_on_valve_rate_limit: m.time_on[2],
            time_on_valve_command_limit: m.time_on[3],
        })
        .collect();
    // Without a summary there are no machines to fold, and the empty fold's −∞ would read as
    // "settled before the start".
    let settling_time = match machines.is_empty() {
        true => None,
        false => machines
            .iter()
            .map(|m| m.settling_time)
            .try_fold(f64::NEG_INFINITY, |acc, s| s.map(|s| acc.max(s))),
    };
    let settled = stable && settling_time.is_some_and(|s| s <= result.t_final - options.settle_window);
    RunMetrics {
        stable,
        lost_synchronism: lost,
        t_final: result.t_final,
        settling_time,
        settled,
        machines,
    }
}
