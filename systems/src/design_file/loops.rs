//! The control loops a design file can name, and the Table-1 row they read.

use super::*;
use crate::plant::{MachineData, MachineMetrics};

/// The control loop of a design (and of the scenarios that run it): which input the generated
/// law drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlLoop {
    /// The field voltage, model (33) (Section 4.1).
    Excitation,
    /// The steam valve, model (63) (Section 4.2).
    SteamValve,
    /// The steam valve in accelerating-power coordinates (`docs/theory.md` §9): model (63)
    /// with `P_a = P_m − P_e` for `ΔP_m`, the practical method's valve loop.
    SteamValveAccel,
}

impl ControlLoop {
    /// Time a machine spent on this loop's input limit (s): the field-voltage limits for the
    /// excitation loop, the valve stops for the steam valve.
    pub fn time_on_input_limit(self, m: &MachineMetrics) -> f64 {
        match self.drives_valve() {
            false => m.time_on_field_limit,
            true => m.time_on_valve_position_limit,
        }
    }

    /// Whether the loop drives the steam valve (the governor's load reference).
    pub fn drives_valve(self) -> bool {
        matches!(self, ControlLoop::SteamValve | ControlLoop::SteamValveAccel)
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

impl From<&MachineData> for Table1 {
    /// The Table-1 row of a plant machine: the one mapping between the plant's machine data
    /// and a design's model parameters ([`LoopModel::params`]).
    fn from(m: &MachineData) -> Self {
        Table1 {
            x_d: Some(m.x_d),
            x_d_prime: Some(m.x_d_prime),
            x_t: Some(m.x_t),
            x_ad: m.x_ad,
            t_d0: Some(m.t_d0),
            h: Some(m.h),
            d: Some(m.d),
            t_m: Some(m.t_m),
            t_e: Some(m.t_e),
            r: Some(m.r),
            k_m: Some(m.k_m),
            k_e: Some(m.k_e),
            k_c: Some(m.k_c),
        }
    }
}

/// `value` or the missing column's name.
pub(super) fn need(value: Option<f64>, column: &'static str) -> Result<f64, &'static str> {
    value.ok_or(column)
}

/// A control loop a design file can name: a model declared with `backstepping!` and how its
/// parameters and bounds come out of a file. Adding a loop: implement this, add a variant to
/// [`ControlLoop`], [`DerivedLaw`] and the matches of this module.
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

impl LoopModel for SteamValveAccel {
    const NAME: &'static str = "steam_valve_accel";
    const LOOP: ControlLoop = ControlLoop::SteamValveAccel;
    const COLUMNS: &'static [&'static str] = SteamValve::COLUMNS;
    fn params(row: &Table1, omega0: f64) -> Result<SteamValveAccelParams, &'static str> {
        let p = SteamValve::params(row, omega0)?;
        Ok(SteamValveAccelParams {
            h: p.h,
            damping: p.damping,
            omega0: p.omega0,
            t_m: p.t_m,
            k_m: p.k_m,
        })
    }
    fn bounds(coefficient: impl Fn(&str) -> Vec<f64>) -> SteamValveAccelBounds {
        SteamValveAccelBounds {
            h_sin: coefficient("h_sin"),
            h_lin: coefficient("h_lin"),
        }
    }
}

/// The loops a file may name.
pub(super) const LOOPS: [(&str, ControlLoop); 3] = [
    (Excitation::NAME, ControlLoop::Excitation),
    (SteamValve::NAME, ControlLoop::SteamValve),
    (SteamValveAccel::NAME, ControlLoop::SteamValveAccel),
];

/// The loop a file, a scenario or a command line names, if it is one.
pub fn loop_from_name(name: &str) -> Option<ControlLoop> {
    LOOPS.iter().find(|(n, _)| *n == name).map(|&(_, l)| l)
}

/// The loops' names, quoted, for an error message: `"excitation", "steam_valve" or …`.
pub fn loop_names() -> String {
    let quoted: Vec<String> = LOOPS.iter().map(|(n, _)| format!("\"{n}\"")).collect();
    match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// The name of a loop in a design file.
pub fn loop_name(control_loop: ControlLoop) -> &'static str {
    match control_loop {
        ControlLoop::Excitation => Excitation::NAME,
        ControlLoop::SteamValve => SteamValve::NAME,
        ControlLoop::SteamValveAccel => SteamValveAccel::NAME,
    }
}

/// The structure of a loop's model, fixed by its `backstepping!` declaration.
pub fn loop_info(control_loop: ControlLoop) -> &'static ModelInfo {
    match control_loop {
        ControlLoop::Excitation => &Excitation::INFO,
        ControlLoop::SteamValve => &SteamValve::INFO,
        ControlLoop::SteamValveAccel => &SteamValveAccel::INFO,
    }
}
