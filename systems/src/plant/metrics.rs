//! Summary figures of a run: verdict, excursions, settling, final offsets, time on limits.

use serde::Serialize;

use super::init::OperatingPoint;
use super::sim::{LossOfSynchronism, Outcome, SimResult};
use super::trace::LimitFlags;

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
/// without one ([`crate::plant::Trace::coi`]) — relative to the centre of inertia:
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

/// Computes the metrics from a recorded run (the trace must have been recorded).
pub fn run_metrics(result: &SimResult, op: &OperatingPoint, options: &MetricsOptions) -> RunMetrics {
    let tr = &result.trace;
    let stable = matches!(result.outcome, Outcome::Completed);
    let lost = match result.outcome {
        Outcome::LostSynchronism(l) => Some(l),
        Outcome::Completed => None,
    };
    let machines: Vec<MachineMetrics> = tr
        .machines
        .iter()
        .zip(&op.machines)
        .enumerate()
        .map(|(i, (m, m0))| {
            // Without an infinite bus every angle figure is relative to the centre of inertia.
            let relative = tr.delta_rel_coi_deg(i);
            let (delta_deg, d0) = match (&relative, &tr.coi) {
                (Some(rel), Some(coi)) => (rel, m0.delta0.to_degrees() - coi.delta0_deg),
                _ => (&m.delta_deg, m0.delta0.to_degrees()),
            };
            let last = delta_deg.len().saturating_sub(1);
            let max_dev = delta_deg.iter().map(|d| (d - d0).abs()).fold(0.0, f64::max);
            let max_w = m.omega.iter().map(|w| w.abs()).fold(0.0, f64::max);
            let settling_time = if stable && !tr.t.is_empty() {
                let fin = delta_deg[last];
                let k = delta_deg
                    .iter()
                    .rposition(|d| (d - fin).abs() > options.settle_band_deg);
                Some(match k {
                    None => tr.t[0],
                    Some(k) => tr.t[(k + 1).min(last)],
                })
            } else {
                None
            };
            let time_on = |f: fn(&LimitFlags) -> bool| -> f64 {
                tr.t.windows(2)
                    .zip(m.limits.windows(2))
                    .map(|(t, l)| {
                        0.5 * (f64::from(u8::from(f(&l[0]))) + f64::from(u8::from(f(&l[1])))) * (t[1] - t[0])
                    })
                    .sum()
            };
            let at = |v: &Vec<f64>| v.get(last).copied().unwrap_or(f64::NAN);
            MachineMetrics {
                max_abs_delta_dev_deg: max_dev,
                max_abs_omega: max_w,
                settling_time,
                final_delta_offset_deg: at(delta_deg) - d0,
                final_omega: at(&m.omega),
                final_p_e_offset: at(&m.p_e) - m0.p_m0,
                final_v_t_offset: at(&m.v_t) - m0.v_t0,
                time_on_field_limit: time_on(|l| l.field),
                time_on_valve_position_limit: time_on(|l| l.valve_position),
                time_on_valve_rate_limit: time_on(|l| l.valve_rate),
                time_on_valve_command_limit: time_on(|l| l.valve_command),
            }
        })
        .collect();
    let settling_time = machines
        .iter()
        .map(|m| m.settling_time)
        .try_fold(f64::NEG_INFINITY, |acc, s| s.map(|s| acc.max(s)));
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
