//! Simulation: integrate the plant segment by segment with `ode_solvers`, landing exactly on
//! every switching instant (topology events, the disturbance switching, zero-order-hold
//! samples) and restarting the solver there, so no stage straddles a discontinuity.

mod integrate;
mod options;
mod pointwise;
mod schedule;
mod segment;

pub use integrate::{STRETCH_BYTES, stretch_steps};
pub use options::{
    ATOL_MAX, MAX_STEPS_PER_SEGMENT_MAX, RTOL_MAX, RTOL_MIN, SYNC_LOSS_THRESHOLD_MAX_DEG, SimOptions, Solver,
};
pub use pointwise::{
    closed_loop_derivative, closed_loop_rhs, closed_loop_rhs_held, closed_loop_state,
    closed_loop_state_names, sampled_commands, sampled_inputs,
};
pub use schedule::SampleKind;
pub use segment::LossOfSynchronism;

use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;

use integrate::integrate;
use schedule::boundaries;
use segment::{Held, LawStates, Segment, SyncMonitor, Workspace, inertia_weighted_mean};

use super::control::{Evaluation, FieldInput, MachineControl, TurbineInput};
use super::electrical::Electrical;
use super::error::{Quantity, SimError};
use super::generator::Generator;
use super::init::OperatingPoint;
use super::measurement::LocalMeasurement;
use super::model::Plant;
use super::network::{ReducedNetwork, Topology};
use super::scenario::{EventAction, Scenario};
use super::summary::RunSummary;
use super::trace::{CoiTrace, Trace};
use crate::number::Num;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// Reached the horizon in synchronism.
    Completed,
    /// Stopped early: an angle left the synchronism band.
    LostSynchronism(LossOfSynchronism),
}

/// Solver work.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SimStats {
    pub segments: usize,
    pub accepted_steps: u64,
    pub rejected_steps: u64,
    pub evaluations: u64,
}

/// Result of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimResult {
    pub outcome: Outcome,
    /// Empty when [`SimOptions::record_trace`] is off; thinned (never longer than
    /// [`SimOptions::max_trace_bytes`] allows) when the run has more points than that.
    pub trace: Trace,
    /// What the metrics are made of, gathered at every accepted point whatever the trace
    /// keeps; empty when [`SimOptions::record_trace`] is off.
    pub summary: RunSummary,
    /// Time of the last state: the horizon, or the step at which synchronism was lost.
    pub t_final: f64,
    /// The plant's state at `t_final` (the field laws' own states are not part of it).
    pub final_state: Vec<f64>,
    pub stats: SimStats,
}

impl SimResult {
    pub fn is_stable(&self) -> bool {
        matches!(self.outcome, Outcome::Completed)
    }
}

/// Every state of `x` and every reference value of `op` is finite: a NaN or infinite input
/// is a [`SimError::NonFiniteInput`] naming the state and the machine, not a trace of NaN.
pub(crate) fn finite_inputs(plant: &Plant, x: &[f64], op: &OperatingPoint) -> Result<(), SimError> {
    let bad = |what: String, value: f64| Err(SimError::NonFiniteInput { what, value });
    if let Some(k) = x.iter().position(|v| !v.is_finite()) {
        return match plant.state_quantity(k) {
            Some((machine, Quantity::State(name))) => {
                bad(format!("state `{name}` of machine #{machine}"), x[k])
            }
            Some((machine, Quantity::SlotState(s))) => {
                bad(format!("state `{s}` of machine #{machine}"), x[k])
            }
            _ => bad(format!("state #{k}"), x[k]),
        };
    }
    for (i, m) in op.machines.iter().enumerate() {
        for (name, v) in [("delta0", m.delta0), ("e_f0", m.e_f0), ("p_c0", m.p_c0)] {
            if !v.is_finite() {
                return bad(format!("operating point `{name}` of machine #{i}"), v);
            }
        }
    }
    Ok(())
}

/// Runs `scenario` from the operating point `op`.
pub fn simulate(
    plant: &Plant,
    op: &OperatingPoint,
    controls: &[MachineControl],
    scenario: &Scenario,
    options: &SimOptions,
) -> Result<SimResult, SimError> {
    simulate_from(plant, op, &op.state, controls, scenario, options)
}

/// Runs `scenario` from an arbitrary initial state `x0`; `op` still supplies the reference
/// values (`δ0` for the synchronism test, `E_f0` and `P_c0` for held inputs).
pub fn simulate_from(
    plant: &Plant,
    op: &OperatingPoint,
    x0: &[f64],
    controls: &[MachineControl],
    scenario: &Scenario,
    options: &SimOptions,
) -> Result<SimResult, SimError> {
    options.validate()?;
    let n = plant.n_machines();
    if x0.len() != plant.n_states() {
        return Err(SimError::StateLength {
            expected: plant.n_states(),
            got: x0.len(),
        });
    }
    finite_inputs(plant, x0, op)?;
    validate_controls(plant, op, controls, scenario)?;
    let events = scenario.validated_events(plant)?;
    let (initial, bounds) = boundaries(scenario, &events, controls, options.boundary_merge_tol);
    // A segment longer than its step budget allows at `max_step` cannot be completed: say so
    // before integrating (and allocating) for minutes.
    let mut start = scenario.t_start;
    for b in &bounds {
        let least = ((b.t - start) / options.max_step).ceil();
        if least > f64::from(options.max_steps_per_segment) {
            return Err(SimError::InvalidOption {
                option: "max_step",
                problem: format!(
                    "{} s needs at least {least:.0} steps for the segment [{}, {}] s, more than max_steps_per_segment = {}: raise max_step or the budget",
                    Num(options.max_step),
                    Num(start),
                    Num(b.t),
                    options.max_steps_per_segment
                ),
            });
        }
        start = b.t;
    }

    let mut topology = Topology::intact();
    for a in &initial {
        apply(&mut topology, *a);
    }
    let mut cache: BTreeMap<Topology, ReducedNetwork> = BTreeMap::new();
    let mut t = scenario.t_start;
    // The field laws' own states follow the plant's, from their initial values at t_start.
    let law_states = LawStates::of(plant, controls);
    let run_controls = RunControls {
        plant,
        op,
        controls,
        law_states: &law_states,
    };
    let mut x = x0.to_vec();
    x.resize(plant.n_states() + law_states.len(), 0.0);
    let mut held = Held::prefault(op);
    let all_samples: Vec<(usize, SampleKind)> = (0..n)
        .flat_map(|i| [(i, SampleKind::Field), (i, SampleKind::Valve)])
        .collect();
    {
        let net = network(plant, scenario, &mut cache, &topology, t)?;
        run_controls.initialize_law_states(net, t, &mut x)?;
        run_controls.sample(net, &all_samples, t, &x, &mut held)?;
    }
    // Without an infinite bus the angles are judged relative to the centre of inertia.
    let coi_weights: Option<Vec<f64>> = plant
        .uses_centre_of_inertia()
        .then(|| plant.machines().iter().map(|m| m.h).collect());
    let mut delta0: Vec<f64> = op.machines.iter().map(|m| m.delta0).collect();
    let mut trace = options.record_trace.then(|| {
        let mut tr = Trace::new(n);
        tr.row_limit = options.trace_rows(n, law_states.len());
        tr.law_states = law_states.trace_columns(controls);
        tr
    });
    // The metrics measure deviations from δ0 (without an infinite bus: δ0 − δ_COI0, degrees).
    let mut summary_delta0: Vec<f64> = op.machines.iter().map(|m| m.delta0.to_degrees()).collect();
    if let Some(h) = &coi_weights {
        let coi0 = inertia_weighted_mean(h, delta0.iter().copied());
        delta0.iter_mut().for_each(|d| *d -= coi0);
        summary_delta0.iter_mut().for_each(|d| *d -= coi0.to_degrees());
        if let Some(tr) = trace.as_mut() {
            tr.coi = Some(CoiTrace {
                delta0_deg: coi0.to_degrees(),
                ..CoiTrace::default()
            });
        }
    }
    let mut summary = options
        .record_trace
        .then(|| RunSummary::new(summary_delta0.into_iter()));
    let mut sync = SyncMonitor {
        threshold: options.sync_loss_threshold_deg.to_radians(),
        prev_dev: Vec::new(),
        delta0,
        coi_weights,
        delta_index: plant.spans().iter().map(|s| s.delta).collect(),
        prev_t: t,
        lost: None,
    };
    sync.prev_dev = sync.initial_deviations(&x);
    let mut stats = SimStats::default();

    for b in &bounds {
        if b.t <= t {
            continue;
        }
        // A segment may stop early to put a valve back on its stop; it then resumes from
        // there on the same topology until it reaches the boundary.
        while t < b.t {
            let net = network(plant, scenario, &mut cache, &topology, t)?;
            let mut seg = Segment {
                plant,
                net,
                controls,
                law_states: &law_states,
                held: &held,
                op,
                d: scenario.disturbance.values(n, 0.5 * (t + b.t)),
                nonfinite: Cell::new(None),
                evaluations: Cell::new(0),
                sync: &mut sync,
                trace: trace.as_mut(),
                summary: summary.as_mut(),
                record_interval: options.record_interval,
                valve_overshoot: false,
                ws: RefCell::new(Workspace::new(plant, net, &law_states)),
            };
            seg.point(t, &x, true);
            let result = integrate(&mut seg, t, b.t, &x, options);
            let nonfinite = seg.nonfinite.get();
            stats.segments += 1;
            match result {
                Ok((t_last, mut y_last, s)) => {
                    stats.accepted_steps += u64::from(s.accepted_steps);
                    stats.rejected_steps += u64::from(s.rejected_steps);
                    stats.evaluations += u64::from(s.num_eval);
                    if seg.valve_overshoot {
                        seg.project_valves(&mut y_last);
                        drop(seg);
                        x = y_last;
                        // A stop on the boundary's last step has reached the boundary.
                        t = if b.t - t_last <= options.boundary_merge_tol {
                            b.t
                        } else {
                            t_last
                        };
                        continue;
                    }
                    drop(seg);
                    x = y_last;
                    if let Some(lost) = sync.lost {
                        x.truncate(plant.n_states());
                        return Ok(SimResult {
                            outcome: Outcome::LostSynchronism(lost),
                            trace: trace.unwrap_or_default(),
                            summary: summary.unwrap_or_default(),
                            t_final: t_last,
                            final_state: x,
                            stats,
                        });
                    }
                    t = b.t;
                }
                Err((t_fail, failure)) => {
                    return Err(match nonfinite {
                        Some((t, machine, quantity)) => SimError::NonFinite { t, machine, quantity },
                        None => SimError::Solver {
                            t: t_fail,
                            segment_start: t,
                            segment_end: b.t,
                            failure,
                        },
                    });
                }
            }
        }
        t = b.t;
        for a in &b.events {
            apply(&mut topology, *a);
        }
        if !b.samples.is_empty() {
            let net = network(plant, scenario, &mut cache, &topology, t)?;
            run_controls.sample(net, &b.samples, t, &x, &mut held)?;
        }
    }
    if trace.is_some() || summary.is_some() {
        // Final row at the horizon with the final topology and held inputs.
        let net = network(plant, scenario, &mut cache, &topology, t)?;
        let mut seg = Segment {
            plant,
            net,
            controls,
            law_states: &law_states,
            held: &held,
            op,
            d: scenario.disturbance.values(n, t),
            nonfinite: Cell::new(None),
            evaluations: Cell::new(0),
            sync: &mut sync,
            trace: trace.as_mut(),
            summary: summary.as_mut(),
            record_interval: 0.0,
            valve_overshoot: false,
            ws: RefCell::new(Workspace::new(plant, net, &law_states)),
        };
        seg.point(t, &x, true);
    }
    x.truncate(plant.n_states());
    Ok(SimResult {
        outcome: Outcome::Completed,
        trace: trace.unwrap_or_default(),
        summary: summary.unwrap_or_default(),
        t_final: t,
        final_state: x,
        stats,
    })
}

fn apply(topology: &mut Topology, action: EventAction) {
    // The sequence was replayed by `validated_events`, so each switching changes state.
    match action {
        EventAction::FaultOn(f) => topology.fault_on(f),
        EventAction::FaultOff(f) => topology.fault_off(f),
        EventAction::OpenLine(l) => topology.open(l),
        EventAction::CloseLine(l) => topology.close(l),
    };
}

/// The reduced network of `topology`, reduced once and cached.
fn network<'c>(
    plant: &Plant,
    scenario: &Scenario,
    cache: &'c mut BTreeMap<Topology, ReducedNetwork>,
    topology: &Topology,
    t: f64,
) -> Result<&'c ReducedNetwork, SimError> {
    if !cache.contains_key(topology) {
        let net = plant
            .reduce(topology, &scenario.faults)
            .map_err(|source| SimError::Network { t, source })?;
        cache.insert(topology.clone(), net);
    }
    Ok(&cache[topology])
}

/// A run's controls with what evaluating them outside a segment takes: the plant, its
/// operating point, and where the field laws' own states sit.
pub(super) struct RunControls<'a> {
    pub plant: &'a Plant,
    pub op: &'a OperatingPoint,
    pub controls: &'a [MachineControl],
    pub law_states: &'a LawStates,
}

impl RunControls<'_> {
    /// What machine `i`'s controller measures at `(t, x)`: on a library generator with the
    /// mechanical power its governor gives (held at `P_m0` when the run holds its torque), as
    /// the segment's evaluation gives it.
    fn measurement(&self, t: f64, x: &[f64], el: &[Electrical], i: usize) -> LocalMeasurement {
        let m = self.plant.measurement(t, x, el, i);
        let Generator::Standard(g) = &self.plant.generators()[i] else {
            return m;
        };
        let span = self.plant.span(i);
        let o = g.offsets();
        let x_g = &x[span.start + o.governor..span.start + o.end];
        let op = &self.op.machines[i];
        let v = segment::slot_vars(self.plant, i, t, x, &el[i], op, 0.0);
        let own_turbine = matches!(self.controls[i].turbine, TurbineInput::Standard);
        let (p_m, _) = segment::library_torque(g, own_turbine, x_g, &v, op.p_m0);
        LocalMeasurement { p_m, ..m }
    }

    /// The field laws' own states at `(t, x)` into their places in `x` (after the plant's); a
    /// law that starts a state at a non-finite value is a [`SimError::NonFiniteInput`] naming
    /// it.
    pub fn initialize_law_states(&self, net: &ReducedNetwork, t: f64, x: &mut [f64]) -> Result<(), SimError> {
        if self.law_states.len() == 0 {
            return Ok(());
        }
        let el = self.plant.electrical(net, x);
        let n_plant = self.law_states.offset;
        for (i, r) in self.law_states.ranges.iter().enumerate() {
            if let (false, FieldInput::Law { controller, .. }) = (r.is_empty(), &self.controls[i].field) {
                let meas = self.measurement(t, x, &el, i);
                let z = &mut x[n_plant + r.start..n_plant + r.end];
                controller.initial_states(&meas, z);
                if let Some(k) = z.iter().position(|v| !v.is_finite()) {
                    let name = controller.state_names().get(k).copied().unwrap_or("?");
                    return Err(SimError::NonFiniteInput {
                        what: format!("initial value of the field law's state `{name}` of machine #{i}"),
                        value: z[k],
                    });
                }
            }
        }
        Ok(())
    }

    /// Refreshes the zero-order holds listed in `due` at `(t, x)` (`x` with the field laws'
    /// states after the plant's).
    pub fn sample(
        &self,
        net: &ReducedNetwork,
        due: &[(usize, SampleKind)],
        t: f64,
        x: &[f64],
        held: &mut [Held],
    ) -> Result<(), SimError> {
        let el = self.plant.electrical(net, x);
        for &(i, kind) in due {
            let meas = self.measurement(t, x, &el, i);
            match (kind, &self.controls[i].field, &self.controls[i].turbine) {
                (
                    SampleKind::Field,
                    FieldInput::Law {
                        controller,
                        evaluation: Evaluation::Sampled { .. },
                    },
                    _,
                ) => {
                    let v = controller.field_voltage(&meas, self.law_states.of_machine(x, i));
                    if v.is_nan() {
                        return Err(SimError::NonFinite {
                            t,
                            machine: i,
                            quantity: Quantity::FieldCommand,
                        });
                    }
                    held[i].e_f_command = v;
                }
                (
                    SampleKind::Valve,
                    _,
                    TurbineInput::Governor {
                        controller,
                        evaluation: Evaluation::Sampled { .. },
                    },
                ) => {
                    let v = controller.valve_command(&meas);
                    if v.is_nan() {
                        return Err(SimError::NonFinite {
                            t,
                            machine: i,
                            quantity: Quantity::ValveCommand,
                        });
                    }
                    held[i].p_c_command = v;
                }
                _ => {}
            }
        }
        Ok(())
    }
}

/// One control and one operating-point machine per plant machine.
pub(super) fn check_counts(
    plant: &Plant,
    op: &OperatingPoint,
    controls: &[MachineControl],
) -> Result<(), SimError> {
    let n = plant.n_machines();
    if controls.len() != n {
        return Err(SimError::ControlCount {
            expected: n,
            got: controls.len(),
        });
    }
    if op.machines.len() != n {
        return Err(SimError::InvalidControl {
            machine: op.machines.len().min(n),
            problem: format!(
                "the operating point has {} machines, the plant {n}",
                op.machines.len()
            ),
        });
    }
    Ok(())
}

fn validate_controls(
    plant: &Plant,
    op: &OperatingPoint,
    controls: &[MachineControl],
    scenario: &Scenario,
) -> Result<(), SimError> {
    check_counts(plant, op, controls)?;
    let span = scenario.horizon - scenario.t_start;
    for (i, c) in controls.iter().enumerate() {
        let problem = match (&plant.generators()[i], &c.field, &c.turbine) {
            (Generator::Paper, FieldInput::Standard, _) => {
                Some("the paper's machine has no standard exciter (FieldInput::Standard)".to_string())
            }
            (Generator::Paper, _, TurbineInput::Standard) => {
                Some("the paper's machine has no standard governor (TurbineInput::Standard)".to_string())
            }
            (Generator::Standard(g), FieldInput::Standard, _) if g.exciter().is_none() => Some(format!(
                "{} has no exciter to drive its field (FieldInput::Standard); hold it (Constant)",
                plant.generators()[i].describe()
            )),
            (Generator::Standard(g), _, TurbineInput::Standard) if g.governor().is_none() => Some(format!(
                "{} has no governor (TurbineInput::Standard); hold its torque (ConstantPm)",
                plant.generators()[i].describe()
            )),
            (Generator::Standard(_), _, TurbineInput::Governor { .. }) => Some(format!(
                "a steam-valve law drives the paper's turbine (4)–(5); {} has none",
                plant.generators()[i].describe()
            )),
            _ => None,
        };
        if let Some(problem) = problem {
            return Err(SimError::InvalidControl { machine: i, problem });
        }
        let (field, valve) = c.evaluations();
        for eval in [field, valve].into_iter().flatten() {
            if let Evaluation::Sampled { period } = eval {
                if !(period.is_finite() && period > 0.0) {
                    return Err(SimError::InvalidControl {
                        machine: i,
                        problem: format!("sampling period must be positive, got {}", Num(period)),
                    });
                }
                if span / period > 1e8 {
                    return Err(SimError::InvalidControl {
                        machine: i,
                        problem: format!("sampling period {period} s gives more than 1e8 samples"),
                    });
                }
            }
        }
        if valve.is_some() {
            let (m, lim) = (&op.machines[i], &plant.machines()[i].valve_limits);
            if !(lim.x_e_min..=lim.x_e_max).contains(&m.x_e0) {
                return Err(SimError::InvalidControl {
                    machine: i,
                    problem: format!(
                        "steady valve opening X_e0 = P_m0/K_m = {:.4} lies outside the valve range [{}, {}]",
                        m.x_e0, lim.x_e_min, lim.x_e_max
                    ),
                });
            }
            if !(lim.p_c_min..=lim.p_c_max).contains(&m.p_c0) {
                return Err(SimError::InvalidControl {
                    machine: i,
                    problem: format!(
                        "steady valve command P_c0 = {:.4} lies outside the command range [{}, {}]",
                        m.p_c0, lim.p_c_min, lim.p_c_max
                    ),
                });
            }
        }
    }
    Ok(())
}
