//! The controllers in the plant: the generated laws of a design, the printed law of a design
//! file, the droop governor and the open loop, one [`MachineControl`] per machine of a
//! [`Plant`].
//!
//! A design ([`DesignedLoop`], e.g. [`paper_design`]) holds one generated controller per
//! subsystem; [`derived_controls`] wires them to the plant adapters:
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
//! (the only argument of [`FieldController`] and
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

use crate::design_file::{
    ControlLoop, DerivedLaw, DesignFile, DesignFileError, DesignedLoop, LoopModel, PAPER_EXCITATION,
    PAPER_STEAM_VALVE, Table1,
};
use crate::models::{Excitation, SteamValve, SteamValveAccel};
use crate::number::Num;
use crate::plant::generator::Generator;
use crate::plant::{
    AcceleratingValveAdapter, ConstantCommand, Evaluation, ExcitationAdapter, FieldController, FieldInput,
    FrequencyFollowing, MachineControl, MachineData, MachineOperatingPoint, OffsetField, OperatingPoint,
    Plant, TurbineInput, ValveAdapter, VoltageTrim, linear_excitation_law,
};

/// Why a design cannot be put on a plant.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControllerError {
    #[error(
        "the design's machine `{name}` is not a machine of the plant (its machines: {known}); designs are placed by name"
    )]
    UnknownMachine { name: String, known: String },
    #[error("the design has machine `{name}` twice")]
    DuplicateMachine { name: String },
    #[error("the design prints gains for {designs} machine(s), the plant has {machines}")]
    DesignCount { designs: usize, machines: usize },
    #[error("the operating point has {got} machine(s), the plant {machines}")]
    OperatingPointCount { got: usize, machines: usize },
    #[error("{got} machine control(s) for the plant's {machines} machines")]
    ControlCount { got: usize, machines: usize },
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
    #[error("the sampling period must be positive and finite, got {} s", Num(*period))]
    InvalidPeriod { period: f64 },
    #[error("the design file prints no linear gains (`[machines.printed] gains`) for every machine")]
    NoPrintedGains,
    #[error("the printed gains of machine #{machine} have {got} entries, the excitation law needs 3")]
    PrintedGainCount { machine: usize, got: usize },
    #[error(
        "machine `{name}` is a library generator ({model}): the steam-valve law drives the paper's turbine (4)–(5), which it does not have"
    )]
    SteamValveOnLibrary { name: String, model: String },
    #[error(
        "machine `{name}`: a steam_valve_accel design needs the valve stage's time constant (valve_lag) of every machine"
    )]
    MissingValveLag { name: String },
    #[error("the prefault network: {0}")]
    Network(String),
    #[error(
        "machine #{machine} (`{name}`): its terminal voltage does not fall as its angle rises at constant power (−∂V_t/∂δ = {} p.u./rad), so the voltage loop cannot act through its angle reference",
        Num(*sensitivity)
    )]
    VoltageLoopSensitivity {
        machine: usize,
        name: String,
        sensitivity: f64,
    },
    /// A number of the voltage loop or of the frequency reference outside its range.
    #[error("{what} must be {range}, got {}", Num(*value))]
    LoopSetting {
        what: &'static str,
        range: &'static str,
        value: f64,
    },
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

/// The paper's design of `control_loop` (Section 5.1 or 5.2) from `data/design/`.
pub fn paper_design(control_loop: ControlLoop) -> Result<DesignedLoop, DesignFileError> {
    paper_design_file(control_loop)?.design()
}

/// The paper's design file of `control_loop`, as shipped in `data/design/`.
pub fn paper_design_file(control_loop: ControlLoop) -> Result<DesignFile, DesignFileError> {
    match control_loop {
        ControlLoop::Excitation => PAPER_EXCITATION.load(),
        ControlLoop::SteamValve => PAPER_STEAM_VALVE.load(),
        ControlLoop::SteamValveAccel => Err(DesignFileError::NoPaperDesign {
            control_loop: SteamValveAccel::NAME,
        }),
    }
}

/// The paper's excitation design (Section 5.1) from `data/design/paper_excitation.toml`.
pub fn paper_excitation_design() -> Result<Designed<Excitation>, DesignFileError> {
    PAPER_EXCITATION.load()?.interconnect::<Excitation>()
}

/// The paper's steam-valve design (Section 5.2) from `data/design/paper_steam_valve.toml`.
pub fn paper_steam_valve_design() -> Result<Designed<SteamValve>, DesignFileError> {
    PAPER_STEAM_VALVE.load()?.interconnect::<SteamValve>()
}

/// One `MachineControl` per machine: the derived law of subsystem `i` on machine `i`,
/// evaluated as `evaluation`:
///
/// - excitation: `v_f` of (49) in `x = [δ − δ0, ω, P_e − P_m0]` through (62); `P_m` held;
/// - steam valve: `u` of (84) in `x = [δ − δ0, ω, P_m − P_m0, X_e − X_e0]`, `P_c = P_c0 + u`
///   on the plant's valve ([`MachineData::valve_limits`]); `E_f` held at `E_f0`.
pub fn derived_controls(
    design: &DesignedLoop,
    plant: &Plant,
    op: &OperatingPoint,
    evaluation: Evaluation,
    check: ParameterCheck,
) -> Result<Vec<MachineControl>, ControllerError> {
    let placement = placement(&design.file, plant)?;
    check_counts(plant, op, evaluation)?;
    if check == ParameterCheck::Exact {
        check_parameters(&design.file, plant, &placement)?;
    }
    // Subsystem k drives plant machine placement[k]; every other machine keeps its baseline
    // (open loop; a library generator its standard controls).
    let mut controls: Vec<MachineControl> = baseline_controls(plant);
    match &design.law {
        DerivedLaw::Excitation(d) => {
            // A library generator: the law reads the design model's view of the machine, its
            // steady state fixes the offset to the machine's own E_fd0, and its governor stays.
            let steady = match plant.all_paper() {
                true => None,
                false => {
                    let net = plant
                        .reduce_intact()
                        .map_err(|e| ControllerError::Network(e.to_string()))?;
                    Some(plant.electrical(&net, &op.state))
                }
            };
            for ((&i, controller), row) in placement.iter().zip(&d.controllers).zip(&design.file.machines) {
                let law = controller.clone();
                let law = Box::new(move |x: &[f64; 3]| law.control(x));
                let m = &plant.machines()[i];
                // The practical method's own-speed cancellation (docs/theory.md §7).
                let adapter = |op: &MachineOperatingPoint, law| {
                    let a = ExcitationAdapter::new(law, m, op);
                    match row.own_susceptance {
                        Some(b) => a.cancelling_own_speed(b),
                        None => a,
                    }
                };
                controls[i] = match (&plant.generators()[i], &steady) {
                    (Generator::Standard(g), Some(el)) => {
                        let m0 = plant.measurement(0.0, &op.state, el, i);
                        let design_point = MachineOperatingPoint {
                            delta0: m0.delta,
                            p_m0: m0.p_e,
                            ..op.machines[i]
                        };
                        // The power reference follows the governor the derived run keeps.
                        let mut adapter = adapter(&design_point, law);
                        if g.governor().is_some() {
                            adapter = adapter.following_governor(op.machines[i].p_m0);
                        }
                        let offset = op.machines[i].e_f0 - adapter.field_voltage(&m0, &[]);
                        MachineControl {
                            field: FieldInput::Law {
                                controller: Box::new(OffsetField {
                                    law: Box::new(adapter),
                                    offset,
                                }),
                                evaluation,
                            },
                            turbine: match g.governor() {
                                Some(_) => TurbineInput::Standard,
                                None => TurbineInput::ConstantPm,
                            },
                        }
                    }
                    _ => MachineControl::excitation(Box::new(adapter(&op.machines[i], law)), evaluation),
                };
            }
        }
        DerivedLaw::SteamValve(d) => {
            paper_turbines(plant, &placement)?;
            for (&i, controller) in placement.iter().zip(&d.controllers) {
                let law = controller.clone();
                let adapter =
                    ValveAdapter::new(Box::new(move |x: &[f64; 4]| law.control(x)), &op.machines[i]);
                controls[i] = MachineControl::steam_valve(Box::new(adapter), evaluation);
            }
        }
        DerivedLaw::SteamValveAccel(d) => {
            paper_turbines(plant, &placement)?;
            for ((&i, controller), row) in placement.iter().zip(&d.controllers).zip(&design.file.machines) {
                let law = controller.clone();
                let law = Box::new(move |x: &[f64; 3]| law.control(x));
                // The design file's check makes every row of this loop carry its valve lag.
                let valve_lag = row.valve_lag.ok_or_else(|| ControllerError::MissingValveLag {
                    name: row.name.clone(),
                })?;
                let m = &plant.machines()[i];
                let adapter =
                    AcceleratingValveAdapter::new(law, m, &op.machines[i], plant.omega0(), valve_lag);
                let adapter = match row.own_susceptance {
                    Some(b) => adapter.cancelling_own_speed(b),
                    None => adapter,
                };
                controls[i] = MachineControl::steam_valve(Box::new(adapter), evaluation);
            }
        }
    }
    Ok(controls)
}

/// A valve law drives the turbine-governor (4)–(5) of the paper's machine: an error naming
/// the first machine of `placement` that is a library generator (its governor is another
/// model).
fn paper_turbines(plant: &Plant, placement: &[usize]) -> Result<(), ControllerError> {
    match placement
        .iter()
        .find(|&&i| !matches!(plant.generators()[i], Generator::Paper))
    {
        Some(&i) => Err(ControllerError::SteamValveOnLibrary {
            name: plant.machines()[i].name.clone(),
            model: plant.generators()[i].describe(),
        }),
        None => Ok(()),
    }
}

/// The voltage loop around the derived excitation law ([`VoltageTrim`], `docs/theory.md` §8):
/// `ζ' = e / (T_V S)`, `δ_ref = δ0 + sat(ζ + e / S)` with `e = V_t − V_ref + X_c (Q_e − Q_e0)`,
/// from each
/// machine's own sensitivity `S = −∂V_t/∂δ|_{P_e}` ([`Plant::voltage_angle_sensitivities`]), so
/// that every machine's loop has the time constant `T_V`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VoltageLoop {
    /// `T_V` (s).
    pub time_constant: f64,
    /// `ζ_max` (rad).
    pub range: f64,
    /// `X_c` (p.u. of voltage per p.u. of reactive power, system base): the reactive droop
    /// of [`VoltageTrim`], 0 for none.
    pub reactive_droop: f64,
}

/// `controls` with every field law wrapped in the voltage loop `vl`, its `V_ref` the
/// machine's terminal voltage at the steady state `op` (the set point its AVR holds), its
/// gains from the machine's sensitivity `S` there. A machine whose voltage does
/// not fall as its angle rises at constant power (`S ≤ 0`) cannot be regulated through its
/// angle reference: an error naming it. Inputs other than field laws are left as they are.
pub fn with_voltage_loop(
    mut controls: Vec<MachineControl>,
    plant: &Plant,
    op: &OperatingPoint,
    vl: VoltageLoop,
) -> Result<Vec<MachineControl>, ControllerError> {
    let machines = plant.n_machines();
    if op.machines.len() != machines {
        return Err(ControllerError::OperatingPointCount {
            got: op.machines.len(),
            machines,
        });
    }
    if controls.len() != machines {
        return Err(ControllerError::ControlCount {
            got: controls.len(),
            machines,
        });
    }
    let setting = |what, range, value: f64, ok: bool| match ok {
        true => Ok(()),
        false => Err(ControllerError::LoopSetting { what, range, value }),
    };
    let VoltageLoop {
        time_constant,
        range,
        reactive_droop,
    } = vl;
    let positive = |v: f64| v.is_finite() && v > 0.0;
    setting(
        "the voltage loop's time constant (s)",
        "positive and finite",
        time_constant,
        positive(time_constant),
    )?;
    setting(
        "the voltage loop's range (rad)",
        "positive and finite",
        range,
        positive(range),
    )?;
    setting(
        "the voltage loop's reactive droop",
        "finite and at least 0",
        reactive_droop,
        reactive_droop.is_finite() && reactive_droop >= 0.0,
    )?;
    let net = plant
        .reduce_intact()
        .map_err(|e| ControllerError::Network(e.to_string()))?;
    let el = plant.electrical(&net, &op.state);
    let sensitivities = plant.voltage_angle_sensitivities(&net, &op.state, &el);
    for (i, c) in controls.iter_mut().enumerate() {
        c.field = match std::mem::replace(&mut c.field, FieldInput::Constant) {
            FieldInput::Law {
                controller,
                evaluation,
            } => {
                let sensitivity = -sensitivities[i];
                if !(sensitivity > 0.0 && sensitivity.is_finite()) {
                    return Err(ControllerError::VoltageLoopSensitivity {
                        machine: i,
                        name: plant.machines()[i].name.clone(),
                        sensitivity,
                    });
                }
                let steady = plant.measurement(0.0, &op.state, &el, i);
                FieldInput::Law {
                    controller: Box::new(VoltageTrim {
                        law: controller,
                        v_ref: steady.v_t,
                        reactive_droop: vl.reactive_droop,
                        q_ref: steady.q_e,
                        inverse_sensitivity: 1.0 / sensitivity,
                        time_constant: vl.time_constant,
                        range: vl.range,
                    }),
                    evaluation,
                }
            }
            other => other,
        };
    }
    Ok(controls)
}

/// `controls` with every field law wrapped in a frequency-following reference of time
/// constant `t_f` (s, positive and finite; [`FrequencyFollowing`], `docs/theory.md` §8), around
/// its voltage loop if it has one. Inputs other than field laws are left as they are.
pub fn with_frequency_reference(
    mut controls: Vec<MachineControl>,
    t_f: f64,
) -> Result<Vec<MachineControl>, ControllerError> {
    if !(t_f.is_finite() && t_f > 0.0) {
        return Err(ControllerError::LoopSetting {
            what: "the frequency reference's time constant (s)",
            range: "positive and finite",
            value: t_f,
        });
    }
    for c in &mut controls {
        c.field = match std::mem::replace(&mut c.field, FieldInput::Constant) {
            FieldInput::Law {
                controller,
                evaluation,
            } => FieldInput::Law {
                controller: Box::new(FrequencyFollowing {
                    law: controller,
                    time_constant: t_f,
                }),
                evaluation,
            },
            other => other,
        };
    }
    Ok(controls)
}

/// Which plant machine each design subsystem controls: by name, and only by name — every
/// design machine must name a distinct machine of the plant (a design may cover only some of
/// them; the others run open loop). A name the plant lacks is an error naming it and the
/// plant's machines: placing it by position would control a machine the design was not made
/// for.
pub fn placement(file: &DesignFile, plant: &Plant) -> Result<Vec<usize>, ControllerError> {
    let names: Vec<&str> = plant.machines().iter().map(|m| m.name.as_str()).collect();
    let mut found = Vec::with_capacity(file.machines.len());
    for m in &file.machines {
        let Some(i) = names.iter().position(|n| *n == m.name) else {
            return Err(ControllerError::UnknownMachine {
                name: m.name.clone(),
                known: names.join(", "),
            });
        };
        if found.contains(&i) {
            return Err(ControllerError::DuplicateMachine { name: m.name.clone() });
        }
        found.push(i);
    }
    Ok(found)
}

/// One `MachineControl` per machine: the linear excitation law the design file prints
/// (`[machines.printed] gains`, e.g. (94): `v_f = g_δ (δ − δ0) + g_ω ω + g_P (P_e − P_m0)`)
/// through (62), evaluated as `evaluation`; `P_m` held. A comparison, not a certified law.
pub fn printed_excitation_controls(
    file: &DesignFile,
    plant: &Plant,
    op: &OperatingPoint,
    evaluation: Evaluation,
) -> Result<Vec<MachineControl>, ControllerError> {
    let gains = file.printed_gains().ok_or(ControllerError::NoPrintedGains)?;
    if gains.len() != plant.n_machines() {
        return Err(ControllerError::DesignCount {
            designs: gains.len(),
            machines: plant.n_machines(),
        });
    }
    check_counts(plant, op, evaluation)?;
    plant
        .machines()
        .iter()
        .zip(&op.machines)
        .zip(gains)
        .enumerate()
        .map(|(machine, ((m, m0), g))| {
            let g: [f64; 3] = g.try_into().map_err(|_| ControllerError::PrintedGainCount {
                machine,
                got: g.len(),
            })?;
            let adapter = ExcitationAdapter::new(linear_excitation_law(g), m, m0);
            Ok(MachineControl::excitation(Box::new(adapter), evaluation))
        })
        .collect()
}

/// The governor (4)–(5) alone: `P_c = P_c0` held, droop acting.
pub fn droop_controls(op: &OperatingPoint) -> Vec<MachineControl> {
    op.machines
        .iter()
        .map(|m0| MachineControl::steam_valve(Box::new(ConstantCommand(m0.p_c0)), Evaluation::Continuous))
        .collect()
}

/// Every library generator's own controls (its `.dyr` exciter with its stabilizer, its
/// governor; an input it has no model for is held); a paper machine runs open loop.
pub fn standard_controls(plant: &Plant) -> Vec<MachineControl> {
    plant
        .generators()
        .iter()
        .map(|g| match g {
            Generator::Standard(s) => MachineControl::standard(s.exciter().is_some(), s.governor().is_some()),
            Generator::Paper => MachineControl::open_loop(),
        })
        .collect()
}

/// What a machine no design drives runs with: its standard controls on a library generator,
/// the open loop on a paper machine.
pub fn baseline_controls(plant: &Plant) -> Vec<MachineControl> {
    standard_controls(plant)
}

/// Constant `E_f = E_f0` and `P_m = P_m0`: the paper's open-loop reference.
pub fn open_loop_controls(plant: &Plant) -> Vec<MachineControl> {
    plant
        .machines()
        .iter()
        .map(|_| MachineControl::open_loop())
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

/// The operating point and the evaluation fit the plant.
fn check_counts(plant: &Plant, op: &OperatingPoint, evaluation: Evaluation) -> Result<(), ControllerError> {
    let machines = plant.n_machines();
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

/// The model parameters the generated law embeds — the loop's Table-1 columns and ω0 — of the
/// design file against the plant's machines (one mapping: [`Table1`] and
/// [`LoopModel::COLUMNS`]).
fn check_parameters(file: &DesignFile, plant: &Plant, placement: &[usize]) -> Result<(), ControllerError> {
    let columns = match file.control_loop {
        ControlLoop::Excitation => Excitation::COLUMNS,
        ControlLoop::SteamValve => SteamValve::COLUMNS,
        ControlLoop::SteamValveAccel => SteamValveAccel::COLUMNS,
    };
    for (row, &i) in file.machines.iter().zip(placement) {
        let machine = &plant.machines()[i];
        let plant_row = Table1::from(machine);
        let pairs = row.table1.columns().into_iter().zip(plant_row.columns());
        let used = pairs.filter(|((name, _), _)| columns.contains(name));
        let values = used.map(|((name, design), (_, plant))| (name, design, plant));
        let omega0 = ("omega0", Some(file.omega0), Some(plant.omega0()));
        for (parameter, design, plant) in values.chain([omega0]) {
            let (Some(design), Some(plant)) = (design, plant) else {
                continue;
            };
            if (design - plant).abs() > PARAMETER_RTOL * design.abs().max(plant.abs()) {
                return Err(mismatch(i, machine, parameter, design, plant));
            }
        }
    }
    Ok(())
}

fn mismatch(
    i: usize,
    machine: &MachineData,
    parameter: &'static str,
    design: f64,
    plant: f64,
) -> ControllerError {
    ControllerError::ParameterMismatch {
        machine: i,
        name: machine.name.clone(),
        parameter,
        design,
        plant,
    }
}
