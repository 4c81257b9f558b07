//! The run settings of a scenario file: `[controller]` (which controllers run, how their laws
//! are evaluated, which design they come from) and `[solver]` (tolerances and verdict
//! thresholds). Both sections are optional; their defaults are the main runs of
//! `examples/paper_cases`.

use serde::Serialize;

use crate::controllers::{EXCITATION_EVALUATION, ParameterCheck, STEAM_VALVE_EVALUATION, VoltageLoop};
use crate::design_file::{ControlLoop, DesignFile, loop_name};
use crate::plant::Evaluation;

/// One way of driving the machines' inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The network's own controls: every machine's `.dyr` exciter, stabilizer and governor
    /// (a scenario on a `[network]` whose dynamics file has them).
    Standard,
    /// Constant `E_f = E_f0` and constant `P_m = P_m0`: the paper's reference.
    OpenLoop,
    /// The generated law of the case's loop: excitation (49) through (62), or steam valve (84)
    /// as `P_c = P_c0 + u` on the case's physical valve.
    Derived,
    /// The printed excitation gains (94) as a plain linear law through (62) (two machines).
    Printed94,
    /// The governor (4)–(5) with its droop and `P_c = P_c0` held (steam-valve cases).
    Droop,
    /// The paper's idealization of the steam-valve loop: the derived law (84) on the linear
    /// valve (5) with no limit at all, evaluated continuously. Its fastest closed-loop mode is
    /// near −3e6 s⁻¹, so it runs at microsecond steps with the stiffness test off.
    DerivedIdeal,
}

impl ControllerKind {
    pub const ALL: [ControllerKind; 6] = [
        ControllerKind::Standard,
        ControllerKind::Derived,
        ControllerKind::Printed94,
        ControllerKind::Droop,
        ControllerKind::DerivedIdeal,
        ControllerKind::OpenLoop,
    ];

    /// The name used in scenario files, output file names and reports.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Standard => "standard",
            ControllerKind::OpenLoop => "open_loop",
            ControllerKind::Derived => "derived",
            ControllerKind::Printed94 => "printed94",
            ControllerKind::Droop => "droop",
            ControllerKind::DerivedIdeal => "derived_ideal",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// A generated controller (the closed loop the design certifies).
    pub fn is_derived(self) -> bool {
        matches!(self, ControllerKind::Derived | ControllerKind::DerivedIdeal)
    }

    /// How this controller's law is evaluated when the scenario asks for `evaluation`: as
    /// asked, except the idealized valve law, which is continuous.
    pub fn law_evaluation(self, evaluation: Evaluation) -> Evaluation {
        match self {
            ControllerKind::DerivedIdeal => Evaluation::Continuous,
            _ => evaluation,
        }
    }

    /// [`ControllerKind::law_evaluation`], or `None` for held inputs (droop, open loop: no law).
    pub fn evaluation(self, evaluation: Evaluation) -> Option<Evaluation> {
        match self {
            ControllerKind::Droop | ControllerKind::OpenLoop | ControllerKind::Standard => None,
            _ => Some(self.law_evaluation(evaluation)),
        }
    }

    /// The legend label of this controller on a `control_loop` scenario whose laws are
    /// evaluated as `evaluation` (a sampled law names its rate).
    pub fn label(self, control_loop: ControlLoop, evaluation: Evaluation) -> String {
        let sampling = match self.evaluation(evaluation) {
            Some(Evaluation::Sampled { period }) => format!(", {:.0} Hz ZOH", 1.0 / period),
            _ => String::new(),
        };
        match (self, control_loop) {
            (ControllerKind::Derived, ControlLoop::Excitation) => {
                format!("derived law (49) via (62){sampling}")
            }
            (ControllerKind::Derived, ControlLoop::SteamValve) => format!("derived law (84){sampling}"),
            (ControllerKind::Derived, ControlLoop::SteamValveAccel) => {
                format!("derived law, accelerating-power coordinates{sampling}")
            }
            (ControllerKind::DerivedIdeal, ControlLoop::SteamValveAccel) => {
                "derived law, accelerating-power coordinates, unlimited valve, continuous".into()
            }
            (ControllerKind::DerivedIdeal, _) => {
                "derived law (84), unlimited valve, continuous (paper's idealization)".into()
            }
            (ControllerKind::Printed94, _) => format!("printed law (94) via (62){sampling}"),
            (ControllerKind::Droop, _) => "governor droop only (P_c = P_c0)".into(),
            (ControllerKind::OpenLoop, _) => "open loop".into(),
            (ControllerKind::Standard, _) => "standard controls (.dyr)".into(),
        }
    }

    /// Why this controller cannot run on a `control_loop` scenario of `machines` machines with
    /// the design file `design`; `library` says whether its machines are generators of the
    /// component library (a `[network]` scenario with its `.dyr` models).
    pub fn unsupported(
        self,
        control_loop: ControlLoop,
        machines: usize,
        design: &DesignFile,
        library: bool,
    ) -> Option<String> {
        if library
            && matches!(
                self,
                ControllerKind::Printed94 | ControllerKind::Droop | ControllerKind::DerivedIdeal
            )
        {
            return Some(format!(
                "\"{}\" drives the paper's machine and turbine; this scenario's machines are the network's library models (set [network] machines = \"paper\" for the paper's)",
                self.name()
            ));
        }
        match (self, control_loop) {
            (ControllerKind::Standard, _) if !library => Some(
                "\"standard\" runs the network's own controls: it needs a [network] scenario whose .dyr file has exciters or governors"
                    .into(),
            ),
            (ControllerKind::Derived, ControlLoop::SteamValve | ControlLoop::SteamValveAccel) if library => Some(
                "the steam-valve law drives the paper's turbine (4)–(5); this scenario's machines are library models with their own governors (set [network] machines = \"paper\")".into(),
            ),
            (ControllerKind::Printed94, ControlLoop::SteamValve | ControlLoop::SteamValveAccel) => Some(format!(
                "\"printed94\" is an excitation law (the case's control_loop is {})",
                loop_name(control_loop)
            )),
            (ControllerKind::Printed94, _) => match design.printed_gains() {
                None => Some(format!(
                    "\"printed94\" runs the gains the design file prints, and {} prints none for some machine ([machines.printed] gains)",
                    design.source.display()
                )),
                Some(gains) if gains.len() != machines => Some(format!(
                    "\"printed94\" is printed for {} machines in {}, the case has {machines}",
                    gains.len(),
                    design.source.display()
                )),
                Some(_) => None,
            },
            (ControllerKind::Droop, ControlLoop::Excitation) => {
                Some("\"droop\" drives the steam valve (the case's control_loop is excitation)".into())
            }
            (ControllerKind::DerivedIdeal, ControlLoop::Excitation) => Some(
                "\"derived_ideal\" is the steam-valve law on an unlimited valve (the case's control_loop is excitation)"
                    .into(),
            ),
            _ => None,
        }
    }
}

/// `[controller]` of a scenario file.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSettings {
    /// The controllers to run, in order (default: `["derived", "open_loop"]`); each is
    /// supported by the scenario (checked at load, [`ControllerKind::unsupported`]).
    pub run: Vec<ControllerKind>,
    /// How the laws (`derived`, `printed94`) are evaluated; default
    /// [`EXCITATION_EVALUATION`] or [`STEAM_VALVE_EVALUATION`] by the case's loop.
    pub evaluation: Evaluation,
    /// The design file of the derived law (and of the printed gains): `controller.design`, or
    /// the paper's design of the loop (`data/design/`); its loop is the scenario's.
    pub design: DesignFile,
    pub parameter_check: ParameterCheck,
    /// `[controller.voltage_loop]`: the slow voltage loop around the derived excitation law
    /// (`docs/theory.md` §8); none when not given.
    pub voltage_loop: Option<VoltageLoop>,
    /// `[controller.frequency_reference] time_constant`: `T_f` (s) of the frequency-following
    /// reference around the derived excitation laws (`plant::FrequencyFollowing`,
    /// `docs/theory.md` §8); none when not given.
    pub frequency_reference: Option<f64>,
}

impl ControllerSettings {
    /// The defaults for a case of `control_loop` with the design file `design`.
    pub fn defaults(control_loop: ControlLoop, design: DesignFile) -> Self {
        Self {
            run: vec![ControllerKind::Derived, ControllerKind::OpenLoop],
            evaluation: match control_loop.drives_valve() {
                false => EXCITATION_EVALUATION,
                true => STEAM_VALVE_EVALUATION,
            },
            design,
            parameter_check: ParameterCheck::Exact,
            voltage_loop: None,
            frequency_reference: None,
        }
    }
}
