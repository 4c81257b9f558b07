//! One segment of the integration: the plant with a fixed topology, fixed disturbance and
//! fixed held (sampled) inputs, as an `ode_solvers::System`.

use std::cell::{Cell, RefCell};
use std::ops::Range;

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};
use ode_solvers::System;

use super::schedule::SampleKind;
use crate::components::{ExciterDynamics, GovernorDynamics, MachineDynamics, StabilizerDynamics, Vars};
use crate::control::{Evaluation, FieldInput, MachineControl, TurbineInput};
use crate::dynamics::{MachineDrive, TurbineDrive, ValveMotion};
use crate::electrical::{
    Electrical, NetworkWorkspace, excitation_interconnection_into, loaded_electrical_into,
};
use crate::error::Quantity;
use crate::generator::{Generator, Standard};
use crate::init::{MachineOperatingPoint, OperatingPoint};
use crate::measurement::LocalMeasurement;
use crate::model::Plant;
use crate::network::ReducedNetwork;
use crate::state::{MachineState, StateVar};
use crate::summary::{MachinePoint, RunSummary};
use crate::trace::{LawStateTrace, LimitFlags, MACHINE_COLUMNS, MachineSample, Trace};

/// Commands held by zero-order holds between samples (before limits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Held {
    pub e_f_command: f64,
    pub p_c_command: f64,
}

impl Held {
    /// Every machine's commands at their prefault values, as a run starts.
    pub fn prefault(op: &OperatingPoint) -> Vec<Held> {
        (op.machines.iter())
            .map(|m| Held {
                e_f_command: m.e_f0,
                p_c_command: m.p_c0,
            })
            .collect()
    }

    /// The command a sample of `kind` refreshes.
    pub fn command_mut(&mut self, kind: SampleKind) -> &mut f64 {
        match kind {
            SampleKind::Field => &mut self.e_f_command,
            SampleKind::Valve => &mut self.p_c_command,
        }
    }
}

/// Loss of synchronism: `|δ_i − δ_i0|` crossed the threshold (with an infinite bus), or
/// `|(δ_i − δ_COI) − (δ_i0 − δ_COI0)|` (without one: the angles relative to the centre of
/// inertia, since all machines may drift together).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LossOfSynchronism {
    /// Crossing time (s), interpolated linearly between the two solver steps around it.
    pub t: f64,
    /// 0-based machine index.
    pub machine: usize,
    /// The threshold that was crossed (degrees).
    pub threshold_deg: f64,
}

/// Watches the angles at accepted steps.
#[derive(Debug, Clone)]
pub(crate) struct SyncMonitor {
    pub threshold: f64,
    /// `δ_i0`, or `δ_i0 − δ_COI0` when `coi_weights` is set.
    pub delta0: Vec<f64>,
    /// `H_i` when the angles are judged relative to the centre of inertia.
    pub coi_weights: Option<Vec<f64>>,
    /// Where each machine's δ sits in the state vector.
    pub delta_index: Vec<usize>,
    pub prev_t: f64,
    pub prev_dev: Vec<f64>,
    pub lost: Option<LossOfSynchronism>,
}

impl SyncMonitor {
    /// Checks the state `x` at time `t`; returns true on loss of synchronism.
    pub fn check(&mut self, t: f64, x: &[f64]) -> bool {
        let mut first: Option<LossOfSynchronism> = None;
        let coi = self
            .coi_weights
            .as_deref()
            .map(|h| coi_angle(h, &self.delta_index, x))
            .unwrap_or(0.0);
        for (i, d0) in self.delta0.iter().enumerate() {
            let dev = self.deviation(x, i, *d0, coi);
            if dev > self.threshold {
                let prev = self.prev_dev[i];
                let frac = if dev > prev {
                    ((self.threshold - prev) / (dev - prev)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                let tc = self.prev_t + frac * (t - self.prev_t);
                if first.is_none_or(|f| tc < f.t) {
                    first = Some(LossOfSynchronism {
                        t: tc,
                        machine: i,
                        threshold_deg: self.threshold.to_degrees(),
                    });
                }
            }
            self.prev_dev[i] = dev;
        }
        self.prev_t = t;
        if first.is_some() {
            self.lost = first;
        }
        first.is_some()
    }
}

impl SyncMonitor {
    /// `|δ_i − δ_i0|`, or the same relative to the centre of inertia `coi`.
    fn deviation(&self, x: &[f64], i: usize, d0: f64, coi: f64) -> f64 {
        let delta = x[self.delta_index[i]];
        if self.coi_weights.is_some() {
            (delta - coi - d0).abs()
        } else {
            (delta - d0).abs()
        }
    }

    /// The deviations at the initial state (the first `prev_dev`).
    pub fn initial_deviations(&self, x: &[f64]) -> Vec<f64> {
        let coi = self
            .coi_weights
            .as_deref()
            .map(|h| coi_angle(h, &self.delta_index, x))
            .unwrap_or(0.0);
        (0..self.delta0.len())
            .map(|i| self.deviation(x, i, self.delta0[i], coi))
            .collect()
    }
}

/// `δ_COI = Σ H_i δ_i / Σ H_i` of the state `x`, δ_i at `x[delta_index[i]]`.
fn coi_angle(h: &[f64], delta_index: &[usize], x: &[f64]) -> f64 {
    inertia_weighted_mean(h, delta_index.iter().map(|&k| x[k]))
}

/// `Σ H_i v_i / Σ H_i`.
pub(crate) fn inertia_weighted_mean(h: &[f64], v: impl Iterator<Item = f64>) -> f64 {
    h.iter().zip(v).map(|(h, v)| h * v).sum::<f64>() / h.iter().sum::<f64>()
}

/// A non-finite value met during an evaluation.
pub(crate) type NonFiniteRecord = (f64, usize, Quantity);

/// The inputs of one machine at an evaluation, before and after the limits (for a trace row).
#[derive(Debug, Clone, Copy, Default)]
struct Inputs {
    e_f_command: f64,
    e_f: f64,
    field_clipped: bool,
    p_c_command: f64,
    p_c: f64,
    p_c_clipped: bool,
    /// A library generator's mechanical torque and whether its governor is on a limit.
    p_m: f64,
    governor_limit: bool,
}

/// Scratch space of the right-hand side: allocated once per segment, reused by every
/// evaluation, so the solver's calls allocate nothing.
pub(crate) struct Workspace {
    network: NetworkWorkspace,
    el: Vec<Electrical>,
    drives: Vec<MachineDrive>,
    inputs: Vec<Inputs>,
    motion: Vec<ValveMotion>,
    /// The derivative at a recorded point, `γ` and the trace row itself.
    row_dx: Vec<f64>,
    gamma: Vec<f64>,
    pub samples: Vec<MachineSample>,
    /// The limits active at the last evaluation, and its time: the solvers' last evaluation
    /// before an accepted step is reported is at that step's point (Dormand–Prince's
    /// first-same-as-last stage; DOP853's evaluation for the next step), so the metrics read
    /// them there instead of evaluating again.
    flags: Vec<LimitFlags>,
    last_t: f64,
}

impl Workspace {
    /// For `plant` on `net`, with the field laws' own states `law_states` after the plant's.
    pub fn new(plant: &Plant, net: &ReducedNetwork, law_states: &LawStates) -> Self {
        let n = plant.n_machines();
        let held = MachineDrive {
            e_f: 0.0,
            turbine: TurbineDrive::ConstantPm,
            d: 0.0,
        };
        Self {
            network: NetworkWorkspace::new(net),
            el: vec![Electrical::default(); n],
            drives: vec![held; n],
            inputs: vec![Inputs::default(); n],
            motion: vec![ValveMotion::default(); n],
            row_dx: vec![0.0; plant.n_states() + law_states.len()],
            gamma: vec![0.0; n],
            samples: vec![MachineSample::default(); n],
            flags: vec![LimitFlags::default(); n],
            last_t: f64::NAN,
        }
    }
}

/// Everything the right-hand side depends on in one segment.
pub(crate) struct Segment<'a> {
    pub plant: &'a Plant,
    pub net: &'a ReducedNetwork,
    pub controls: &'a [MachineControl],
    /// Where the field laws' own states sit in the integrated vector.
    pub law_states: &'a LawStates,
    pub held: &'a [Held],
    pub op: &'a OperatingPoint,
    pub d: Vec<f64>,
    pub nonfinite: Cell<Option<NonFiniteRecord>>,
    /// Right-hand side evaluations so far.
    pub evaluations: Cell<u64>,
    pub sync: &'a mut SyncMonitor,
    pub trace: Option<&'a mut Trace>,
    /// The metrics' fold over every accepted point (`None`: no metrics wanted).
    pub summary: Option<&'a mut RunSummary>,
    /// Smallest spacing of the rows recorded at accepted steps (`SimOptions::record_interval`,
    /// widened by the trace's memory bound).
    pub record_interval: f64,
    /// Set by `solout` when a governed valve stepped past a stop: the segment stops there
    /// so the caller can put the valve back on its stop (the non-windup integrator) and
    /// restart.
    pub valve_overshoot: bool,
    /// The right-hand side's scratch space ([`Workspace::new`] for `plant` and `net`).
    pub ws: RefCell<Workspace>,
}

/// What the slots of library generator `i` see at `(t, x)` from its electrical quantities `e`,
/// its operating point's references and the disturbance `d`; the field current, the
/// stabilizer's output, the field voltage and the torque are the caller's to fill in.
pub(crate) fn slot_vars(
    plant: &Plant,
    i: usize,
    t: f64,
    x: &[f64],
    e: &Electrical,
    op: &MachineOperatingPoint,
    d: f64,
) -> Vars {
    let span = plant.span(i);
    Vars {
        t,
        omega0: plant.omega0(),
        delta: x[span.delta],
        omega: x[span.omega],
        i_d: e.i_d,
        i_q: e.i_q,
        v_d: e.v_d,
        v_q: e.v_q,
        v_t: e.v_t,
        p_e: e.p_e,
        q_e: e.q_e,
        v_ref: op.v_ref.unwrap_or(0.0),
        p_ref: op.p_ref.unwrap_or(0.0),
        d,
        ..Vars::default()
    }
}

/// A library generator's mechanical torque and whether a governor limit acts: its governor's
/// output at its states `x_g` when the run uses it (`own_turbine`), `p_m0` held otherwise.
pub(crate) fn library_torque(
    g: &Standard,
    own_turbine: bool,
    x_g: &[f64],
    v: &Vars,
    p_m0: f64,
) -> (f64, bool) {
    match (g.governor(), own_turbine) {
        (Some(gov), true) => (gov.output(x_g, v), gov.at_limit(x_g, v)),
        _ => (p_m0, false),
    }
}

/// Where the field laws' own states sit in the integrated vector: after the plant's
/// `offset` states, machine after machine (an empty range for a static law or no law).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct LawStates {
    /// The plant's number of states.
    pub offset: usize,
    /// Machine `i`'s states among the laws' (from 0).
    pub ranges: Vec<Range<usize>>,
}

impl LawStates {
    pub fn of(plant: &Plant, controls: &[MachineControl]) -> Self {
        let mut start = 0;
        let ranges = controls
            .iter()
            .map(|c| {
                let n = match &c.field {
                    FieldInput::Law { controller, .. } => controller.n_states(),
                    _ => 0,
                };
                start += n;
                start - n..start
            })
            .collect();
        Self {
            offset: plant.n_states(),
            ranges,
        }
    }

    /// The number of the laws' states.
    pub fn len(&self) -> usize {
        self.ranges.last().map_or(0, |r| r.end)
    }

    /// The laws' states of the integrated vector `x`.
    pub fn all<'x>(&self, x: &'x [f64]) -> &'x [f64] {
        &x[self.offset..]
    }

    /// Machine `i`'s law states in the integrated vector `x`.
    pub fn of_machine<'x>(&self, x: &'x [f64], i: usize) -> &'x [f64] {
        &self.all(x)[self.ranges[i].clone()]
    }

    /// The name of machine `i`'s `k`-th law state, as its law gives it (`None` where the law
    /// names fewer states than it has).
    pub fn name(controls: &[MachineControl], i: usize, k: usize) -> Option<&'static str> {
        match &controls[i].field {
            FieldInput::Law { controller, .. } => controller.state_names().get(k).copied(),
            _ => None,
        }
    }

    /// The trace's columns of the law states, empty, in the integrated vector's order. A state
    /// its law does not name is `state<k>`; a name that is a machine column's (`omega` would
    /// give `omega_30_1` twice) or an earlier state's of the same law gets its index appended,
    /// so that no two CSV columns share a name.
    pub fn trace_columns(&self, controls: &[MachineControl]) -> Vec<LawStateTrace> {
        let mut columns: Vec<LawStateTrace> = Vec::with_capacity(self.len());
        for (i, r) in self.ranges.iter().enumerate() {
            for k in 0..r.len() {
                let mut name = Self::name(controls, i, k).map_or_else(|| format!("state{k}"), str::to_string);
                let taken = |n: &str| {
                    MACHINE_COLUMNS.contains(&n) || columns.iter().any(|c| c.machine == i && c.name == n)
                };
                if taken(&name) {
                    name = format!("{name}{k}");
                }
                columns.push(LawStateTrace {
                    machine: i,
                    name,
                    values: Vec::new(),
                });
            }
        }
        columns
    }
}

impl Segment<'_> {
    /// Field command of machine `i` before limits, at the laws' states `z`; with a law that
    /// has states of its own, also their derivatives into `dz`.
    fn field_command(&self, i: usize, m: &LocalMeasurement, z: &[f64], dz: &mut [f64]) -> f64 {
        match &self.controls[i].field {
            // `Standard` is for library generators (the validation refuses it elsewhere).
            FieldInput::Constant | FieldInput::Standard => self.op.machines[i].e_f0,
            FieldInput::Law {
                controller,
                evaluation,
            } => {
                let r = self.law_states.ranges[i].clone();
                if !r.is_empty() {
                    controller.state_derivatives(m, &z[r.clone()], &mut dz[r.clone()]);
                }
                match evaluation {
                    Evaluation::Continuous => controller.field_voltage(m, &z[r]),
                    Evaluation::Sampled { .. } => self.held[i].e_f_command,
                }
            }
        }
    }

    /// Valve command of machine `i` before limits, `None` for constant `P_m`.
    fn valve_command(&self, i: usize, m: &LocalMeasurement) -> Option<f64> {
        match &self.controls[i].turbine {
            TurbineInput::ConstantPm | TurbineInput::Standard => None,
            TurbineInput::Governor {
                controller,
                evaluation: Evaluation::Continuous,
            } => Some(controller.valve_command(m)),
            TurbineInput::Governor { .. } => Some(self.held[i].p_c_command),
        }
    }

    /// Writes `dx` at `(t, x)`: (8)–(13), the inputs after their limits, (1)–(5). With
    /// `full`, also the trace row into `ws.samples` (`γ_i` of (16) included).
    pub fn evaluate(&self, ws: &mut Workspace, t: f64, x: &[f64], dx: &mut [f64], full: bool) {
        let Workspace {
            network,
            el,
            drives,
            inputs,
            motion,
            gamma,
            samples,
            flags,
            last_t,
            ..
        } = ws;
        self.plant.load_sources(x, network);
        loaded_electrical_into(self.net, self.plant.stator(), network, el);
        // The field laws' own states follow the plant's.
        let z = self.law_states.all(x);
        let (dx, dz) = dx.split_at_mut(self.law_states.offset);
        // A law writes only its own states' derivatives: clear the rest of the solver's stage.
        dz.fill(0.0);
        for (i, machine) in self.plant.machines().iter().enumerate() {
            if let Generator::Standard(g) = &self.plant.generators()[i] {
                let u = self.standard_into(i, g, t, x, el, (&mut *dx, &mut *dz));
                flags[i] = LimitFlags {
                    field: u.field_clipped,
                    valve_position: u.governor_limit,
                    ..LimitFlags::default()
                };
                motion[i] = ValveMotion::default();
                if full {
                    inputs[i] = u;
                }
                continue;
            }
            let meas = self.plant.measurement(t, x, el, i);
            let e_f_command = self.field_command(i, &meas, z, dz);
            let (e_f, field_clipped) = machine.field_limits.apply(e_f_command);
            if !e_f.is_finite() {
                self.flag(t, i, Quantity::FieldCommand);
            }
            let p_c_cmd = self.valve_command(i, &meas);
            let (turbine, p_c, p_c_clipped) = match p_c_cmd {
                None => (TurbineDrive::ConstantPm, self.op.machines[i].p_c0, false),
                Some(cmd) => {
                    let (p_c, clipped) = machine.valve_limits.apply_command(cmd);
                    if !p_c.is_finite() {
                        self.flag(t, i, Quantity::ValveCommand);
                    }
                    (TurbineDrive::Valve { p_c }, p_c, clipped)
                }
            };
            drives[i] = MachineDrive {
                e_f,
                turbine,
                d: self.d[i],
            };
            motion[i] = self.plant.paper_derivative_into(i, el, x, &drives[i], dx);
            flags[i] = LimitFlags {
                field: field_clipped,
                valve_position: motion[i].at_stop,
                valve_rate: motion[i].rate_limited,
                valve_command: p_c_clipped,
            };
            // Only a trace row reads the inputs back.
            if full {
                inputs[i] = Inputs {
                    e_f_command,
                    e_f,
                    field_clipped,
                    p_c_command: p_c_cmd.unwrap_or(p_c),
                    p_c,
                    p_c_clipped,
                    p_m: f64::NAN,
                    governor_limit: false,
                };
            }
        }
        *last_t = t;
        if let Some(k) = dx.iter().position(|v| !v.is_finite())
            && let Some((machine, q)) = self.plant.state_quantity(k)
        {
            self.flag(t, machine, q);
        }
        if let Some(k) = dz.iter().position(|v| !v.is_finite())
            && let Some(machine) = self.law_states.ranges.iter().position(|r| r.contains(&k))
        {
            self.flag(t, machine, self.law_state_quantity(machine, k));
        }
        if !full {
            return;
        }
        if self.plant.all_paper() {
            excitation_interconnection_into(self.net, x, dx, network, gamma);
        } else {
            // γ of (16) is the paper machine's interconnection: not defined with library ones.
            gamma.fill(f64::NAN);
        }
        for (i, row) in samples.iter_mut().enumerate() {
            let (el, u) = (&el[i], &inputs[i]);
            let span = self.plant.span(i);
            let g = el.p_e - self.op.machines[i].p_m0;
            *row = match &self.plant.generators()[i] {
                Generator::Paper => {
                    let s = MachineState::read_at(x, span.start);
                    MachineSample {
                        delta: s.delta,
                        omega: s.omega,
                        e_q_prime: s.e_q_prime,
                        p_m: s.p_m,
                        x_e: s.x_e,
                        p_e: el.p_e,
                        q_e: el.q_e,
                        i_d: el.i_d,
                        i_q: el.i_q,
                        v_t: el.v_t,
                        e_f: u.e_f,
                        e_f_command: u.e_f_command,
                        p_c: u.p_c,
                        p_c_command: u.p_c_command,
                        gamma: gamma[i],
                        g,
                        limits: LimitFlags {
                            field: u.field_clipped,
                            valve_position: motion[i].at_stop,
                            valve_rate: motion[i].rate_limited,
                            valve_command: u.p_c_clipped,
                        },
                    }
                }
                Generator::Standard(_) => MachineSample {
                    delta: x[span.delta],
                    omega: x[span.omega],
                    e_q_prime: self.plant.source(x, i).e_q,
                    p_m: u.p_m,
                    x_e: f64::NAN,
                    p_e: el.p_e,
                    q_e: el.q_e,
                    i_d: el.i_d,
                    i_q: el.i_q,
                    v_t: el.v_t,
                    e_f: u.e_f,
                    e_f_command: u.e_f_command,
                    p_c: f64::NAN,
                    p_c_command: f64::NAN,
                    gamma: gamma[i],
                    g,
                    limits: LimitFlags {
                        field: u.field_clipped,
                        valve_position: u.governor_limit,
                        ..LimitFlags::default()
                    },
                },
            };
        }
    }

    /// The name of the field law's state `k` (among all the laws' states) of `machine`.
    fn law_state_quantity(&self, machine: usize, k: usize) -> Quantity {
        let local = k - self.law_states.ranges[machine].start;
        Quantity::LawState(LawStates::name(self.controls, machine, local).unwrap_or("?"))
    }

    /// A library generator's slots at `(t, x)` into its part of `dx`: the [`Vars`] from the
    /// network's quantities, the stabilizer's `V_s`, the field voltage (its exciter's, held,
    /// or a law's after the field limits, the law's own states' derivatives into `dz`), the
    /// torque (its governor's or held), then each slot's derivatives; the slots the run does
    /// not use stay frozen.
    fn standard_into(
        &self,
        i: usize,
        g: &Standard,
        t: f64,
        x: &[f64],
        el: &[Electrical],
        (dx, dz): (&mut [f64], &mut [f64]),
    ) -> Inputs {
        let span = self.plant.span(i);
        let (xs, dxs) = (&x[span.range()], &mut dx[span.range()]);
        let o = g.offsets();
        let op = &self.op.machines[i];
        let mut v = slot_vars(self.plant, i, t, x, &el[i], op, self.d[i]);
        let (x_m, x_e, x_s, x_g) = (
            &xs[..o.exciter],
            &xs[o.exciter..o.stabilizer],
            &xs[o.stabilizer..o.governor],
            &xs[o.governor..o.end],
        );
        v.i_fd = g.machine().field_current(x_m, &v);
        let control = &self.controls[i];
        // P_m first: a stabilizer on accelerating power (IEEEST MODE 4) reads it, and a field
        // law's power reference follows it.
        let own_turbine = matches!(control.turbine, TurbineInput::Standard);
        let (p_m, governor_limit) = library_torque(g, own_turbine, x_g, &v, op.p_m0);
        v.p_m = p_m;
        let own_field = matches!(control.field, FieldInput::Standard);
        let (e_fd, e_f_command, field_clipped) = match (g.exciter(), own_field) {
            (Some(ex), true) => {
                v.v_s = g.stabilizer().map_or(0.0, |p| p.output(x_s, &v));
                let e_fd = ex.output(x_e, &v);
                (e_fd, e_fd, ex.at_limit(x_e, &v))
            }
            _ => {
                let z = self.law_states.all(x);
                let m = LocalMeasurement {
                    p_m,
                    ..self.plant.measurement(t, x, el, i)
                };
                let command = self.field_command(i, &m, z, dz);
                let (e_fd, clipped) = match control.field {
                    FieldInput::Law { .. } => self.plant.machines()[i].field_limits.apply(command),
                    _ => (command, false),
                };
                (e_fd, command, clipped)
            }
        };
        if !e_fd.is_finite() {
            self.flag(t, i, Quantity::FieldCommand);
        }
        v.e_fd = e_fd;
        let (dx_m, rest) = dxs.split_at_mut(o.exciter);
        let (dx_e, rest) = rest.split_at_mut(o.stabilizer - o.exciter);
        let (dx_s, dx_g) = rest.split_at_mut(o.governor - o.stabilizer);
        g.machine().derivatives(x_m, &v, dx_m);
        match (g.exciter(), own_field) {
            (Some(ex), true) => {
                ex.derivatives(x_e, &v, dx_e);
                match g.stabilizer() {
                    Some(p) => p.derivatives(x_s, &v, dx_s),
                    None => dx_s.fill(0.0),
                }
            }
            _ => {
                dx_e.fill(0.0);
                dx_s.fill(0.0);
            }
        }
        match (g.governor(), own_turbine) {
            (Some(gov), true) => gov.derivatives(x_g, &v, dx_g),
            _ => dx_g.fill(0.0),
        }
        Inputs {
            e_f_command,
            e_f: e_fd,
            field_clipped,
            p_c_command: f64::NAN,
            p_c: f64::NAN,
            p_c_clipped: false,
            p_m,
            governor_limit,
        }
    }

    /// True when a governed valve lies beyond a stop (or is not a number) in `x`.
    fn valve_beyond_stop(&self, x: &[f64]) -> bool {
        self.plant.machines().iter().enumerate().any(|(i, m)| {
            let k = self.plant.span(i).start + StateVar::Xe as usize;
            let lim = &m.valve_limits;
            matches!(self.controls[i].turbine, TurbineInput::Governor { .. })
                && x[k].clamp(lim.x_e_min, lim.x_e_max) != x[k]
        })
    }

    /// Puts every governed valve that lies beyond a stop back on it; true if any moved.
    /// The step that reaches a stop ends a little past it (the valve speed jumps to zero
    /// there); without this projection the excess would stay in the state as windup.
    pub fn project_valves(&self, x: &mut [f64]) -> bool {
        let mut moved = false;
        for (i, m) in self.plant.machines().iter().enumerate() {
            if !matches!(self.controls[i].turbine, TurbineInput::Governor { .. }) {
                continue;
            }
            let k = self.plant.span(i).start + StateVar::Xe as usize;
            let lim = &m.valve_limits;
            let clamped = x[k].clamp(lim.x_e_min, lim.x_e_max);
            if clamped != x[k] {
                x[k] = clamped;
                moved = true;
            }
        }
        moved
    }

    fn flag(&self, t: f64, machine: usize, q: Quantity) {
        if self.nonfinite.get().is_none() {
            self.nonfinite.set(Some((t, machine, q)));
        }
    }

    /// A point of the trajectory (a segment start, an accepted step, the final state): into
    /// the metrics' summary always, into the trace when `to_trace`. The point is evaluated
    /// again only for a trace row or when the last evaluation was elsewhere.
    pub fn point(&mut self, t: f64, x: &[f64], to_trace: bool) {
        let to_trace = to_trace && self.trace.is_some();
        if !to_trace && self.summary.is_none() {
            return;
        }
        let mut ws = self.ws.borrow_mut();
        if to_trace || ws.last_t != t {
            let mut dx = std::mem::take(&mut ws.row_dx);
            self.evaluate(&mut ws, t, x, &mut dx, to_trace);
            ws.row_dx = dx;
        }
        let coi = self
            .sync
            .coi_weights
            .is_some()
            .then(|| self.plant.centre_of_inertia(x));
        if let (true, Some(trace)) = (to_trace, self.trace.as_deref_mut()) {
            trace.push(t, &ws.samples);
            if let (Some(c), Some((delta, omega))) = (trace.coi.as_mut(), coi) {
                c.delta_deg.push(delta.to_degrees());
                c.omega.push(omega);
            }
            for (column, &z) in trace.law_states.iter_mut().zip(self.law_states.all(x)) {
                column.values.push(z);
            }
            trace.bound();
        }
        if let Some(summary) = self.summary.as_deref_mut() {
            let coi_deg = coi.map(|(delta, _)| delta.to_degrees());
            let points = (0..self.plant.n_machines()).map(|i| {
                let delta_deg = self.plant.delta(x, i).to_degrees();
                MachinePoint {
                    delta_deg: match coi_deg {
                        Some(c) => delta_deg - c,
                        None => delta_deg,
                    },
                    omega: self.plant.omega(x, i),
                    p_e: ws.el[i].p_e,
                    v_t: ws.el[i].v_t,
                    limits: ws.flags[i],
                }
            });
            summary.observe(t, points);
        }
    }
}

impl<D: Dim> System<f64, OVector<f64, D>> for &mut Segment<'_>
where
    DefaultAllocator: Allocator<D>,
{
    fn system(&self, t: f64, y: &OVector<f64, D>, dy: &mut OVector<f64, D>) {
        self.evaluations.set(self.evaluations.get() + 1);
        self.evaluate(
            &mut self.ws.borrow_mut(),
            t,
            y.as_slice(),
            dy.as_mut_slice(),
            false,
        );
    }

    /// Called at every accepted step: stop at a valve overshoot (to project) or on loss of
    /// synchronism; record otherwise.
    fn solout(&mut self, t: f64, y: &OVector<f64, D>, _dy: &OVector<f64, D>) -> bool {
        if self.valve_beyond_stop(y.as_slice()) {
            self.valve_overshoot = true;
            return true;
        }
        let lost = self.sync.check(t, y.as_slice());
        // The step that loses synchronism ends the run: its row is the trace's last, due or not.
        let due = self.trace.as_deref().is_some_and(|tr| {
            lost || tr
                .t
                .last()
                .is_none_or(|&last| t - last >= self.record_interval.max(tr.min_spacing))
        });
        self.point(t, y.as_slice(), due);
        lost
    }
}
