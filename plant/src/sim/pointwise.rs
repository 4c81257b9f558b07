//! The closed-loop right-hand side at a single point, outside a simulation.

use std::cell::{Cell, RefCell};

use super::RunControls;
use super::schedule::SampleKind;
use super::segment::{Held, LawStates, Segment, SyncMonitor, Workspace};
use crate::control::MachineControl;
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
    let n = plant.n_machines();
    if controls.len() != n {
        return Err(SimError::ControlCount {
            expected: n,
            got: controls.len(),
        });
    }
    if x.len() != plant.n_states() || dx.len() != plant.n_states() {
        return Err(SimError::StateLength {
            expected: plant.n_states(),
            got: x.len().min(dx.len()),
        });
    }
    if d.len() != n || op.machines.len() != n {
        return Err(SimError::InvalidScenario {
            problem: format!(
                "need {n} disturbance values and operating-point machines, got {} and {}",
                d.len(),
                op.machines.len()
            ),
        });
    }
    super::finite_inputs(plant, x, op)?;
    if let Some((i, &v)) = d.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SimError::NonFiniteInput {
            what: format!("disturbance of machine #{i}"),
            value: v,
        });
    }
    if !t.is_finite() {
        return Err(SimError::NonFiniteInput {
            what: "time t".into(),
            value: t,
        });
    }
    let mut held: Vec<Held> = op
        .machines
        .iter()
        .map(|m| Held {
            e_f_command: m.e_f0,
            p_c_command: m.p_c0,
        })
        .collect();
    let all: Vec<(usize, SampleKind)> = (0..n)
        .flat_map(|i| [(i, SampleKind::Field), (i, SampleKind::Valve)])
        .collect();
    // A law's own states at their initial values at (t, x).
    let law_states = LawStates::of(plant, controls);
    let mut xz = x.to_vec();
    xz.resize(x.len() + law_states.len(), 0.0);
    let run_controls = RunControls {
        plant,
        op,
        controls,
        law_states: &law_states,
    };
    run_controls.initialize_law_states(net, t, &mut xz)?;
    run_controls.sample(net, &all, t, &xz, &mut held)?;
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
        law_states: &law_states,
        held: &held,
        op,
        d: d.to_vec(),
        nonfinite: Cell::new(None),
        evaluations: Cell::new(0),
        sync: &mut sync,
        trace: None,
        summary: None,
        record_interval: 0.0,
        valve_overshoot: false,
        ws: RefCell::new(Workspace::new(plant, net, &law_states)),
    };
    let mut ws = seg.ws.borrow_mut();
    let mut dxz = vec![0.0; xz.len()];
    seg.evaluate(&mut ws, t, &xz, &mut dxz, true);
    dx.copy_from_slice(&dxz[..x.len()]);
    if let Some((t, machine, quantity)) = seg.nonfinite.get() {
        return Err(SimError::NonFinite { t, machine, quantity });
    }
    Ok(ws.samples.clone())
}
