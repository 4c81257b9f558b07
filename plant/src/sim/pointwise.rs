//! The closed-loop right-hand side at a single point, outside a simulation.

use std::cell::{Cell, RefCell};

use super::RunControls;
use super::schedule::SampleKind;
use super::segment::{Held, LawStates, Segment, SyncMonitor, Workspace};
use crate::control::{Evaluation, MachineControl};
use crate::error::Quantity;
use crate::error::SimError;
use crate::init::OperatingPoint;
use crate::model::Plant;
use crate::network::ReducedNetwork;
use crate::trace::MachineSample;

/// The closed-loop right-hand side at one point `(t, x)` on the network `net`, outside a
/// simulation: writes `dx` and returns everything a trace row holds (applied inputs, `γ_i`,
/// `g_i`, limit activity). Sampled controllers are evaluated as if a sample were taken at
/// `(t, x)`, and a field law's own states at their initial values there. `d` is the
/// disturbance in force (one entry per machine).
#[allow(clippy::too_many_arguments)]
pub fn closed_loop_derivative(
    plant: &Plant,
    net: &ReducedNetwork,
    op: &OperatingPoint,
    controls: &[MachineControl],
    d: &[f64],
    t: f64,
    x: &[f64],
    dx: &mut [f64],
) -> Result<Vec<MachineSample>, SimError> {
    if dx.len() != plant.n_states() {
        return Err(SimError::StateLength {
            expected: plant.n_states(),
            got: dx.len(),
        });
    }
    check_disturbance(plant, d)?;
    // A law's own states at their initial values at (t, x).
    let xz = closed_loop_state(plant, net, op, controls, t, x)?;
    let mut dxz = vec![0.0; xz.len()];
    let law_states = LawStates::of(plant, controls);
    let samples = evaluate_at(plant, net, op, controls, &law_states, d, t, &xz, &mut dxz)?;
    dx.copy_from_slice(&dxz[..x.len()]);
    Ok(samples)
}

/// The whole closed loop's state at `(t, x)`: the plant's states `x` followed by the field
/// laws' own states (the voltage loop's `ζ`, `docs/theory.md` §8) at their initial values
/// there, machine after machine, as a simulation integrates them.
pub fn closed_loop_state(
    plant: &Plant,
    net: &ReducedNetwork,
    op: &OperatingPoint,
    controls: &[MachineControl],
    t: f64,
    x: &[f64],
) -> Result<Vec<f64>, SimError> {
    check_point(plant, op, controls, t)?;
    if x.len() != plant.n_states() {
        return Err(SimError::StateLength {
            expected: plant.n_states(),
            got: x.len(),
        });
    }
    super::finite_inputs(plant, x, op)?;
    let law_states = LawStates::of(plant, controls);
    let mut xz = x.to_vec();
    xz.resize(x.len() + law_states.len(), 0.0);
    RunControls {
        plant,
        op,
        controls,
        law_states: &law_states,
    }
    .initialize_law_states(net, t, &mut xz)?;
    Ok(xz)
}

/// Each entry of [`closed_loop_state`]'s vector: its machine and its name in its model
/// (`delta`, `psi_kd`, `exciter.vr`; a field law's own state as its trace column names it,
/// `zeta` or `state<k>`). `None` for an index the plant cannot name.
pub fn closed_loop_state_names(plant: &Plant, controls: &[MachineControl]) -> Vec<Option<(usize, String)>> {
    let plant_states = (0..plant.n_states()).map(|k| {
        plant.state_quantity(k).map(|(i, q)| {
            let name = match q {
                Quantity::State(s) | Quantity::LawState(s) => s.to_string(),
                Quantity::SlotState(s) => s.to_string(),
                Quantity::FieldCommand => "field command".into(),
                Quantity::ValveCommand => "valve command".into(),
            };
            (i, name)
        })
    });
    let laws = (LawStates::of(plant, controls).trace_columns(controls).into_iter())
        .map(|c| Some((c.machine, c.name)));
    plant_states.chain(laws).collect()
}

/// The right-hand side of the whole closed loop, the field laws' own states included, at
/// `(t, xz)` (laid out as [`closed_loop_state`] gives it): writes `dxz`, as a simulation's
/// continuous evaluation does. Sampled controllers are evaluated as if a sample were taken
/// at `(t, xz)`: this is their continuous law.
#[allow(clippy::too_many_arguments)]
pub fn closed_loop_rhs(
    plant: &Plant,
    net: &ReducedNetwork,
    op: &OperatingPoint,
    controls: &[MachineControl],
    d: &[f64],
    t: f64,
    xz: &[f64],
    dxz: &mut [f64],
) -> Result<(), SimError> {
    let law_states = check_rhs_call(plant, op, controls, d, t, xz, dxz)?;
    evaluate_at(plant, net, op, controls, &law_states, d, t, xz, dxz).map(|_| ())
}

/// The inputs that sampled laws hold between samples, machine after machine (a machine's field
/// before its valve): the order of [`sampled_commands`] and of the `commands` of
/// [`closed_loop_rhs_held`]. A continuous law, a library control or a held input is not among
/// them.
pub fn sampled_inputs(controls: &[MachineControl]) -> Vec<(usize, SampleKind)> {
    let sampled = |e: Option<Evaluation>| matches!(e, Some(Evaluation::Sampled { .. }));
    let mut inputs = Vec::new();
    for (i, c) in controls.iter().enumerate() {
        let (field, valve) = c.evaluations();
        for (evaluation, kind) in [(field, SampleKind::Field), (valve, SampleKind::Valve)] {
            if sampled(evaluation) {
                inputs.push((i, kind));
            }
        }
    }
    inputs
}

/// The commands every sampled law would hold after a sample at `(t, xz)` (laid out as
/// [`closed_loop_state`] gives it), in [`sampled_inputs`]' order: the field command `E_f` or
/// the valve command `P_c`, before limits.
pub fn sampled_commands(
    plant: &Plant,
    net: &ReducedNetwork,
    op: &OperatingPoint,
    controls: &[MachineControl],
    t: f64,
    xz: &[f64],
) -> Result<Vec<f64>, SimError> {
    check_point(plant, op, controls, t)?;
    let law_states = LawStates::of(plant, controls);
    check_closed_loop_state(plant, op, &law_states, xz)?;
    let inputs = sampled_inputs(controls);
    let mut held = Held::prefault(op);
    RunControls {
        plant,
        op,
        controls,
        law_states: &law_states,
    }
    .sample(net, &inputs, t, xz, &mut held)?;
    Ok((inputs.iter())
        .map(|&(i, kind)| *held[i].command_mut(kind))
        .collect())
}

/// The right-hand side of the whole closed loop at `(t, xz)` between two samples: each sampled
/// law's input held at its entry of `commands` ([`sampled_inputs`]' order), everything else
/// (continuous laws, the laws' own states, library controls) evaluated at `(t, xz)`. With the
/// commands of [`sampled_commands`] at the same point it equals [`closed_loop_rhs`].
#[allow(clippy::too_many_arguments)]
pub fn closed_loop_rhs_held(
    plant: &Plant,
    net: &ReducedNetwork,
    op: &OperatingPoint,
    controls: &[MachineControl],
    d: &[f64],
    t: f64,
    xz: &[f64],
    commands: &[f64],
    dxz: &mut [f64],
) -> Result<(), SimError> {
    let law_states = check_rhs_call(plant, op, controls, d, t, xz, dxz)?;
    let inputs = sampled_inputs(controls);
    if commands.len() != inputs.len() {
        return Err(SimError::InvalidScenario {
            problem: format!(
                "need {} held commands (one per sampled input), got {}",
                inputs.len(),
                commands.len()
            ),
        });
    }
    let mut held = Held::prefault(op);
    for (&(i, kind), &v) in inputs.iter().zip(commands) {
        if !v.is_finite() {
            let what = match kind {
                SampleKind::Field => "field",
                SampleKind::Valve => "valve",
            };
            return Err(SimError::NonFiniteInput {
                what: format!("the held {what} command of machine #{i}"),
                value: v,
            });
        }
        *held[i].command_mut(kind) = v;
    }
    evaluate_held(plant, net, op, controls, &law_states, &held, d, t, xz, dxz).map(|_| ())
}

/// The checks of a right-hand side's arguments: the point, the disturbance, the state and its
/// derivative's length; the laws' states' layout.
fn check_rhs_call(
    plant: &Plant,
    op: &OperatingPoint,
    controls: &[MachineControl],
    d: &[f64],
    t: f64,
    xz: &[f64],
    dxz: &[f64],
) -> Result<LawStates, SimError> {
    check_point(plant, op, controls, t)?;
    check_disturbance(plant, d)?;
    let law_states = LawStates::of(plant, controls);
    check_closed_loop_state(plant, op, &law_states, xz)?;
    if dxz.len() != xz.len() {
        return Err(SimError::StateLength {
            expected: xz.len(),
            got: dxz.len(),
        });
    }
    Ok(law_states)
}

/// A closed-loop state of the right length whose entries are all finite.
fn check_closed_loop_state(
    plant: &Plant,
    op: &OperatingPoint,
    law_states: &LawStates,
    xz: &[f64],
) -> Result<(), SimError> {
    let n = plant.n_states() + law_states.len();
    if xz.len() != n {
        return Err(SimError::StateLength {
            expected: n,
            got: xz.len(),
        });
    }
    super::finite_inputs(plant, &xz[..plant.n_states()], op)?;
    if let Some((k, &v)) = law_states
        .all(xz)
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite())
    {
        return Err(SimError::NonFiniteInput {
            what: format!("the field laws' state #{k}"),
            value: v,
        });
    }
    Ok(())
}

/// The counts of a point's controls and operating point ([`super::check_counts`]), and its
/// time.
fn check_point(
    plant: &Plant,
    op: &OperatingPoint,
    controls: &[MachineControl],
    t: f64,
) -> Result<(), SimError> {
    super::check_counts(plant, op, controls)?;
    if !t.is_finite() {
        return Err(SimError::NonFiniteInput {
            what: "time t".into(),
            value: t,
        });
    }
    Ok(())
}

/// One finite disturbance value per machine.
fn check_disturbance(plant: &Plant, d: &[f64]) -> Result<(), SimError> {
    let n = plant.n_machines();
    if d.len() != n {
        return Err(SimError::InvalidScenario {
            problem: format!("need {n} disturbance values, got {}", d.len()),
        });
    }
    if let Some((i, &v)) = d.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SimError::NonFiniteInput {
            what: format!("disturbance of machine #{i}"),
            value: v,
        });
    }
    Ok(())
}

/// One evaluation of the closed loop at `(t, xz)`, every sampled law sampled there.
#[allow(clippy::too_many_arguments)]
fn evaluate_at(
    plant: &Plant,
    net: &ReducedNetwork,
    op: &OperatingPoint,
    controls: &[MachineControl],
    law_states: &LawStates,
    d: &[f64],
    t: f64,
    xz: &[f64],
    dxz: &mut [f64],
) -> Result<Vec<MachineSample>, SimError> {
    let n = plant.n_machines();
    let mut held = Held::prefault(op);
    let all: Vec<(usize, SampleKind)> = (0..n)
        .flat_map(|i| [(i, SampleKind::Field), (i, SampleKind::Valve)])
        .collect();
    let run_controls = RunControls {
        plant,
        op,
        controls,
        law_states,
    };
    run_controls.sample(net, &all, t, xz, &mut held)?;
    evaluate_held(plant, net, op, controls, law_states, &held, d, t, xz, dxz)
}

/// One evaluation of the closed loop at `(t, xz)`, every sampled law's input at its `held`
/// command.
#[allow(clippy::too_many_arguments)]
fn evaluate_held(
    plant: &Plant,
    net: &ReducedNetwork,
    op: &OperatingPoint,
    controls: &[MachineControl],
    law_states: &LawStates,
    held: &[Held],
    d: &[f64],
    t: f64,
    xz: &[f64],
    dxz: &mut [f64],
) -> Result<Vec<MachineSample>, SimError> {
    let mut sync = SyncMonitor {
        threshold: f64::INFINITY,
        delta0: Vec::new(),
        coi_weights: None,
        delta_index: Vec::new(),
        prev_t: t,
        prev_dev: Vec::new(),
        lost: None,
    };
    let seg = Segment {
        plant,
        net,
        controls,
        law_states,
        held,
        op,
        d: d.to_vec(),
        nonfinite: Cell::new(None),
        evaluations: Cell::new(0),
        sync: &mut sync,
        trace: None,
        summary: None,
        record_interval: 0.0,
        valve_overshoot: false,
        ws: RefCell::new(Workspace::new(plant, net, law_states)),
    };
    let mut ws = seg.ws.borrow_mut();
    seg.evaluate(&mut ws, t, xz, dxz, true);
    if let Some((t, machine, quantity)) = seg.nonfinite.get() {
        return Err(SimError::NonFinite { t, machine, quantity });
    }
    Ok(ws.samples.clone())
}
