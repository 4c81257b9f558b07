//! Design files: machines (Table-1 style), bound constants and design constants, in TOML.
//!
//! A design file declares one control loop of N interconnected machines: everything
//! [`pgdsl::interconnect`] needs, and nothing it does not. The paper's two designs ship as
//! `data/design/paper_excitation.toml` and `data/design/paper_steam_valve.toml`
//! ([`PAPER_EXCITATION`], [`PAPER_STEAM_VALVE`]).
//!
//! ```toml
//! control_loop = "excitation"        # or "steam_valve"
//! omega0 = 314.159                   # ω0 (rad/s)
//! title = "…"                        # optional
//!
//! [design]                           # shared design constants (synthesis.md §1)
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
//! [machines.bounds]                  # the loop's bound coefficients, entry j for subsystem j
//! gamma1 = [0.7817, 0.7817]          # excitation (93): γ_i1j; steam valve (101): g_sin = g_ij
//! gamma2 = [1.4, 1.4]                #                  γ_i2j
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

use crate::cases::ControlLoop;
use crate::models::{
    Excitation, ExcitationBounds, ExcitationParams, SteamValve, SteamValveBounds, SteamValveParams,
};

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
    text: include_str!("../../data/design/paper_excitation.toml"),
};

/// Section 5.2: Table 1, the bounds (101), Q = 0.8 I, ε = 20, ρ = 0.005, τ = 0.5, l = 2,
/// c₁ = c₂ = 0.01.
pub const PAPER_STEAM_VALVE: Reference = Reference {
    path: "data/design/paper_steam_valve.toml",
    text: include_str!("../../data/design/paper_steam_valve.toml"),
};

/// Every shipped design file.
pub const REFERENCES: [Reference; 2] = [PAPER_EXCITATION, PAPER_STEAM_VALVE];

/// Why a design file was rejected. Every variant names the file; keys are paths such as
/// `machines[1].bounds.gamma1`.
#[derive(Debug, Error)]
pub enum DesignFileError {
    #[error("{}: cannot read: {source}", file.display())]
    Io { file: PathBuf, source: std::io::Error },
    /// TOML syntax errors and values of the wrong type (the parser's message shows the line).
    #[error("{}: {source}", file.display())]
    Syntax {
        file: PathBuf,
        source: Box<toml::de::Error>,
    },
    #[error("{}: unknown key `{key}`: {expected}", at(file, *line))]
    UnknownKey {
        file: PathBuf,
        key: String,
        line: Option<usize>,
        expected: String,
    },
    #[error("{}: missing key `{key}`{hint}", at(file, *line))]
    MissingKey {
        file: PathBuf,
        key: String,
        line: Option<usize>,
        hint: String,
    },
    #[error("{}: `control_loop`: unknown loop \"{name}\" (known loops: {known})", file.display())]
    UnknownLoop {
        file: PathBuf,
        name: String,
        known: String,
    },
    #[error(
        "{}: `{key}`: missing machine parameter `{column}` of machine `{machine}` (the {control_loop} loop needs {})",
        file.display(),
        needed.join(", ")
    )]
    MissingParameter {
        file: PathBuf,
        machine: String,
        key: String,
        column: &'static str,
        control_loop: &'static str,
        /// The Table-1 columns the loop reads.
        needed: &'static [&'static str],
    },
    #[error("{}: `{key}`: wrong length: has {got}, expected {expected} entries ({what})", file.display())]
    WrongLength {
        file: PathBuf,
        key: String,
        expected: usize,
        got: usize,
        what: String,
    },
    /// Negative, zero where a positive value is needed, or not finite.
    #[error("{}: `{key}`: must be {requirement}, got {value}", file.display())]
    OutOfRange {
        file: PathBuf,
        key: String,
        value: f64,
        requirement: &'static str,
    },
    #[error("{}: `{key}`: {problem}", file.display())]
    Invalid {
        file: PathBuf,
        key: String,
        problem: String,
    },
    /// The file is well formed but the synthesis rejects it (e.g. no stabilizing Riccati
    /// solution).
    #[error("{}: the design fails: {source}", file.display())]
    Design { file: PathBuf, source: DesignError },
}

fn at(file: &Path, line: Option<usize>) -> String {
    match line {
        Some(line) => format!("{}:{line}", file.display()),
        None => file.display().to_string(),
    }
}

impl DesignFileError {
    /// The offending key, where there is one.
    pub fn key(&self) -> Option<&str> {
        use DesignFileError::*;
        match self {
            UnknownKey { key, .. }
            | MissingKey { key, .. }
            | MissingParameter { key, .. }
            | WrongLength { key, .. }
            | OutOfRange { key, .. }
            | Invalid { key, .. } => Some(key),
            UnknownLoop { .. } => Some("control_loop"),
            Io { .. } | Syntax { .. } | Design { .. } => None,
        }
    }
}

/// One machine's row of Table 1: every column optional, the loop reads the ones it needs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Table1 {
    /// Synchronous reactance x_d (p.u.).
    pub x_d: Option<f64>,
    /// Transient reactance x'_d (p.u.).
    pub x_d_prime: Option<f64>,
    /// Transformer reactance x_T (p.u.).
    pub x_t: Option<f64>,
    /// Mutual reactance x_ad (p.u.).
    pub x_ad: Option<f64>,
    /// Transient open-circuit time constant T'd0 (s).
    pub t_d0: Option<f64>,
    /// Inertia constant H (s).
    pub h: Option<f64>,
    /// Damping constant D (p.u.).
    pub d: Option<f64>,
    /// Turbine time constant T_m (s).
    pub t_m: Option<f64>,
    /// Governor time constant T_e (s).
    pub t_e: Option<f64>,
    /// Regulation constant R (p.u.).
    pub r: Option<f64>,
    /// Turbine gain K_m.
    pub k_m: Option<f64>,
    /// Governor gain K_e.
    pub k_e: Option<f64>,
    /// Excitation amplifier gain k_c.
    pub k_c: Option<f64>,
}

impl Table1 {
    /// `(column, value)` in Table 1 order.
    pub fn columns(&self) -> [(&'static str, Option<f64>); 13] {
        [
            ("x_d", self.x_d),
            ("x_d_prime", self.x_d_prime),
            ("x_t", self.x_t),
            ("x_ad", self.x_ad),
            ("t_d0", self.t_d0),
            ("h", self.h),
            ("d", self.d),
            ("t_m", self.t_m),
            ("t_e", self.t_e),
            ("r", self.r),
            ("k_m", self.k_m),
            ("k_e", self.k_e),
            ("k_c", self.k_c),
        ]
    }
}

/// `value` or the missing column's name.
fn need(value: Option<f64>, column: &'static str) -> Result<f64, &'static str> {
    value.ok_or(column)
}

/// A control loop a design file can name: a model declared with `backstepping!` and how its
/// parameters and bounds come out of a file. Adding a loop: implement this, add a variant to
/// [`ControlLoop`], [`DesignedLoop`] and the matches of this module.
pub trait LoopModel: Model {
    /// The loop's name in a design file (`control_loop = "…"`).
    const NAME: &'static str;
    const LOOP: ControlLoop;
    /// The Table-1 columns [`LoopModel::params`] reads.
    const COLUMNS: &'static [&'static str];
    /// The model parameters of one machine, or the first missing column.
    fn params(row: &Table1, omega0: f64) -> Result<Self::Params, &'static str>;
    /// The bound coefficients by their DSL names (validated: present, one entry per machine).
    fn bounds(coefficient: impl Fn(&str) -> Vec<f64>) -> Self::Bounds;
}

impl LoopModel for Excitation {
    const NAME: &'static str = "excitation";
    const LOOP: ControlLoop = ControlLoop::Excitation;
    const COLUMNS: &'static [&'static str] = &["h", "d", "t_d0"];
    fn params(row: &Table1, omega0: f64) -> Result<ExcitationParams, &'static str> {
        Ok(ExcitationParams::new(
            need(row.h, "h")?,
            need(row.d, "d")?,
            omega0,
            need(row.t_d0, "t_d0")?,
        ))
    }
    fn bounds(coefficient: impl Fn(&str) -> Vec<f64>) -> ExcitationBounds {
        ExcitationBounds {
            gamma1: coefficient("gamma1"),
            gamma2: coefficient("gamma2"),
        }
    }
}

impl LoopModel for SteamValve {
    const NAME: &'static str = "steam_valve";
    const LOOP: ControlLoop = ControlLoop::SteamValve;
    const COLUMNS: &'static [&'static str] = &["h", "d", "t_m", "k_m", "t_e", "r", "k_e"];
    fn params(row: &Table1, omega0: f64) -> Result<SteamValveParams, &'static str> {
        Ok(SteamValveParams {
            h: need(row.h, "h")?,
            damping: need(row.d, "d")?,
            omega0,
            t_m: need(row.t_m, "t_m")?,
            k_m: need(row.k_m, "k_m")?,
            t_e: need(row.t_e, "t_e")?,
            r: need(row.r, "r")?,
            k_e: need(row.k_e, "k_e")?,
        })
    }
    fn bounds(coefficient: impl Fn(&str) -> Vec<f64>) -> SteamValveBounds {
        SteamValveBounds {
            g_sin: coefficient("g_sin"),
        }
    }
}

/// The loops a file may name.
const LOOPS: [(&str, ControlLoop); 2] = [
    (Excitation::NAME, ControlLoop::Excitation),
    (SteamValve::NAME, ControlLoop::SteamValve),
];

/// The name of a loop in a design file.
pub fn loop_name(control_loop: ControlLoop) -> &'static str {
    match control_loop {
        ControlLoop::Excitation => Excitation::NAME,
        ControlLoop::SteamValve => SteamValve::NAME,
    }
}

/// The structure of a loop's model, fixed by its `backstepping!` declaration.
pub fn loop_info(control_loop: ControlLoop) -> &'static ModelInfo {
    match control_loop {
        ControlLoop::Excitation => &Excitation::INFO,
        ControlLoop::SteamValve => &SteamValve::INFO,
    }
}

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
}

/// A validated design file.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignFile {
    pub source: PathBuf,
    pub title: Option<String>,
    pub control_loop: ControlLoop,
    pub omega0: f64,
    pub machines: Vec<Machine>,
    /// μ·2π as eq. (60) prints it.
    pub printed_mu_times_2pi: Option<f64>,
}

/// A designed interconnection of one of the loops.
#[derive(Clone, Debug)]
pub enum DesignedLoop {
    Excitation(Designed<Excitation>),
    SteamValve(Designed<SteamValve>),
}

impl DesignedLoop {
    pub fn control_loop(&self) -> ControlLoop {
        match self {
            DesignedLoop::Excitation(_) => ControlLoop::Excitation,
            DesignedLoop::SteamValve(_) => ControlLoop::SteamValve,
        }
    }

    pub fn solution(&self) -> &Solution {
        match self {
            DesignedLoop::Excitation(d) => &d.solution,
            DesignedLoop::SteamValve(d) => &d.solution,
        }
    }

    pub fn plans(&self) -> &[Plan] {
        match self {
            DesignedLoop::Excitation(d) => &d.plans,
            DesignedLoop::SteamValve(d) => &d.plans,
        }
    }

    /// The controllers, through the model-independent evaluation interface.
    pub fn controllers(&self) -> Vec<&dyn Subsystem> {
        match self {
            DesignedLoop::Excitation(d) => d.controllers.iter().map(|c| c as &dyn Subsystem).collect(),
            DesignedLoop::SteamValve(d) => d.controllers.iter().map(|c| c as &dyn Subsystem).collect(),
        }
    }

    /// Arithmetic operations in the model's emitted code (all generated functions).
    pub fn ops(&self) -> usize {
        match self {
            DesignedLoop::Excitation(_) => Excitation::OPS,
            DesignedLoop::SteamValve(_) => SteamValve::OPS,
        }
    }
}

impl DesignFile {
    pub fn load(path: impl AsRef<Path>) -> Result<Self, DesignFileError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| DesignFileError::Io {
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
        }
        Ok(file)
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
            source,
        })
    }

    /// Runs the design of the file's loop.
    pub fn design(&self) -> Result<DesignedLoop, DesignFileError> {
        Ok(match self.control_loop {
            ControlLoop::Excitation => DesignedLoop::Excitation(self.interconnect()?),
            ControlLoop::SteamValve => DesignedLoop::SteamValve(self.interconnect()?),
        })
    }
}

// ---------------------------------------------------------------------------------------------
// The TOML schema as deserialized.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    title: Option<String>,
    control_loop: String,
    omega0: f64,
    #[serde(default)]
    design: RawDesign,
    #[serde(default)]
    printed: RawPrinted,
    #[serde(default)]
    machines: Vec<RawMachine>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDesign {
    q: Option<Vec<Vec<f64>>>,
    epsilon: Option<f64>,
    rho: Option<f64>,
    tau: Option<f64>,
    l: Option<f64>,
    c: Option<Vec<f64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPrinted {
    mu_times_2pi: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMachine {
    name: String,
    x_d: Option<f64>,
    x_d_prime: Option<f64>,
    x_t: Option<f64>,
    x_ad: Option<f64>,
    t_d0: Option<f64>,
    h: Option<f64>,
    d: Option<f64>,
    t_m: Option<f64>,
    t_e: Option<f64>,
    r: Option<f64>,
    k_m: Option<f64>,
    k_e: Option<f64>,
    k_c: Option<f64>,
    #[serde(default)]
    bounds: BTreeMap<String, Vec<f64>>,
    #[serde(default)]
    design: RawDesign,
    #[serde(default)]
    printed: RawPrintedMachine,
}

impl RawMachine {
    fn table1(&self) -> Table1 {
        Table1 {
            x_d: self.x_d,
            x_d_prime: self.x_d_prime,
            x_t: self.x_t,
            x_ad: self.x_ad,
            t_d0: self.t_d0,
            h: self.h,
            d: self.d,
            t_m: self.t_m,
            t_e: self.t_e,
            r: self.r,
            k_m: self.k_m,
            k_e: self.k_e,
            k_c: self.k_c,
        }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPrintedMachine {
    p: Option<Vec<Vec<f64>>>,
    gains: Option<Vec<f64>>,
}

// ---------------------------------------------------------------------------------------------
// Validation.

/// Design constants from one table (`[design]` or `[machines.design]`), each checked.
#[derive(Default)]
struct Constants {
    q: Option<DMatrix<f64>>,
    epsilon: Option<f64>,
    rho: Option<f64>,
    tau: Option<f64>,
    l: Option<f64>,
    c: Option<Vec<f64>>,
}

struct Check {
    file: PathBuf,
}

impl Check {
    fn toml_error(&self, text: &str, e: toml::de::Error) -> DesignFileError {
        let file = self.file.clone();
        let line = e
            .span()
            .map(|s| 1 + text[..s.start.min(text.len())].matches('\n').count());
        // serde's messages for these two cases are "unknown field `k`, expected …" and
        // "missing field `k`".
        let quoted = |prefix: &str| {
            let rest = e.message().strip_prefix(prefix)?;
            let (key, tail) = rest.split_once('`')?;
            Some((key.to_owned(), tail.trim_start_matches([',', ' ']).to_owned()))
        };
        if let Some((key, expected)) = quoted("unknown field `") {
            DesignFileError::UnknownKey {
                file,
                key,
                line,
                expected,
            }
        } else if let Some((key, _)) = quoted("missing field `") {
            DesignFileError::MissingKey {
                file,
                key,
                line,
                hint: String::new(),
            }
        } else {
            DesignFileError::Syntax {
                file,
                source: Box::new(e),
            }
        }
    }

    fn invalid(&self, key: impl Into<String>, problem: impl Into<String>) -> DesignFileError {
        DesignFileError::Invalid {
            file: self.file.clone(),
            key: key.into(),
            problem: problem.into(),
        }
    }

    fn range(
        &self,
        key: &str,
        value: f64,
        ok: bool,
        requirement: &'static str,
    ) -> Result<f64, DesignFileError> {
        if value.is_finite() && ok {
            Ok(value)
        } else {
            Err(DesignFileError::OutOfRange {
                file: self.file.clone(),
                key: key.into(),
                value,
                requirement,
            })
        }
    }

    fn positive(&self, key: &str, value: f64) -> Result<f64, DesignFileError> {
        self.range(key, value, value > 0.0, "finite and > 0")
    }

    fn non_negative(&self, key: &str, value: f64) -> Result<f64, DesignFileError> {
        self.range(key, value, value >= 0.0, "finite and ≥ 0")
    }

    fn length<T>(
        &self,
        key: &str,
        v: &[T],
        expected: usize,
        what: impl Fn() -> String,
    ) -> Result<(), DesignFileError> {
        if v.len() == expected {
            Ok(())
        } else {
            Err(DesignFileError::WrongLength {
                file: self.file.clone(),
                key: key.into(),
                expected,
                got: v.len(),
                what: what(),
            })
        }
    }

    /// A κ×κ matrix of finite entries.
    fn matrix(&self, key: &str, rows: &[Vec<f64>], kappa: usize) -> Result<DMatrix<f64>, DesignFileError> {
        self.length(key, rows, kappa, || {
            format!("rows: the z-block has κ = {kappa} states")
        })?;
        for (i, row) in rows.iter().enumerate() {
            let key = format!("{key}[{i}]");
            self.length(&key, row, kappa, || {
                format!("columns: the z-block has κ = {kappa} states")
            })?;
            for (j, &v) in row.iter().enumerate() {
                self.range(&format!("{key}[{j}]"), v, true, "finite")?;
            }
        }
        Ok(DMatrix::from_fn(kappa, kappa, |i, j| rows[i][j]))
    }

    fn constants(
        &self,
        prefix: &str,
        raw: &RawDesign,
        info: &ModelInfo,
    ) -> Result<Constants, DesignFileError> {
        let key = |k: &str| format!("{prefix}.{k}");
        let scalar = |k: &str, v: Option<f64>| v.map(|v| self.positive(&key(k), v)).transpose();
        let q = match &raw.q {
            None => None,
            Some(rows) => {
                let q = self.matrix(&key("q"), rows, info.kappa)?;
                match symmetric_eigen_range(&q) {
                    Ok((lo, _)) if lo > 0.0 => {}
                    Ok((lo, _)) => {
                        return Err(self.invalid(
                            key("q"),
                            format!("Q must be positive definite, but λmin(Q) = {lo}"),
                        ));
                    }
                    Err(e) => {
                        return Err(
                            self.invalid(key("q"), format!("Q must be symmetric positive definite: {e}"))
                        );
                    }
                }
                Some(q)
            }
        };
        let c = match &raw.c {
            None => None,
            Some(c) => {
                self.length(&key("c"), c, info.r, || {
                    format!("one per chain level: the chain has r = {} states", info.r)
                })?;
                for (m, &v) in c.iter().enumerate() {
                    self.positive(&format!("{}[{m}]", key("c")), v)?;
                }
                Some(c.clone())
            }
        };
        Ok(Constants {
            q,
            epsilon: scalar("epsilon", raw.epsilon)?,
            rho: scalar("rho", raw.rho)?,
            tau: scalar("tau", raw.tau)?,
            l: scalar("l", raw.l)?,
            c,
        })
    }

    /// The override, else the shared value, else a missing-key error.
    fn merged(&self, shared: &Constants, own: Constants, k: usize) -> Result<Design, DesignFileError> {
        fn pick<T: Clone>(
            check: &Check,
            own: Option<T>,
            shared: &Option<T>,
            name: &str,
            k: usize,
        ) -> Result<T, DesignFileError> {
            own.or_else(|| shared.clone()).ok_or_else(|| DesignFileError::MissingKey {
                file: check.file.clone(),
                key: format!("design.{name}"),
                line: None,
                hint: format!(" (a design constant: give it in [design] or in the [machines.design] of machines[{k}])"),
            })
        }
        Ok(Design {
            q: pick(self, own.q, &shared.q, "q", k)?,
            epsilon: pick(self, own.epsilon, &shared.epsilon, "epsilon", k)?,
            rho: pick(self, own.rho, &shared.rho, "rho", k)?,
            tau: pick(self, own.tau, &shared.tau, "tau", k)?,
            l: pick(self, own.l, &shared.l, "l", k)?,
            c: pick(self, own.c, &shared.c, "c", k)?,
        })
    }

    fn file(&self, raw: RawFile) -> Result<DesignFile, DesignFileError> {
        let control_loop = LOOPS
            .iter()
            .find(|(name, _)| *name == raw.control_loop)
            .map(|(_, l)| *l)
            .ok_or_else(|| DesignFileError::UnknownLoop {
                file: self.file.clone(),
                name: raw.control_loop.clone(),
                known: LOOPS.map(|(name, _)| format!("\"{name}\"")).join(", "),
            })?;
        let info = loop_info(control_loop);
        let omega0 = self.positive("omega0", raw.omega0)?;
        let printed_mu_times_2pi = raw
            .printed
            .mu_times_2pi
            .map(|v| self.range("printed.mu_times_2pi", v, true, "finite"))
            .transpose()?;
        if raw.machines.is_empty() {
            return Err(self.invalid("machines", "no [[machines]] given (need at least one)"));
        }
        let shared = self.constants("design", &raw.design, info)?;
        let n = raw.machines.len();
        let names: Vec<&str> = raw.machines.iter().map(|m| m.name.as_str()).collect();
        let mut machines = Vec::with_capacity(n);
        for (k, m) in raw.machines.iter().enumerate() {
            let key = |field: &str| format!("machines[{k}].{field}");
            if m.name.trim().is_empty() {
                return Err(self.invalid(key("name"), "must not be empty"));
            }
            if names[..k].contains(&m.name.as_str()) {
                return Err(self.invalid(key("name"), format!("duplicate machine name `{}`", m.name)));
            }
            let table1 = m.table1();
            for (column, value) in table1.columns() {
                if let Some(v) = value {
                    match column {
                        "d" => self.non_negative(&key(column), v)?,
                        _ => self.positive(&key(column), v)?,
                    };
                }
            }
            let bounds = self.bounds(k, &m.bounds, info, &names, control_loop)?;
            let own = self.constants(&key("design"), &m.design, info)?;
            let design = self.merged(&shared, own, k)?;
            let printed = self.printed(k, &m.printed, info, control_loop)?;
            machines.push(Machine {
                name: m.name.clone(),
                table1,
                bounds,
                design,
                printed,
            });
        }
        Ok(DesignFile {
            source: self.file.clone(),
            title: raw.title,
            control_loop,
            omega0,
            machines,
            printed_mu_times_2pi,
        })
    }

    /// Exactly the loop's bound coefficients, one non-negative entry per machine.
    fn bounds(
        &self,
        k: usize,
        raw: &BTreeMap<String, Vec<f64>>,
        info: &ModelInfo,
        names: &[&str],
        control_loop: ControlLoop,
    ) -> Result<BTreeMap<String, Vec<f64>>, DesignFileError> {
        let wanted = coefficient_names(info);
        let quoted = |v: &[&str]| v.iter().map(|w| format!("`{w}`")).collect::<Vec<_>>().join(", ");
        if let Some(extra) = raw.keys().find(|key| !wanted.contains(&key.as_str())) {
            return Err(DesignFileError::UnknownKey {
                file: self.file.clone(),
                key: format!("machines[{k}].bounds.{extra}"),
                line: None,
                expected: format!(
                    "not a bound coefficient of the {} loop, expected {}",
                    loop_name(control_loop),
                    quoted(&wanted)
                ),
            });
        }
        for &name in &wanted {
            let key = format!("machines[{k}].bounds.{name}");
            let values = raw.get(name).ok_or_else(|| DesignFileError::MissingKey {
                file: self.file.clone(),
                key: key.clone(),
                line: None,
                hint: format!(
                    " (the {} loop's bounds need {})",
                    loop_name(control_loop),
                    quoted(&wanted)
                ),
            })?;
            self.length(&key, values, names.len(), || {
                format!("one entry per machine, in file order: {}", names.join(", "))
            })?;
            for (j, &v) in values.iter().enumerate() {
                self.non_negative(&format!("{key}[{j}]"), v)?;
            }
        }
        Ok(raw.clone())
    }

    fn printed(
        &self,
        k: usize,
        raw: &RawPrintedMachine,
        info: &ModelInfo,
        control_loop: ControlLoop,
    ) -> Result<PrintedMachine, DesignFileError> {
        let key = |field: &str| format!("machines[{k}].printed.{field}");
        let p = raw
            .p
            .as_ref()
            .map(|rows| self.matrix(&key("p"), rows, info.kappa))
            .transpose()?;
        let gains = match &raw.gains {
            None => None,
            Some(_) if info.weighting != WeightingKind::Linear => {
                return Err(self.invalid(
                    key("gains"),
                    format!(
                        "the {} law is nonlinear (sin-type weighting, eq. (90)): it has no constant gains",
                        loop_name(control_loop)
                    ),
                ));
            }
            Some(g) => {
                let n = info.states.len();
                self.length(&key("gains"), g, n, || {
                    format!("one per state: {}", info.states.join(", "))
                })?;
                for (j, &v) in g.iter().enumerate() {
                    self.range(&format!("{}[{j}]", key("gains")), v, true, "finite")?;
                }
                Some(g.clone())
            }
        };
        Ok(PrintedMachine { p, gains })
    }
}

/// The distinct coefficient names of a model's bounds, in declaration order.
fn coefficient_names(info: &ModelInfo) -> Vec<&'static str> {
    let mut names = Vec::new();
    for term in info.interconnections.iter().flat_map(|i| i.terms) {
        if !names.contains(&term.coefficient) {
            names.push(term.coefficient);
        }
    }
    names
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::{excitation, steam_valve};

    /// The excitation reference with the first occurrence of `from` replaced by `to`.
    fn edited(from: &str, to: &str) -> Result<DesignFile, DesignFileError> {
        edited_in(PAPER_EXCITATION, from, to)
    }

    /// Replaces the first line that starts with `from` (comments never do).
    fn edited_in(reference: Reference, from: &str, to: &str) -> Result<DesignFile, DesignFileError> {
        let (from, to) = (format!("\n{from}"), format!("\n{to}"));
        assert!(
            reference.text.contains(&from),
            "`{from}` is not in {}",
            reference.path
        );
        DesignFile::parse(&reference.text.replacen(&from, &to, 1), reference.path)
    }

    fn message(e: &DesignFileError) -> String {
        let m = e.to_string();
        assert!(
            m.starts_with(PAPER_EXCITATION.path) || m.starts_with(PAPER_STEAM_VALVE.path),
            "{m}"
        );
        m
    }

    #[test]
    fn the_paper_files_load_with_the_constants_of_section_5() {
        let exc = PAPER_EXCITATION.load().unwrap();
        assert_eq!(exc.control_loop, ControlLoop::Excitation);
        assert_eq!(exc.omega0, 314.159);
        assert_eq!(exc.machines.len(), 2);
        for m in &exc.machines {
            assert_eq!(m.design, excitation::paper_design(), "{}", m.name);
        }
        assert_eq!(exc.machines[1].bounds["gamma1"], vec![0.9662, 0.9662]);
        assert_eq!(
            exc.machines[0].printed.gains.as_deref(),
            Some(&[19.68, 20.60, -93.81][..])
        );

        let sv = PAPER_STEAM_VALVE.load().unwrap();
        assert_eq!(sv.control_loop, ControlLoop::SteamValve);
        for m in &sv.machines {
            assert_eq!(m.design, steam_valve::paper_design(), "{}", m.name);
        }
        assert_eq!(sv.machines[0].bounds["g_sin"], vec![1.4, 1.4]);
        assert_eq!(sv.printed_mu_times_2pi, Some(0.94));
    }

    #[test]
    fn the_embedded_references_are_the_files_on_disk() {
        for r in REFERENCES {
            assert_eq!(
                std::fs::read_to_string(r.file_path()).unwrap(),
                r.text,
                "{}",
                r.path
            );
            assert_eq!(
                DesignFile::load(r.file_path()).unwrap().machines,
                r.load().unwrap().machines
            );
        }
    }

    #[test]
    fn inputs_carry_the_table_1_columns_the_loop_needs() {
        let exc = PAPER_EXCITATION.load().unwrap();
        let inputs = exc.inputs::<Excitation>().unwrap();
        assert_eq!(inputs[1].0, ExcitationParams::new(5.1, 3.0, 314.159, 7.96));
        assert_eq!(inputs[0].2.gamma2, vec![1.4, 1.4]);
        let sv = PAPER_STEAM_VALVE.load().unwrap();
        let inputs = sv.inputs::<SteamValve>().unwrap();
        assert_eq!(
            (inputs[0].0.t_m, inputs[0].0.k_e, inputs[0].0.r),
            (0.35, 1.0, 0.05)
        );
        assert_eq!(inputs[1].2.g_sin, vec![1.5, 1.5]);
    }

    #[test]
    fn both_paper_designs_run() {
        for r in REFERENCES {
            let designed = r.load().unwrap().design().unwrap();
            assert_eq!(designed.controllers().len(), 2, "{}", r.path);
            assert!(designed.ops() > 0);
        }
    }

    #[test]
    fn asking_for_the_other_loop_is_an_error() {
        let e = PAPER_EXCITATION
            .load()
            .unwrap()
            .inputs::<SteamValve>()
            .unwrap_err();
        assert_eq!(e.key(), Some("control_loop"));
        assert!(message(&e).contains("declares the excitation loop, not steam_valve"));
    }

    #[test]
    fn per_machine_overrides_replace_the_shared_constants() {
        let f = edited(
            "[machines.printed]\np = [[0.8055",
            "[machines.design]\nepsilon = 15\nc = [0.2]\n\n[machines.printed]\np = [[0.8055",
        )
        .unwrap();
        assert_eq!(
            (f.machines[0].design.epsilon, f.machines[1].design.epsilon),
            (14.0, 15.0)
        );
        assert_eq!(f.machines[1].design.c, vec![0.2]);
        assert_eq!(f.machines[1].design.rho, 0.1);
    }

    #[test]
    fn integers_are_accepted_where_numbers_are_expected() {
        assert_eq!(
            edited("h = 4.0", "h = 4").unwrap().machines[0].table1.h,
            Some(4.0)
        );
    }

    #[test]
    fn an_unknown_key_names_the_key_and_its_line() {
        let e = edited("epsilon = 14.0", "epsilom = 14.0").unwrap_err();
        let line = 1 + PAPER_EXCITATION.text[..PAPER_EXCITATION.text.find("epsilon = 14.0").unwrap()]
            .matches('\n')
            .count();
        match &e {
            DesignFileError::UnknownKey {
                key,
                line: Some(l),
                expected,
                ..
            } => {
                assert_eq!((key.as_str(), *l), ("epsilom", line));
                assert!(expected.contains("`epsilon`"), "{expected}");
            }
            other => panic!("{other:?}"),
        }
        assert!(message(&e).contains(&format!(
            "{}:{line}: unknown key `epsilom`",
            PAPER_EXCITATION.path
        )));
        let e = edited("x_t = 0.129", "xt = 0.129").unwrap_err();
        assert_eq!(e.key(), Some("xt"));
    }

    #[test]
    fn a_bound_of_another_loop_is_an_unknown_key() {
        let e = edited("gamma2 = [1.4, 1.4]", "gamma2 = [1.4, 1.4]\ng_sin = [1.0, 1.0]").unwrap_err();
        assert!(matches!(e, DesignFileError::UnknownKey { .. }), "{e:?}");
        assert_eq!(e.key(), Some("machines[0].bounds.g_sin"));
        assert!(message(&e).contains("not a bound coefficient of the excitation loop"));
    }

    #[test]
    fn a_missing_machine_parameter_names_machine_and_column() {
        let e = edited("t_d0 = 7.96\n", "").unwrap_err();
        match &e {
            DesignFileError::MissingParameter {
                machine, column, key, ..
            } => {
                assert_eq!(
                    (machine.as_str(), *column, key.as_str()),
                    ("gen2", "t_d0", "machines[1].t_d0")
                );
            }
            other => panic!("{other:?}"),
        }
        assert!(message(&e).contains("missing machine parameter `t_d0` of machine `gen2`"));
        // The steam-valve loop does not need T'd0 …
        assert!(edited_in(PAPER_STEAM_VALVE, "t_d0 = 7.96\n", "").is_ok());
        // … but it needs T_m.
        let e = edited_in(PAPER_STEAM_VALVE, "t_m = 0.35\n", "").unwrap_err();
        assert_eq!(e.key(), Some("machines[0].t_m"));
    }

    #[test]
    fn a_missing_bound_or_design_constant_is_a_missing_key() {
        let e = edited("gamma2 = [1.4, 1.4]\n", "").unwrap_err();
        assert!(matches!(e, DesignFileError::MissingKey { .. }), "{e:?}");
        assert_eq!(e.key(), Some("machines[0].bounds.gamma2"));
        let e = edited("tau = 0.5\n", "").unwrap_err();
        assert_eq!(e.key(), Some("design.tau"));
        assert!(message(&e).contains("missing key `design.tau`"));
        let e = edited("omega0 = 314.159\n", "").unwrap_err();
        assert!(
            matches!(&e, DesignFileError::MissingKey { key, .. } if key == "omega0"),
            "{e:?}"
        );
    }

    #[test]
    fn vectors_of_the_wrong_length_are_rejected() {
        let cases = [
            (
                "gamma1 = [0.7817, 0.7817]",
                "gamma1 = [0.7817, 0.7817, 0.1]",
                "machines[0].bounds.gamma1",
                2,
                3,
            ),
            ("c = [0.1]", "c = [0.1, 0.1]", "design.c", 1, 2),
            (
                "q = [[0.8, 0.0], [0.0, 0.8]]",
                "q = [[0.8, 0.0]]",
                "design.q",
                2,
                1,
            ),
            (
                "q = [[0.8, 0.0], [0.0, 0.8]]",
                "q = [[0.8], [0.0, 0.8]]",
                "design.q[0]",
                2,
                1,
            ),
            (
                "gains = [19.68, 20.60, -93.81]",
                "gains = [19.68, 20.60]",
                "machines[0].printed.gains",
                3,
                2,
            ),
        ];
        for (from, to, key, want, have) in cases {
            let e = edited(from, to).unwrap_err();
            match &e {
                DesignFileError::WrongLength {
                    key: k,
                    expected,
                    got,
                    ..
                } => {
                    assert_eq!((k.as_str(), *expected, *got), (key, want, have), "{to}")
                }
                other => panic!("{to}: {other:?}"),
            }
            assert!(message(&e).contains("wrong length"));
        }
    }

    #[test]
    fn negative_and_non_positive_values_are_rejected() {
        let cases = [
            ("h = 4.0", "h = -4.0", "machines[0].h"),
            ("d = 5.0", "d = -5.0", "machines[0].d"),
            (
                "gamma2 = [1.5, 1.5]",
                "gamma2 = [1.5, -1.5]",
                "machines[1].bounds.gamma2[1]",
            ),
            ("rho = 0.1", "rho = 0.0", "design.rho"),
            ("c = [0.1]", "c = [-0.1]", "design.c[0]"),
            ("omega0 = 314.159", "omega0 = -314.159", "omega0"),
            ("epsilon = 14.0", "epsilon = nan", "design.epsilon"),
        ];
        for (from, to, key) in cases {
            let e = edited(from, to).unwrap_err();
            assert!(matches!(e, DesignFileError::OutOfRange { .. }), "{to}: {e:?}");
            assert_eq!(e.key(), Some(key), "{to}");
            assert!(message(&e).contains("must be finite and"), "{e}");
        }
        // Zero damping is allowed.
        assert!(edited("d = 5.0", "d = 0.0").is_ok());
    }

    #[test]
    fn an_unknown_loop_lists_the_known_ones() {
        let e = edited("control_loop = \"excitation\"", "control_loop = \"governor\"").unwrap_err();
        assert!(matches!(e, DesignFileError::UnknownLoop { .. }), "{e:?}");
        let m = message(&e);
        assert!(m.contains("`control_loop`: unknown loop \"governor\""), "{m}");
        assert!(m.contains("\"excitation\", \"steam_valve\""), "{m}");
    }

    #[test]
    fn q_must_be_symmetric_positive_definite() {
        let e = edited("q = [[0.8, 0.0], [0.0, 0.8]]", "q = [[0.8, 0.0], [0.0, -0.8]]").unwrap_err();
        assert_eq!(e.key(), Some("design.q"));
        assert!(message(&e).contains("positive definite"), "{e}");
        let e = edited("q = [[0.8, 0.0], [0.0, 0.8]]", "q = [[0.8, 0.3], [0.0, 0.8]]").unwrap_err();
        assert!(message(&e).contains("symmetric"), "{e}");
    }

    #[test]
    fn other_invalid_content() {
        let e = edited("name = \"gen2\"", "name = \"gen1\"").unwrap_err();
        assert_eq!(e.key(), Some("machines[1].name"));
        assert!(message(&e).contains("duplicate machine name"));
        let e = edited_in(
            PAPER_STEAM_VALVE,
            "p = [[0.8036",
            "gains = [1.0, 1.0, 1.0, 1.0]\np = [[0.8036",
        )
        .unwrap_err();
        assert_eq!(e.key(), Some("machines[0].printed.gains"));
        assert!(message(&e).contains("no constant gains"));
        let e = edited("omega0 = 314.159", "omega0 = \"fast\"").unwrap_err();
        assert!(matches!(e, DesignFileError::Syntax { .. }), "{e:?}");
        let e = edited("[design]", "[design").unwrap_err();
        assert!(matches!(e, DesignFileError::Syntax { .. }), "{e:?}");
        let e = DesignFile::load("/nonexistent/design.toml").unwrap_err();
        assert!(
            matches!(e, DesignFileError::Io { .. }) && e.to_string().starts_with("/nonexistent/design.toml")
        );
    }

    #[test]
    fn the_synthesis_rejecting_a_file_is_a_design_error() {
        // A valid positive T'd0 whose chain gain 1/T'd0 overflows: the runtime rejects it.
        let e = edited("t_d0 = 6.9", "t_d0 = 1e-320")
            .unwrap()
            .design()
            .unwrap_err();
        assert!(matches!(e, DesignFileError::Design { .. }), "{e:?}");
        assert!(message(&e).contains("the design fails"), "{e}");
    }

    /// Nothing panics on a damaged file: drop each line of each reference in turn.
    #[test]
    fn no_damaged_file_panics() {
        for r in REFERENCES {
            let lines: Vec<&str> = r.text.lines().collect();
            for k in 0..lines.len() {
                let text = [&lines[..k], &lines[k + 1..]].concat().join("\n");
                if let Ok(f) = DesignFile::parse(&text, r.path) {
                    let _ = f.design();
                }
            }
        }
    }
}
