//! Design files: machines (Table-1 style), bound constants and design constants, in TOML.
//!
//! A design file declares one control loop of N interconnected machines: everything
//! [`pgdsl::interconnect`] needs, and nothing it does not. The paper's two designs ship as
//! `data/design/paper_excitation.toml` and `data/design/paper_steam_valve.toml`
//! ([`PAPER_EXCITATION`], [`PAPER_STEAM_VALVE`]).
//!
//! ```toml
//! control_loop = "excitation"        # or "steam_valve", "steam_valve_accel"
//! method = "paper"                   # optional: or "practical" (docs/theory.md §7)
//! omega0 = 314.159                   # ω0 (rad/s)
//! title = "…"                        # optional
//!
//! [design]                           # shared design constants (docs/theory.md §1)
//! q = [[0.8, 0.0], [0.0, 0.8]]       # Q = Qᵀ ≻ 0, κ×κ
//! epsilon = 14.0                     # ε, ρ, τ, l > 0
//! rho = 0.1
//! tau = 0.5
//! l = 2.0
//! c = [0.1]                          # c_1 … c_r > 0, one per chain level
//!
//! [printed]                          # optional: what the paper prints, for comparison
//! mu_times_2pi = 0.63                # μ·2π of eq. (60)
//!
//! [[machines]]                       # one row per machine, in subsystem order
//! name = "gen1"
//! h = 4.0                            # any Table 1 column: x_d, x_d_prime, x_t, x_ad, t_d0,
//! d = 5.0                            # h, d, t_m, t_e, r, k_m, k_e, k_c; the loop reads
//! t_d0 = 6.9                         # the ones it needs
//! own_susceptance = -31.2            # method = "practical", excitation: B_ii of the design
//!                                    # topology, whose own-speed term the adapter cancels
//! valve_lag = 0.1                    # steam_valve_accel: the valve stage's T_f (s)
//! [machines.bounds]                  # the loop's bound coefficients, entry j for subsystem j
//! gamma1 = [0.7817, 0.7817]          # excitation (93): γ_i1j; steam valve (101): g_sin = g_ij
//! gamma2 = [1.4, 1.4]                #                  γ_i2j; steam_valve_accel: h_sin, h_lin
//! [machines.design]                  # optional per-machine overrides of [design]
//! epsilon = 15.0
//! [machines.printed]                 # optional: printed P_i and (linear loops) gains
//! p = [[0.8043, 0.0043], [0.0043, 0.0043]]
//! gains = [19.68, 20.60, -93.81]     # one per state, e.g. (94): g_δ, g_ω, g_P
//! ```
//!
//! Unknown keys are rejected everywhere. Every error names the file, the key and the problem
//! ([`DesignFileError`]); keys are written as paths, `machines[k]` counting from 0 in file
//! order like the case loader (`crate::cases`), vector entries likewise.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::DMatrix;
use pgdsl::linalg::symmetric_eigen_range;
use pgdsl::{Design, DesignError, Designed, Model, ModelInfo, Plan, Solution, Subsystem, WeightingKind};
use serde::Deserialize;
use thiserror::Error;

use crate::models::{
    Excitation, ExcitationBounds, ExcitationParams, SteamValve, SteamValveAccel, SteamValveAccelBounds,
    SteamValveAccelParams, SteamValveBounds, SteamValveParams,
};

mod check;
mod error;
mod loops;
mod schema;
#[cfg(test)]
mod tests;
mod write;

use check::*;
pub use error::DesignFileError;
use loops::*;
pub use loops::{ControlLoop, LoopModel, Table1, loop_from_name, loop_info, loop_name, loop_names};
use schema::*;

/// A design file shipped in `data/design/`, embedded at compile time so that tests and the
/// report read one data source.
#[derive(Clone, Copy, Debug)]
pub struct Reference {
    /// Path relative to the repository root.
    pub path: &'static str,
    pub text: &'static str,
}

impl Reference {
    pub fn load(&self) -> Result<DesignFile, DesignFileError> {
        DesignFile::parse(self.text, self.path)
    }

    /// The absolute path of the file in this checkout.
    pub fn file_path(&self) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(self.path)
    }
}

/// Section 5.1: Table 1, the bounds (93), Q = 0.8 I, ε = 14, ρ = 0.1, τ = 0.5, l = 2, c = 0.1.
pub const PAPER_EXCITATION: Reference = Reference {
    path: "data/design/paper_excitation.toml",
    text: include_str!("../../../data/design/paper_excitation.toml"),
};

/// Section 5.2: Table 1, the bounds (101), Q = 0.8 I, ε = 20, ρ = 0.005, τ = 0.5, l = 2,
/// c₁ = c₂ = 0.01.
pub const PAPER_STEAM_VALVE: Reference = Reference {
    path: "data/design/paper_steam_valve.toml",
    text: include_str!("../../../data/design/paper_steam_valve.toml"),
};

/// Every shipped design file.
pub const REFERENCES: [Reference; 2] = [PAPER_EXCITATION, PAPER_STEAM_VALVE];

/// One subsystem's input to [`pgdsl::interconnect`].
pub type Input<M> = (<M as Model>::Params, Design, <M as Model>::Bounds);

/// What the paper prints for one machine, for comparison only.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PrintedMachine {
    /// The Riccati solution P_i ((93), (101)), as printed (4 decimals).
    pub p: Option<DMatrix<f64>>,
    /// The gains of a linear law, one per state (excitation: (94), `[g_δ, g_ω, g_P]`).
    pub gains: Option<Vec<f64>>,
}

/// A validated machine row.
#[derive(Clone, Debug, PartialEq)]
pub struct Machine {
    pub name: String,
    pub table1: Table1,
    /// Bound coefficients by DSL name, one entry per machine.
    pub bounds: BTreeMap<String, Vec<f64>>,
    /// The shared design constants with this machine's overrides.
    pub design: Design,
    pub printed: PrintedMachine,
    /// The practical method's `B_ii` of the design topology (p.u.): the law's adapter cancels
    /// the own-speed term `−E'_q² B_ii ω` with it (`docs/theory.md` §7, §9). Excitation and
    /// `steam_valve_accel` loops only.
    pub own_susceptance: Option<f64>,
    /// The valve stage's time constant `T_f` (s) of a `steam_valve_accel` design
    /// (`docs/theory.md` §9).
    pub valve_lag: Option<f64>,
}

/// How a design file's laws were made, and so how they act (`method = …`, default `paper`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DesignMethod {
    /// The paper's: the transform (62) alone.
    #[default]
    Paper,
    /// The practical method (`docs/theory.md` §7): constants chosen per machine and, in the
    /// excitation loop, the own-speed term cancelled with each machine's `own_susceptance`.
    Practical,
}

impl DesignMethod {
    pub fn name(self) -> &'static str {
        match self {
            DesignMethod::Paper => "paper",
            DesignMethod::Practical => "practical",
        }
    }
}

/// A validated design file.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignFile {
    pub source: PathBuf,
    pub title: Option<String>,
    pub control_loop: ControlLoop,
    pub method: DesignMethod,
    pub omega0: f64,
    pub machines: Vec<Machine>,
    /// μ·2π as eq. (60) prints it.
    pub printed_mu_times_2pi: Option<f64>,
}

/// A design file with its solved design: the controllers of every machine, the Riccati
/// solutions and μ, and the file they came from (its machine rows, printed data and name).
/// The one type that means "a designed loop".
#[derive(Clone, Debug)]
pub struct DesignedLoop {
    pub file: DesignFile,
    pub law: DerivedLaw,
}

/// The generated controllers of a design, by loop.
#[derive(Clone, Debug)]
pub enum DerivedLaw {
    Excitation(Designed<Excitation>),
    SteamValve(Designed<SteamValve>),
    SteamValveAccel(Designed<SteamValveAccel>),
}

impl DesignedLoop {
    pub fn control_loop(&self) -> ControlLoop {
        self.file.control_loop
    }

    pub fn solution(&self) -> &Solution {
        match &self.law {
            DerivedLaw::Excitation(d) => &d.solution,
            DerivedLaw::SteamValve(d) => &d.solution,
            DerivedLaw::SteamValveAccel(d) => &d.solution,
        }
    }

    pub fn plans(&self) -> &[Plan] {
        match &self.law {
            DerivedLaw::Excitation(d) => &d.plans,
            DerivedLaw::SteamValve(d) => &d.plans,
            DerivedLaw::SteamValveAccel(d) => &d.plans,
        }
    }

    /// The controllers, through the model-independent evaluation interface.
    pub fn controllers(&self) -> Vec<&dyn Subsystem> {
        match &self.law {
            DerivedLaw::Excitation(d) => d.controllers.iter().map(|c| c as &dyn Subsystem).collect(),
            DerivedLaw::SteamValve(d) => d.controllers.iter().map(|c| c as &dyn Subsystem).collect(),
            DerivedLaw::SteamValveAccel(d) => d.controllers.iter().map(|c| c as &dyn Subsystem).collect(),
        }
    }

    /// The excitation design, if this is one.
    pub fn excitation(&self) -> Option<&Designed<Excitation>> {
        match &self.law {
            DerivedLaw::Excitation(d) => Some(d),
            DerivedLaw::SteamValve(_) | DerivedLaw::SteamValveAccel(_) => None,
        }
    }

    /// The steam-valve design, if this is one.
    pub fn steam_valve(&self) -> Option<&Designed<SteamValve>> {
        match &self.law {
            DerivedLaw::SteamValve(d) => Some(d),
            DerivedLaw::Excitation(_) | DerivedLaw::SteamValveAccel(_) => None,
        }
    }

    /// The steam-valve design in accelerating-power coordinates, if this is one.
    pub fn steam_valve_accel(&self) -> Option<&Designed<SteamValveAccel>> {
        match &self.law {
            DerivedLaw::SteamValveAccel(d) => Some(d),
            DerivedLaw::Excitation(_) | DerivedLaw::SteamValve(_) => None,
        }
    }

    /// Arithmetic operations in the model's emitted code (all generated functions).
    pub fn ops(&self) -> usize {
        match &self.law {
            DerivedLaw::Excitation(_) => Excitation::OPS,
            DerivedLaw::SteamValve(_) => SteamValve::OPS,
            DerivedLaw::SteamValveAccel(_) => SteamValveAccel::OPS,
        }
    }
}

impl DesignFile {
    pub fn load(path: impl AsRef<Path>) -> Result<Self, DesignFileError> {
        let path = path.as_ref();
        let text = grid::io::read_to_string(path).map_err(|source| DesignFileError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and validates `text`; `source` names the file in errors.
    pub fn parse(text: &str, source: impl Into<PathBuf>) -> Result<Self, DesignFileError> {
        let check = Check { file: source.into() };
        let raw: RawFile = toml::from_str(text).map_err(|e| check.toml_error(text, e))?;
        let file = check.file(raw)?;
        // The loop picks its Table-1 columns: report a missing one now, not at design time.
        match file.control_loop {
            ControlLoop::Excitation => file.inputs::<Excitation>().map(drop)?,
            ControlLoop::SteamValve => file.inputs::<SteamValve>().map(drop)?,
            ControlLoop::SteamValveAccel => file.inputs::<SteamValveAccel>().map(drop)?,
        }
        Ok(file)
    }

    /// The printed gains of a linear law (`[machines.printed] gains`, e.g. the excitation
    /// gains (94)) of every machine, in subsystem order; `None` unless every machine has them.
    pub fn printed_gains(&self) -> Option<Vec<&[f64]>> {
        self.machines.iter().map(|m| m.printed.gains.as_deref()).collect()
    }

    /// The inputs of [`pgdsl::interconnect`] for the file's loop `M`.
    pub fn inputs<M: LoopModel>(&self) -> Result<Vec<Input<M>>, DesignFileError> {
        if M::LOOP != self.control_loop {
            return Err(DesignFileError::Invalid {
                file: self.source.clone(),
                key: "control_loop".into(),
                problem: format!(
                    "the file declares the {} loop, not {}",
                    loop_name(self.control_loop),
                    M::NAME
                ),
            });
        }
        self.machines
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let params = M::params(&m.table1, self.omega0).map_err(|column| {
                    DesignFileError::MissingParameter {
                        file: self.source.clone(),
                        machine: m.name.clone(),
                        key: format!("machines[{k}].{column}"),
                        column,
                        control_loop: M::NAME,
                        needed: M::COLUMNS,
                    }
                })?;
                let bounds = M::bounds(|name| m.bounds.get(name).cloned().unwrap_or_default());
                Ok((params, m.design.clone(), bounds))
            })
            .collect()
    }

    /// Runs the design of loop `M`: Riccati equations (39), domination, controllers.
    pub fn interconnect<M: LoopModel>(&self) -> Result<Designed<M>, DesignFileError> {
        pgdsl::interconnect::<M>(&self.inputs::<M>()?).map_err(|source| DesignFileError::Design {
            file: self.source.clone(),
            machine: self.failing_machine(&source),
            source: Box::new(source),
        })
    }

    /// The machine a design failure is about, with the keys that shape it; empty when the
    /// failure is not about one machine.
    fn failing_machine(&self, e: &DesignError) -> String {
        let subsystem = match e {
            DesignError::Riccati { subsystem, .. }
            | DesignError::CoefficientLength { subsystem, .. }
            | DesignError::Weighting { subsystem, .. } => *subsystem,
            DesignError::LinearTermOnSinWeighting { from, .. } => *from,
            DesignError::CoordinateOutOfRange { from, .. } => *from,
            _ => return String::new(),
        };
        let Some(m) = self.machines.get(subsystem) else {
            return String::new();
        };
        let keys = match e {
            // (39) is set by the design constants and the machine's row of Table 1.
            DesignError::Riccati { .. } | DesignError::Weighting { .. } => format!(
                ": see `machines[{subsystem}].design` (or `[design]`) q, epsilon, rho, l, c and its Table-1 parameters"
            ),
            _ => format!(": see `machines[{subsystem}].bounds`"),
        };
        format!(" (subsystem {subsystem} is machine `{}`{keys})", m.name)
    }

    /// Runs the design of the file's loop.
    pub fn design(&self) -> Result<DesignedLoop, DesignFileError> {
        let law = match self.control_loop {
            ControlLoop::Excitation => DerivedLaw::Excitation(self.interconnect()?),
            ControlLoop::SteamValve => DerivedLaw::SteamValve(self.interconnect()?),
            ControlLoop::SteamValveAccel => DerivedLaw::SteamValveAccel(self.interconnect()?),
        };
        Ok(DesignedLoop {
            file: self.clone(),
            law,
        })
    }
}
