//! The generated controllers in the plant: designs from the design files, wired to the plant adapters.
//!
//! A design ([`pgdsl::Designed`], e.g. from [`crate::design_file::PAPER_EXCITATION`]) holds one
//! generated controller per subsystem; this module turns it into one [`MachineControl`] per
//! machine of a [`Plant`]:
//!
//! - excitation: the generated `Excitation::control`, the law `v_f` of (49) in
//!   `x = [δ − δ0, ω, P_e − P_m0]`, through the inverse transform (62) of
//!   [`ExcitationAdapter`] (`E_f = k_c u_f`, clipped by the plant to its field limits); the
//!   turbine is held (constant `P_m`), as in Section 5.1;
//! - steam valve: the generated `SteamValve::control`, the law `u` of (84) in
//!   `x = [δ − δ0, ω, P_m − P_m0, X_e − X_e0]`, through [`ValveAdapter`]
//!   (`P_c = P_c0 + u`, then the plant's valve limits); the field voltage is held at `E_f0`,
//!   as in Section 5.2.
//!
//! **Decentralized by construction.** Machine `i`'s controller is subsystem `i` of the design
//! and sees nothing but [`LocalMeasurement`](crate::plant::LocalMeasurement) of machine `i`
//! (the only argument of [`FieldController`](crate::plant::FieldController) and
//! [`ValveController`](crate::plant::ValveController)) and its own operating point. The
//! design itself couples the subsystems only through design-time constants (Σρ, the φ_i of the
//! domination step), never through measurements.
//!
//! **Design and plant must describe the same machines.** The generated law embeds the model
//! parameters it was designed for (`H, D, ω0, T'd0` or `H, D, ω0, T_m, K_m, T_e, R, K_e`).
//! [`ParameterCheck::Exact`] rejects a plant whose machine data differ (a design file for
//! another system, machines in another order); [`ParameterCheck::ModelError`] accepts them on
//! purpose, for robustness studies where the plant deviates from the design model.

use pgdsl::Designed;
use thiserror::Error;

use crate::design_file::{DesignFileError, PAPER_EXCITATION, PAPER_STEAM_VALVE};
use crate::models::{Excitation, ExcitationParams, SteamValve, SteamValveParams};
use crate::plant::{
    Evaluation, ExcitationAdapter, MachineControl, MachineData, MachineOperatingPoint, OperatingPoint, Plant,
    ValveAdapter,
};

/// Why a design cannot be put on a plant.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControllerError {
    #[error("the design has {designs} subsystem(s), the plant {machines} machine(s)")]
    DesignCount { designs: usize, machines: usize },
    #[error("the operating point has {got} machine(s), the plant {machines}")]
    OperatingPointCount { got: usize, machines: usize },
    #[error(
        "machine #{machine} (`{name}`): the design's `{parameter}` = {design} differs from the plant's {plant} (a design for other machines? use ParameterCheck::ModelError for a deliberate model error)"
    )]
    ParameterMismatch {
        /// 0-based machine index.
        machine: usize,
        name: String,
        parameter: &'static str,
        design: f64,
        plant: f64,
    },
    #[error("the sampling period must be positive and finite, got {period} s")]
    InvalidPeriod { period: f64 },
}

/// How strictly the design's model parameters must match the plant's machine data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ParameterCheck {
    /// Equal to a relative 1e-9 (the design was made for these machines).
    #[default]
    Exact,
    /// Any values: the plant deviates from the design model on purpose.
    ModelError,
}

/// Relative tolerance of [`ParameterCheck::Exact`].
const PARAMETER_RTOL: f64 = 1e-9;

/// The paper's excitation design (Section 5.1) from `data/design/paper_excitation.toml`.
pub fn paper_excitation_design() -> Result<Designed<Excitation>, DesignFileError> {
    PAPER_EXCITATION.load()?.interconnect::<Excitation>()
}

/// The paper's steam-valve design (Section 5.2) from `data/design/paper_steam_valve.toml`.
pub fn paper_steam_valve_design() -> Result<Designed<SteamValve>, DesignFileError> {
    PAPER_STEAM_VALVE.load()?.interconnect::<SteamValve>()
}

/// One `MachineControl` per machine: the derived excitation law (49) of subsystem `i` on
/// machine `i` through (62), evaluated as `evaluation`; `P_m` held constant.
pub fn excitation_controls(
    design: &Designed<Excitation>,
    plant: &Plant,
    op: &OperatingPoint,
    evaluation: Evaluation,
    check: ParameterCheck,
) -> Result<Vec<MachineControl>, ControllerError> {
    per_machine(design, plant, op, evaluation, check, |controller, machine, m0| {
        let columns = excitation_columns(&controller.params, machine, plant.omega0());
        let law = controller.clone();
        let adapter = ExcitationAdapter::new(Box::new(move |x: &[f64; 3]| law.control(x)), machine, m0);
        (columns, MachineControl::excitation(Box::new(adapter), evaluation))
    })
}

/// One `MachineControl` per machine: the derived steam-valve law (84) of subsystem `i` on
/// machine `i`, `P_c = P_c0 + u`, evaluated as `evaluation`; `E_f` held at `E_f0`. The valve
/// limits are the plant's ([`MachineData::valve_limits`]).
pub fn steam_valve_controls(
    design: &Designed<SteamValve>,
    plant: &Plant,
    op: &OperatingPoint,
    evaluation: Evaluation,
    check: ParameterCheck,
) -> Result<Vec<MachineControl>, ControllerError> {
    per_machine(design, plant, op, evaluation, check, |controller, machine, m0| {
        let columns = steam_valve_columns(&controller.params, machine, plant.omega0());
        let law = controller.clone();
        let adapter = ValveAdapter::new(Box::new(move |x: &[f64; 4]| law.control(x)), m0);
        (
            columns,
            MachineControl::steam_valve(Box::new(adapter), evaluation),
        )
    })
}

/// Subsystem `i` of `design` on machine `i`: `build` returns the parameters to compare with the
/// plant's (under [`ParameterCheck::Exact`]) and the machine's control.
fn per_machine<M>(
    design: &Designed<M>,
    plant: &Plant,
    op: &OperatingPoint,
    evaluation: Evaluation,
    check: ParameterCheck,
    build: impl Fn(&M, &MachineData, &MachineOperatingPoint) -> (Vec<Column>, MachineControl),
) -> Result<Vec<MachineControl>, ControllerError> {
    check_counts(design.controllers.len(), plant, op, evaluation)?;
    plant
        .machines()
        .iter()
        .zip(&op.machines)
        .zip(&design.controllers)
        .enumerate()
        .map(|(i, ((machine, m0), controller))| {
            let (columns, control) = build(controller, machine, m0);
            if check == ParameterCheck::Exact {
                check_parameters(i, machine, columns)?;
            }
            Ok(control)
        })
        .collect()
}

/// How the steam-valve law is evaluated in the main runs: a digital governor sampled at
/// 1 kHz behind a zero-order hold (the rate of the valve-positioning loop of a digital
/// electro-hydraulic governor). With a physical valve the law is a relay (its linear region
/// is nanoradians wide), and the sampling rate sets only its chattering: 50 Hz – 1 kHz give
/// the same verdicts after a fault. 1 kHz is the rate of the study at which the chattering
/// around the undisturbed operating point stays small enough (1e-4°) not to excite the
/// relay limit cycle from round-off alone; at 200 Hz it does. `docs/cases.md`, "The
/// steam-valve finding", has the study. The physical valve itself is plant data: `[limits]`
/// of the case files `data/cases/case4.toml`, `case5.toml`.
pub const STEAM_VALVE_EVALUATION: Evaluation = Evaluation::Sampled { period: 1e-3 };

/// How the excitation law is evaluated in the main runs: continuously (an analog AVR; the
/// law is linear with gains of order 1e2–1e3 and its fastest closed-loop mode is far slower
/// than the solver's steps).
pub const EXCITATION_EVALUATION: Evaluation = Evaluation::Continuous;

fn check_counts(
    designs: usize,
    plant: &Plant,
    op: &OperatingPoint,
    evaluation: Evaluation,
) -> Result<(), ControllerError> {
    let machines = plant.n_machines();
    if designs != machines {
        return Err(ControllerError::DesignCount { designs, machines });
    }
    if op.machines.len() != machines {
        return Err(ControllerError::OperatingPointCount {
            got: op.machines.len(),
            machines,
        });
    }
    if let Evaluation::Sampled { period } = evaluation
        && !(period.is_finite() && period > 0.0)
    {
        return Err(ControllerError::InvalidPeriod { period });
    }
    Ok(())
}

/// `(name, design value, plant value)` of a parameter the generated law embeds.
type Column = (&'static str, f64, f64);

/// The parameters the excitation law embeds, design against plant.
fn excitation_columns(p: &ExcitationParams, m: &MachineData, omega0: f64) -> Vec<Column> {
    vec![
        ("h", p.h, m.h),
        ("d", p.damping, m.d),
        ("omega0", p.omega0, omega0),
        ("t_d0", p.t_d0, m.t_d0),
    ]
}

/// The parameters the steam-valve law embeds, design against plant.
fn steam_valve_columns(p: &SteamValveParams, m: &MachineData, omega0: f64) -> Vec<Column> {
    vec![
        ("h", p.h, m.h),
        ("d", p.damping, m.d),
        ("omega0", p.omega0, omega0),
        ("t_m", p.t_m, m.t_m),
        ("k_m", p.k_m, m.k_m),
        ("t_e", p.t_e, m.t_e),
        ("r", p.r, m.r),
        ("k_e", p.k_e, m.k_e),
    ]
}

fn check_parameters(i: usize, machine: &MachineData, columns: Vec<Column>) -> Result<(), ControllerError> {
    for (parameter, design, plant) in columns {
        if (design - plant).abs() > PARAMETER_RTOL * design.abs().max(plant.abs()) {
            return Err(ControllerError::ParameterMismatch {
                machine: i,
                name: machine.name.clone(),
                parameter,
                design,
                plant,
            });
        }
    }
    Ok(())
}
