//! The design's certificate along a run of a scenario ([`crate::certificate`]), summarised for
//! reports: per machine the worst dissipation slack where the assumptions hold, the intervals
//! where the declared interconnection bound is exceeded, an input limit binds or the applied
//! input departs from the law (sampling), and the empirical L2 ratio beside μ.

use serde::Serialize;

use super::AnalysisError;
use super::run::{Prepared, Run, context, run_setup};
use crate::cases::Case;
use crate::certificate::{self, Certificate, CertificateError, ExceededBy, Interval, L2Estimate};
use crate::controllers::placement;
use crate::design_file::{DerivedLaw, DesignedLoop};

/// One machine's certificate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MachineCertificateSummary {
    pub name: String,
    /// Recorded instants checked.
    pub samples: usize,
    /// Smallest relative slack `(bound − W')/scale` where every assumption holds (≥ 0 up to
    /// rounding when the certificate holds); `None` if no instant satisfies them.
    pub worst_slack: Option<f64>,
    /// Instants where the assumptions hold and the inequality fails.
    pub violations: usize,
    /// Smallest relative slack over all instants, assumptions or not.
    pub worst_slack_all: f64,
    /// Instants where the inequality fails, whatever the assumptions.
    pub violations_all: usize,
    /// Instants where it fails only within the round-off of the recorded state (no verdict).
    pub within_round_off: usize,
    /// Where the plant's true interconnection exceeds the declared bound ((93) / (101)).
    pub bound_exceeded: Vec<Interval>,
    /// Their total length (s).
    pub bound_exceeded_s: f64,
    /// Why, in recorded instants.
    pub bound_exceeded_by: ExceededBy,
    /// Where an input limit binds (field voltage, valve position, rate or command).
    pub limits_binding: Vec<Interval>,
    pub limits_binding_s: f64,
    /// Where the applied input differs from the law at the recorded state (a limit, or the
    /// hold of a sampled controller).
    pub input_deviates: Vec<Interval>,
    pub input_deviates_s: f64,
    /// After the last switching event (the fault's clearing): how much of the time the
    /// design's assumptions hold, and what fails in the rest.
    pub after_clearing: AfterClearing,
}

/// The certificate's assumptions from the last switching event to the end of the run: the
/// interval a post-fault design (`docs/theory.md` §7) promises something about.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AfterClearing {
    /// The last switching event (s); the run's start when it has none.
    pub from_s: f64,
    /// The fraction of `[from_s, end]` where the bound holds and the input is the law.
    pub assumed_fraction: f64,
    /// Of that interval: the time the bound is exceeded, and the time the input departs from
    /// the law (a limit binding, or the hold of a sampled law).
    pub bound_exceeded_s: f64,
    pub input_deviates_s: f64,
}

impl AfterClearing {
    fn new(from: f64, end: f64, exceeded: &[Interval], deviates: &[Interval]) -> Self {
        let span = (end - from).max(0.0);
        let failing = union_within(&[exceeded, deviates], from, end);
        Self {
            from_s: from,
            assumed_fraction: if span > 0.0 { 1.0 - failing / span } else { 1.0 },
            bound_exceeded_s: union_within(&[exceeded], from, end),
            input_deviates_s: union_within(&[deviates], from, end),
        }
    }
}

/// The length of the union of `sets` within `[from, end]`.
fn union_within(sets: &[&[Interval]], from: f64, end: f64) -> f64 {
    let mut clipped: Vec<(f64, f64)> = sets
        .iter()
        .flat_map(|s| s.iter())
        .map(|i| (i.start.max(from), i.end.min(end)))
        .filter(|(a, b)| b > a)
        .collect();
    clipped.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut total = 0.0;
    let mut current: Option<(f64, f64)> = None;
    for (a, b) in clipped {
        current = match current {
            Some((s, e)) if a <= e => Some((s, e.max(b))),
            Some((s, e)) => {
                total += e - s;
                Some((a, b))
            }
            None => Some((a, b)),
        };
    }
    total + current.map_or(0.0, |(s, e)| e - s)
}

/// The certificate of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CertificateSummary {
    /// The inequality held at every instant where its assumptions held.
    pub holds_where_assumed: bool,
    pub machines: Vec<MachineCertificateSummary>,
    /// The empirical ratio `(∫|y|² − W(0) term)/∫|d|²` beside the design's μ (L2 convention).
    pub l2: L2Estimate,
    /// μ in the paper's convention (60), for comparison with its printed levels.
    pub mu_paper: f64,
}

fn total(intervals: &[Interval]) -> f64 {
    intervals.iter().map(|i| i.end - i.start).sum()
}

impl CertificateSummary {
    /// `placement[k]`: the plant machine of subsystem k.
    fn new(case: &Case, c: Certificate, placement: &[usize], mu_paper: f64, (from, end): (f64, f64)) -> Self {
        Self {
            holds_where_assumed: c.holds_where_assumed(),
            machines: c
                .machines
                .into_iter()
                .zip(placement)
                .map(|(m, &i)| MachineCertificateSummary {
                    after_clearing: AfterClearing::new(from, end, &m.bound_exceeded, &m.input_deviates),
                    name: case.machines[i].name.clone(),
                    samples: m.samples,
                    worst_slack: m.worst_slack.is_finite().then_some(m.worst_slack),
                    violations: m.violations,
                    worst_slack_all: m.worst_slack_all,
                    violations_all: m.violations_all,
                    within_round_off: m.within_round_off,
                    bound_exceeded_s: total(&m.bound_exceeded),
                    bound_exceeded_by: m.bound_exceeded_by,
                    bound_exceeded: m.bound_exceeded,
                    limits_binding_s: total(&m.limits_binding),
                    limits_binding: m.limits_binding,
                    input_deviates_s: total(&m.input_deviates),
                    input_deviates: m.input_deviates,
                })
                .collect(),
            l2: c.l2,
            mu_paper,
        }
    }
}

/// The certificate along `run` (recorded with a trace); `None` unless the run used a derived
/// law of `design` (only a generated controller carries a certificate).
pub fn certify(
    case: &Case,
    prepared: &Prepared,
    design: Option<&DesignedLoop>,
    run: &Run,
) -> Result<Option<CertificateSummary>, AnalysisError> {
    let Some(design) = design.filter(|_| run.controller.is_derived()) else {
        return Ok(None);
    };
    if case.controller.voltage_loop.is_some() || case.controller.frequency_reference.is_some() {
        return Err(AnalysisError::Certificate {
            file: case.source.clone(),
            context: context(run.reading, run.controller),
            source: CertificateError::MovingReference,
        });
    }
    let (plant, _) = run_setup(case, prepared, run.controller)?;
    let op = &prepared.op;
    let trace = &run.result.trace;
    let disturbance = &prepared.study.scenario.disturbance;
    let fail = |source| AnalysisError::Certificate {
        file: case.source.clone(),
        context: context(run.reading, run.controller),
        source,
    };
    let placement = placement(&design.file, &plant).map_err(|source| AnalysisError::Controller {
        file: case.source.clone(),
        design: design.file.source.display().to_string(),
        source,
    })?;
    let cert = match &design.law {
        DerivedLaw::Excitation(d) => {
            let own: Vec<Option<f64>> = design.file.machines.iter().map(|m| m.own_susceptance).collect();
            certificate::excitation(&plant, op, d, &placement, &own, trace, disturbance)
        }
        DerivedLaw::SteamValve(d) => certificate::steam_valve(&plant, op, d, &placement, trace, disturbance),
        DerivedLaw::SteamValveAccel(_) => Err(CertificateError::AcceleratingPowerLoop),
    };
    let mu_paper = design.solution().mu.paper;
    let cert = cert.map_err(fail)?;
    let scenario = &prepared.study.scenario;
    let cleared = scenario
        .events
        .iter()
        .map(|e| e.t)
        .fold(scenario.t_start, f64::max);
    let end = trace.t.last().copied().unwrap_or(cleared);
    Ok(Some(CertificateSummary::new(
        case,
        cert,
        &placement,
        mu_paper,
        (cleared, end),
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn interval(start: f64, end: f64) -> Interval {
        Interval { start, end }
    }

    /// Overlapping intervals count once, and only their part after the clearing.
    #[test]
    fn the_time_after_clearing_counts_each_failing_instant_once() {
        let exceeded = [interval(0.1, 0.101), interval(2.0, 3.0)];
        let deviates = [interval(0.1, 0.9), interval(2.5, 4.0)];
        let a = AfterClearing::new(0.15, 10.0, &exceeded, &deviates);
        // [0.15, 0.9] and [2, 4] fail: 0.75 + 2 s of 9.85 s.
        assert!((a.assumed_fraction - (1.0 - 2.75 / 9.85)).abs() < 1e-12, "{a:?}");
        assert!((a.bound_exceeded_s - 1.0).abs() < 1e-12);
        assert!((a.input_deviates_s - 2.25).abs() < 1e-12);
        assert_eq!(
            AfterClearing::new(10.0, 10.0, &exceeded, &deviates).assumed_fraction,
            1.0
        );
    }
}
