//! The control interface: small object-safe traits for the field and valve inputs, and how
//! each machine's inputs are produced (held constant, continuous, or sampled-data).
//!
//! **Non-finite values.** A law is a plain function of the measurement: given a NaN or
//! infinite measurement it returns whatever its arithmetic gives (the generated `control` of
//! a `backstepping!` model propagates NaN: `control(NaN) = NaN`), and it is not asked to
//! detect it. The plant keeps NaN away from the laws and reports it instead: the simulation
//! and [`closed_loop_derivative`](super::closed_loop_derivative) reject a non-finite initial
//! state, operating point, disturbance or time ([`SimError::NonFiniteInput`]), and a command
//! that comes out non-finite from finite measurements stops the run with
//! [`SimError::NonFinite`] naming the machine and the input.
//!
//! [`SimError::NonFiniteInput`]: super::SimError::NonFiniteInput
//! [`SimError::NonFinite`]: super::SimError::NonFinite

use super::measurement::LocalMeasurement;

/// A decentralized excitation law: the field-voltage command `E_f = k_c u_f` (p.u.) from the
/// machine's own measurements, before the field limits (the plant clips, (7)).
///
/// A law may have states of its own `z` (an integrator, e.g. [`VoltageTrim`]'s): the plant
/// integrates them with its own, after all of the plant's states, from
/// [`initial_states`](Self::initial_states) at the run's start; a static law has none, and
/// `z` is then empty. A sampled law's states still evolve continuously; the command is held.
///
/// [`VoltageTrim`]: super::VoltageTrim
pub trait FieldController: Send + Sync {
    /// The command at the measurement `m` and the law's own states `z`.
    fn field_voltage(&self, m: &LocalMeasurement, z: &[f64]) -> f64;

    /// The number of the law's own states (0: a static law).
    fn n_states(&self) -> usize {
        0
    }

    /// Their names, in order (for messages).
    fn state_names(&self) -> Vec<&'static str> {
        Vec::new()
    }

    /// The states at the run's start, from the measurement there.
    fn initial_states(&self, _m: &LocalMeasurement, _z: &mut [f64]) {}

    /// `dz` at the measurement `m` and the states `z`.
    fn state_derivatives(&self, _m: &LocalMeasurement, _z: &[f64], _dz: &mut [f64]) {}
}

/// A decentralized steam-valve law: the valve command `P_c` (p.u.) of (5) from the
/// machine's own measurements, before the command limits.
pub trait ValveController: Send + Sync {
    fn valve_command(&self, m: &LocalMeasurement) -> f64;
}

/// A constant field voltage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantField(pub f64);

impl FieldController for ConstantField {
    fn field_voltage(&self, _m: &LocalMeasurement, _z: &[f64]) -> f64 {
        self.0
    }
}

/// A constant valve command: the turbine-governor (4)–(5) with its droop `K_e/R` acting
/// and the load reference held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantCommand(pub f64);

impl ValveController for ConstantCommand {
    fn valve_command(&self, _m: &LocalMeasurement) -> f64 {
        self.0
    }
}

/// How a controller is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Evaluation {
    /// At every right-hand-side evaluation (an analog controller).
    Continuous,
    /// Zero-order hold: evaluated at `t_start + k·period` and held in between. Every
    /// sample instant is a segment boundary of the integration.
    Sampled { period: f64 },
}

/// Field input of one machine.
pub enum FieldInput {
    /// `E_f` held at its prefault value `E_f0` (open loop).
    Constant,
    /// The library generator's own exciter and stabilizer (its `.dyr` controls).
    Standard,
    /// A controller.
    Law {
        controller: Box<dyn FieldController>,
        evaluation: Evaluation,
    },
}

/// Turbine input of one machine.
pub enum TurbineInput {
    /// Constant mechanical power: `P_m` and `X_e` frozen (open loop; the excitation studies).
    ConstantPm,
    /// The library generator's own governor and turbine (its `.dyr` governor).
    Standard,
    /// Turbine and valve dynamics (4)–(5) driven by a valve controller.
    Governor {
        controller: Box<dyn ValveController>,
        evaluation: Evaluation,
    },
}

/// The inputs of one machine.
pub struct MachineControl {
    pub field: FieldInput,
    pub turbine: TurbineInput,
}

impl MachineControl {
    /// Constant `E_f`, constant `P_m`: the paper's open loop.
    pub fn open_loop() -> Self {
        Self {
            field: FieldInput::Constant,
            turbine: TurbineInput::ConstantPm,
        }
    }

    /// An excitation controller with constant `P_m`.
    pub fn excitation(controller: Box<dyn FieldController>, evaluation: Evaluation) -> Self {
        Self {
            field: FieldInput::Law {
                controller,
                evaluation,
            },
            turbine: TurbineInput::ConstantPm,
        }
    }

    /// A steam-valve controller with constant `E_f`.
    pub fn steam_valve(controller: Box<dyn ValveController>, evaluation: Evaluation) -> Self {
        Self {
            field: FieldInput::Constant,
            turbine: TurbineInput::Governor {
                controller,
                evaluation,
            },
        }
    }

    /// A library generator's own controls: its exciter (with its stabilizer) and its
    /// governor, each where it has one (otherwise that input is held).
    pub fn standard(has_exciter: bool, has_governor: bool) -> Self {
        Self {
            field: if has_exciter {
                FieldInput::Standard
            } else {
                FieldInput::Constant
            },
            turbine: if has_governor {
                TurbineInput::Standard
            } else {
                TurbineInput::ConstantPm
            },
        }
    }

    /// The evaluation modes of the laws in use (field, turbine), `None` where the input is
    /// constant or a standard control.
    pub fn evaluations(&self) -> (Option<Evaluation>, Option<Evaluation>) {
        let f = match &self.field {
            FieldInput::Constant | FieldInput::Standard => None,
            FieldInput::Law { evaluation, .. } => Some(*evaluation),
        };
        let t = match &self.turbine {
            TurbineInput::ConstantPm | TurbineInput::Standard => None,
            TurbineInput::Governor { evaluation, .. } => Some(*evaluation),
        };
        (f, t)
    }
}
