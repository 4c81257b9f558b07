//! One segment of the integration: the plant with a fixed topology, fixed disturbance and
//! fixed held (sampled) inputs, as an `ode_solvers::System`.

use std::cell::Cell;

use ode_solvers::{DVector, System};

use crate::plant::control::{FieldInput, MachineControl, TurbineInput};
use crate::plant::dynamics::{MachineDrive, TurbineDrive};
use crate::plant::error::Quantity;
use crate::plant::init::OperatingPoint;
use crate::plant::interconnection::excitation_interconnection;
use crate::plant::model::Plant;
use crate::plant::network::ReducedNetwork;
use crate::plant::state::{MachineState, STATES_PER_MACHINE, StateVar};
use crate::plant::trace::{LimitFlags, MachineSample, Trace};

/// Commands held by zero-order holds between samples (before limits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Held {
    pub e_f_command: f64,
    pub p_c_command: f64,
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
            .map(|h| coi_angle(h, x))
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
        let delta = MachineState::read(x, i).delta;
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
            .map(|h| coi_angle(h, x))
            .unwrap_or(0.0);
        (0..self.delta0.len())
            .map(|i| self.deviation(x, i, self.delta0[i], coi))
            .collect()
    }
}

/// `δ_COI = Σ H_i δ_i / Σ H_i` of the state `x`.
fn coi_angle(h: &[f64], x: &[f64]) -> f64 {
    inertia_weighted_mean(h, (0..h.len()).map(|i| MachineState::read(x, i).delta))
}

/// `Σ H_i v_i / Σ H_i`.
pub(crate) fn inertia_weighted_mean(h: &[f64], v: impl Iterator<Item = f64>) -> f64 {
    h.iter().zip(v).map(|(h, v)| h * v).sum::<f64>() / h.iter().sum::<f64>()
}

/// A non-finite value met during an evaluation.
pub(crate) type NonFiniteRecord = (f64, usize, Quantity);

/// Everything the right-hand side depends on in one segment.
pub(crate) struct Segment<'a> {
    pub plant: &'a Plant,
    pub net: &'a ReducedNetwork,
    pub controls: &'a [MachineControl],
    pub held: &'a [Held],
    pub op: &'a OperatingPoint,
    pub d: Vec<f64>,
    pub nonfinite: Cell<Option<NonFiniteRecord>>,
    pub sync: &'a mut SyncMonitor,
    pub trace: Option<&'a mut Trace>,
    /// Smallest spacing of the rows recorded at accepted steps (`SimOptions::record_interval`).
    pub record_interval: f64,
    /// Set by `solout` when a governed valve stepped past a stop: the segment stops there
    /// so the caller can put the valve back on its stop (the non-windup integrator) and
    /// restart.
    pub valve_overshoot: bool,
}

/// The full evaluation at one point: derivative and everything a trace row needs.
pub(crate) struct Evaluated {
    pub samples: Vec<MachineSample>,
}

impl Segment<'_> {
    /// Field command of machine `i` before limits.
    fn field_command(&self, i: usize, m: &crate::plant::measurement::LocalMeasurement) -> f64 {
        match &self.controls[i].field {
            FieldInput::Constant => self.op.machines[i].e_f0,
            FieldInput::Law {
                controller,
                evaluation: crate::plant::control::Evaluation::Continuous,
            } => controller.field_voltage(m),
            FieldInput::Law { .. } => self.held[i].e_f_command,
        }
    }

    /// Valve command of machine `i` before limits, `None` for constant `P_m`.
    fn valve_command(&self, i: usize, m: &crate::plant::measurement::LocalMeasurement) -> Option<f64> {
        match &self.controls[i].turbine {
            TurbineInput::ConstantPm => None,
            TurbineInput::Governor {
                controller,
                evaluation: crate::plant::control::Evaluation::Continuous,
            } => Some(controller.valve_command(m)),
            TurbineInput::Governor { .. } => Some(self.held[i].p_c_command),
        }
    }

    /// Writes `dx` at `(t, x)`. With `full`, also returns the trace row (γ included).
    pub fn evaluate(&self, t: f64, x: &[f64], dx: &mut [f64], full: bool) -> Option<Evaluated> {
        let n = self.plant.n_machines();
        let el = self.plant.electrical(self.net, x);
        let mut drives = Vec::with_capacity(n);
        let mut cmds = Vec::with_capacity(n);
        for (i, machine) in self.plant.machines().iter().enumerate() {
            let meas = self.plant.measurement(t, x, &el, i);
            let e_f_cmd = self.field_command(i, &meas);
            let (e_f, field_clipped) = machine.field_limits.apply(e_f_cmd);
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
            drives.push(MachineDrive {
                e_f,
                turbine,
                d: self.d[i],
            });
            cmds.push((
                e_f_cmd,
                e_f,
                field_clipped,
                p_c_cmd.unwrap_or(p_c),
                p_c,
                p_c_clipped,
            ));
        }
        let motion = self.plant.derivatives_with(&el, x, &drives, dx);
        if let Some(k) = dx.iter().position(|v| !v.is_finite()) {
            let var = StateVar::ALL[k % STATES_PER_MACHINE];
            self.flag(t, k / STATES_PER_MACHINE, Quantity::State(var.name()));
        }
        if !full {
            return None;
        }
        let gamma = excitation_interconnection(self.net, x, dx);
        let samples = (0..n)
            .map(|i| {
                let s = MachineState::read(x, i);
                let (e_f_command, e_f, field, p_c_command, p_c, valve_command) = cmds[i];
                MachineSample {
                    delta: s.delta,
                    omega: s.omega,
                    e_q_prime: s.e_q_prime,
                    p_m: s.p_m,
                    x_e: s.x_e,
                    p_e: el[i].p_e,
                    q_e: el[i].q_e,
                    i_d: el[i].i_d,
                    i_q: el[i].i_q,
                    v_t: el[i].v_t,
                    e_f,
                    e_f_command,
                    p_c,
                    p_c_command,
                    gamma: gamma[i],
                    g: el[i].p_e - self.op.machines[i].p_m0,
                    limits: LimitFlags {
                        field,
                        valve_position: motion[i].at_stop,
                        valve_rate: motion[i].rate_limited,
                        valve_command,
                    },
                }
            })
            .collect();
        Some(Evaluated { samples })
    }

    /// Puts every governed valve that lies beyond a stop back on it; true if any moved.
    /// The step that reaches a stop ends a little past it (the valve speed jumps to zero
    /// there); without this projection the excess would stay in the state as windup.
    pub fn project_valves(&self, x: &mut [f64]) -> bool {
        let mut moved = false;
        for (i, m) in self.plant.machines().iter().enumerate() {
            if matches!(self.controls[i].turbine, TurbineInput::ConstantPm) {
                continue;
            }
            let k = i * STATES_PER_MACHINE + StateVar::Xe as usize;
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

    /// Appends a trace row at `(t, x)` if recording.
    pub fn record(&mut self, t: f64, x: &[f64]) {
        if self.trace.is_none() {
            return;
        }
        let mut dx = vec![0.0; x.len()];
        if let Some(ev) = self.evaluate(t, x, &mut dx, true)
            && let Some(trace) = self.trace.as_deref_mut()
        {
            trace.push(t, &ev.samples);
            if let Some(coi) = trace.coi.as_mut() {
                let (delta, omega) = self.plant.centre_of_inertia(x);
                coi.delta_deg.push(delta.to_degrees());
                coi.omega.push(omega);
            }
        }
    }
}

impl System<f64, DVector<f64>> for &mut Segment<'_> {
    fn system(&self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        self.evaluate(t, y.as_slice(), dy.as_mut_slice(), false);
    }

    /// Called at every accepted step: stop at a valve overshoot (to project) or on loss of
    /// synchronism; record otherwise.
    fn solout(&mut self, t: f64, y: &DVector<f64>, _dy: &DVector<f64>) -> bool {
        if self.project_valves(&mut y.as_slice().to_vec()) {
            self.valve_overshoot = true;
            return true;
        }
        let due = self
            .trace
            .as_deref()
            .and_then(|tr| tr.t.last())
            .is_none_or(|&last| t - last >= self.record_interval);
        if due {
            self.record(t, y.as_slice());
        }
        self.sync.check(t, y.as_slice())
    }
}
