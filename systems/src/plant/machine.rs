//! Generator data: the flux-decay machine (1)–(3), (6), the turbine and valve (4)–(5),
//! saturation (96)–(97) and the physical input limits. Table 1 of the paper.

use super::error::MachineError;
use super::limits::{FieldLimits, ValveLimits};
use super::network::BusId;
use super::saturation::Saturation;

/// One generator. Reactances in p.u. on the system base, time constants in s, inertia
/// constant `h` in s, `d` in p.u. (so that `ω' = −(D/2H) ω + …`, `ω` in rad/s).
#[derive(Debug, Clone, PartialEq)]
pub struct MachineData {
    pub name: String,
    /// Terminal (HV) bus; the internal node connects to it through `x'_d + x_T`.
    pub bus: BusId,
    /// `x_d`, direct-axis synchronous reactance.
    pub x_d: f64,
    /// `x'_d`, direct-axis transient reactance.
    pub x_d_prime: f64,
    /// `x_T`, step-up transformer reactance, `≥ 0`: 0 when the network models the
    /// transformer as a branch (an imported network). `x'_d + x_T > 0` since `x'_d > 0`.
    /// There is no armature resistance: the attachment is `j (x'_d + x_T)`.
    pub x_t: f64,
    /// `x_ad`, mutual (magnetising) reactance of Table 1. Informational: (1)–(13) do not
    /// use it.
    pub x_ad: Option<f64>,
    /// `T'd0`, direct-axis transient open-circuit time constant.
    pub t_d0: f64,
    /// `H`, inertia constant.
    pub h: f64,
    /// `D`, damping constant.
    pub d: f64,
    /// `T_m`, turbine time constant of (4).
    pub t_m: f64,
    /// `T_e`, valve servo time constant of (5).
    pub t_e: f64,
    /// `R`, speed regulation (droop) of (5).
    pub r: f64,
    /// `K_m`, turbine gain of (4).
    pub k_m: f64,
    /// `K_e`, valve gain of (5).
    pub k_e: f64,
    /// `k_c`, excitation amplifier gain of (7): `E_f = k_c u_f`.
    pub k_c: f64,
    /// Saturation (96)–(97); `None` is the unsaturated model (3).
    pub saturation: Option<Saturation>,
    pub field_limits: FieldLimits,
    pub valve_limits: ValveLimits,
}

impl MachineData {
    /// Internal-node-to-terminal-bus reactance `x'_d + x_T`.
    pub fn x_internal(&self) -> f64 {
        self.x_d_prime + self.x_t
    }

    /// Checks every parameter against its physical range.
    pub fn validate(&self) -> Result<(), MachineError> {
        let err = |parameter, value, problem| MachineError {
            machine: self.name.clone(),
            parameter,
            value,
            problem,
        };
        let positive = [
            ("x_d_prime", self.x_d_prime),
            ("t_d0", self.t_d0),
            ("h", self.h),
            ("t_m", self.t_m),
            ("t_e", self.t_e),
            ("r", self.r),
            ("k_m", self.k_m),
            ("k_c", self.k_c),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(err(name, v, "must be positive and finite"));
            }
        }
        let non_negative = [("x_t", self.x_t), ("d", self.d), ("k_e", self.k_e)];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(err(name, v, "must be non-negative and finite"));
            }
        }
        if !(self.x_d.is_finite() && self.x_d >= self.x_d_prime) {
            return Err(err("x_d", self.x_d, "must be finite and at least x'_d"));
        }
        if let Some(x_ad) = self.x_ad
            && !(x_ad.is_finite() && x_ad > 0.0)
        {
            return Err(err("x_ad", x_ad, "must be positive and finite"));
        }
        if !self.field_limits.is_valid() {
            return Err(err(
                "field_limits",
                self.field_limits.e_f_min,
                "field-voltage range must satisfy e_f_min < e_f_max",
            ));
        }
        if let Some(problem) = self.valve_limits.problem() {
            return Err(err("valve_limits", self.valve_limits.x_e_min, problem));
        }
        Ok(())
    }

    /// Saturation term `S(E'_q)` if saturation is present and enabled, else 0.
    pub fn saturation_value(&self, e_q_prime: f64, enabled: bool) -> f64 {
        match (&self.saturation, enabled) {
            (Some(s), true) => s.value(e_q_prime),
            _ => 0.0,
        }
    }
}
