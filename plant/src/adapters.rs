//! Adapters from laws in deviation coordinates to physical inputs: the inverse transform
//! (62) for the excitation loop, and `P_c = P_c0 + u` for the steam-valve loop.

use super::control::{FieldController, ValveController};
use super::init::MachineOperatingPoint;
use super::machine::MachineData;
use super::measurement::LocalMeasurement;

/// An excitation law `v_f(x)` in the coordinates `x = [δ − δ0, ω, P_e − P_m0]` of (33).
pub type ExcitationLaw = Box<dyn Fn(&[f64; 3]) -> f64 + Send + Sync>;

/// A steam-valve law `u(x)` in `x = [δ − δ0, ω, P_m − P_m0, X_e − X_e0]` of (63).
pub type ValveLaw = Box<dyn Fn(&[f64; 4]) -> f64 + Send + Sync>;

/// A linear law `g·x` (e.g. the printed (94): it is data, not a generated controller).
pub fn linear_excitation_law(gains: [f64; 3]) -> ExcitationLaw {
    Box::new(move |x: &[f64; 3]| gains[0] * x[0] + gains[1] * x[1] + gains[2] * x[2])
}

/// Below this `|k_c I_q|` the transform (62) has no finite value (e.g. a bolted fault at the
/// machine's terminal); the command is then ±∞ and the field limit decides.
const I_Q_FLOOR: f64 = 1e-12;

/// The inverse of the feedback transform, eq. (62) with the repaired signs (`docs/theory.md` §6):
///
/// `u_f = [v_f + P_m0 + (x_d − x'_d) I_q I_d + T'd0 Q_e ω] / (k_c I_q)`, `E_f = k_c u_f`.
///
/// With it (and without saturation) the electrical power obeys
/// `ΔP_e' = (1/T'd0)(v_f − ΔP_e) + γ_i`, eq. (16)/(33); see
/// [`excitation_interconnection`](super::interconnection::excitation_interconnection).
///
/// With [`cancelling_own_speed`](Self::cancelling_own_speed) the adapter also cancels the
/// machine's own-speed term `−E'_qi² B_ii ω_i` that (17) leaves in γ_i, with `B_ii` of the
/// design topology (the practical method, `docs/theory.md` §7): `v_f` is replaced by
/// `v_f + T'd0 E'_q² B_ii ω`, and then `ΔP_e' = (1/T'd0)(v_f − ΔP_e) + γ_i + E'_qi² B_ii ω_i`.
pub struct ExcitationAdapter {
    law: ExcitationLaw,
    delta0: f64,
    p_m0: f64,
    x_d_minus_x_d_prime: f64,
    t_d0: f64,
    k_c: f64,
    own_susceptance: Option<f64>,
}

impl ExcitationAdapter {
    pub fn new(law: ExcitationLaw, machine: &MachineData, op: &MachineOperatingPoint) -> Self {
        Self {
            law,
            delta0: op.delta0,
            p_m0: op.p_m0,
            x_d_minus_x_d_prime: machine.x_d - machine.x_d_prime,
            t_d0: machine.t_d0,
            k_c: machine.k_c,
            own_susceptance: None,
        }
    }

    /// Also cancels the own-speed term `−E'_q² B_ii ω` with the design topology's driving-point
    /// susceptance `b_ii` (p.u., negative for an inductive network).
    pub fn cancelling_own_speed(mut self, b_ii: f64) -> Self {
        self.own_susceptance = Some(b_ii);
        self
    }

    /// The part of `v_f` that cancels the own-speed term at this measurement (0 without).
    pub fn own_speed_term(&self, m: &LocalMeasurement) -> f64 {
        self.own_susceptance
            .map_or(0.0, |b| own_speed_term(self.t_d0, b, m.e_q_prime, m.omega))
    }

    /// `x = [δ − δ0, ω, P_e − P_m0]`.
    pub fn deviation(&self, m: &LocalMeasurement) -> [f64; 3] {
        [m.delta - self.delta0, m.omega, m.p_e - self.p_m0]
    }

    /// `u_f` of (62) for a given `v_f`.
    pub fn u_f(&self, m: &LocalMeasurement, v_f: f64) -> f64 {
        let numerator =
            v_f + self.p_m0 + self.x_d_minus_x_d_prime * m.i_q * m.i_d + self.t_d0 * m.q_e * m.omega;
        let denominator = self.k_c * m.i_q;
        if denominator.abs() < I_Q_FLOOR {
            if numerator == 0.0 {
                0.0
            } else {
                numerator.signum() * f64::INFINITY
            }
        } else {
            numerator / denominator
        }
    }

    /// The law's `v_f` at this measurement.
    pub fn v_f(&self, m: &LocalMeasurement) -> f64 {
        (self.law)(&self.deviation(m))
    }
}

impl FieldController for ExcitationAdapter {
    fn field_voltage(&self, m: &LocalMeasurement) -> f64 {
        self.k_c * self.u_f(m, self.v_f(m) + self.own_speed_term(m))
    }
}

/// `T'd0 E'_q² B_ii ω`: what the practical method adds to `v_f` so that the own-speed term
/// `−E'_q² B_ii ω` of γ_i (16) cancels (`docs/theory.md` §7).
pub fn own_speed_term(t_d0: f64, b_ii: f64, e_q_prime: f64, omega: f64) -> f64 {
    t_d0 * e_q_prime * e_q_prime * b_ii * omega
}

/// A field law shifted by a constant: `E_f = law(m) + offset`. On a library machine the law
/// designed on the one-axis model gives, at the steady state, the design model's field
/// voltage `E_q0`, not the detailed machine's `E_fd0` (another saturation, other reactances);
/// the offset `E_fd0 − law(m0)`, fixed at the steady state the way an exciter's `V_ref` is,
/// makes the steady state an equilibrium of the closed loop, and changes nothing else.
pub struct OffsetField {
    pub law: Box<dyn FieldController>,
    pub offset: f64,
}

impl FieldController for OffsetField {
    fn field_voltage(&self, m: &LocalMeasurement) -> f64 {
        self.law.field_voltage(m) + self.offset
    }
}

/// `P_c = P_c0 + u(x)`, `x = [δ − δ0, ω, P_m − P_m0, X_e − X_e0]` (docs/theory.md §4).
pub struct ValveAdapter {
    law: ValveLaw,
    delta0: f64,
    p_m0: f64,
    x_e0: f64,
    p_c0: f64,
}

impl ValveAdapter {
    pub fn new(law: ValveLaw, op: &MachineOperatingPoint) -> Self {
        Self {
            law,
            delta0: op.delta0,
            p_m0: op.p_m0,
            x_e0: op.x_e0,
            p_c0: op.p_c0,
        }
    }

    /// `x = [δ − δ0, ω, P_m − P_m0, X_e − X_e0]`.
    pub fn deviation(&self, m: &LocalMeasurement) -> [f64; 4] {
        [
            m.delta - self.delta0,
            m.omega,
            m.p_m - self.p_m0,
            m.x_e - self.x_e0,
        ]
    }
}

impl ValveController for ValveAdapter {
    fn valve_command(&self, m: &LocalMeasurement) -> f64 {
        self.p_c0 + (self.law)(&self.deviation(m))
    }
}
