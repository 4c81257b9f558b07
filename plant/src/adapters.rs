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
    governor_p_m0: Option<f64>,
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
            governor_p_m0: None,
        }
    }

    /// Follows the machine's governor (`docs/theory.md` §8): the power reference `P_m0` of
    /// (33) becomes `P_ref = P_m0 + (P_m − P_m,gov0)`, with the measured mechanical power
    /// `P_m` and its steady value `p_m_gov0`, in the law's `x_3 = P_e − P_ref` and in (62).
    /// Without it a law that holds `P_e = P_m0` fights the governor's droop.
    pub fn following_governor(mut self, p_m_gov0: f64) -> Self {
        self.governor_p_m0 = Some(p_m_gov0);
        self
    }

    /// The power reference: `P_m0`, or with a governor followed `P_m0 + (P_m − P_m,gov0)`.
    fn p_ref(&self, m: &LocalMeasurement) -> f64 {
        match self.governor_p_m0 {
            Some(p0) if m.p_m.is_finite() => self.p_m0 + (m.p_m - p0),
            _ => self.p_m0,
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

    /// `x = [δ − δ0, ω, P_e − P_ref]` (`P_ref = P_m0` unless the governor is followed).
    pub fn deviation(&self, m: &LocalMeasurement) -> [f64; 3] {
        [m.delta - self.delta0, m.omega, m.p_e - self.p_ref(m)]
    }

    /// `u_f` of (62) for a given `v_f`.
    pub fn u_f(&self, m: &LocalMeasurement, v_f: f64) -> f64 {
        let numerator =
            v_f + self.p_ref(m) + self.x_d_minus_x_d_prime * m.i_q * m.i_d + self.t_d0 * m.q_e * m.omega;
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
    fn field_voltage(&self, m: &LocalMeasurement, _z: &[f64]) -> f64 {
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
    fn field_voltage(&self, m: &LocalMeasurement, z: &[f64]) -> f64 {
        self.law.field_voltage(m, z) + self.offset
    }

    fn n_states(&self) -> usize {
        self.law.n_states()
    }

    fn state_names(&self) -> Vec<&'static str> {
        self.law.state_names()
    }

    fn initial_states(&self, m: &LocalMeasurement, z: &mut [f64]) {
        self.law.initial_states(m, z);
    }

    fn state_derivatives(&self, m: &LocalMeasurement, z: &[f64], dz: &mut [f64]) {
        self.law.state_derivatives(m, z, dz);
    }
}

/// A voltage loop around a law that regulates the rotor angle (`docs/theory.md` §8).
///
/// The excitation laws of (49) drive `x = [δ − δ0, ω, P_e − P_m0]` to zero: after a change of
/// topology they hold the prefault angle and power, and the terminal voltage goes wherever
/// the new network puts it. This wrapper moves the angle reference by a PI law of the voltage
/// error `e = V_t − V_ref`:
///
/// `ζ' = e / (T_V S)`, `δ_ref = δ0 + sat(ζ + e / S)`, `sat` to `±ζ_max`,
///
/// with `S = −∂V_t/∂δ|_{P_e}` the machine's own sensitivity (p.u. per rad). If the inner loop
/// were instant and the rest of the network stood still, `e = e0 − S (δ_ref − δ0)`: the
/// proportional part then removes half of a voltage step at once, and the integral the rest
/// with the time constant `2 T_V`. An equilibrium of the closed loop has `V_t = V_ref`,
/// `ω = 0`, `P_e = P_m0`: the equilibrium an AVR gives. A higher `V_t` asks for a larger
/// angle at the same power, hence a lower E'_q. The law itself is unchanged: it sees the
/// angle `δ − (δ_ref − δ0)`. While the reference is on its bound `±ζ_max` the integrator
/// tracks the bound: `ζ' = (sat(ζ + e/S) − ζ)/T_V`, which is `e/(T_V S)` off the bound and
/// `(±ζ_max − ζ)/T_V` on it (back-calculation: ζ never winds up past the bound), which keeps
/// the reference within the region the law was designed for.
///
/// With a reactive droop `X_c`, the error is `e = V_t − V_ref + X_c (Q_e − Q_ref)`, an AVR's
/// droop compensation (IEEE 421.5 writes it with `X_C = −X_c`): two machines on one bus see one
/// voltage, and
/// without it their two integrators leave the split of reactive power between them free (a
/// zero eigenvalue, `docs/theory.md` §8). With it an equilibrium has `X_c ΔQ_e` equal on both,
/// which fixes the split. `Q_ref` is the steady state's `Q_e`, so the steady state stays an
/// equilibrium.
///
/// `range` and `time_constant` must be positive, `reactive_droop` at least 0 and the other
/// numbers finite (`systems::controllers::with_voltage_loop` checks them).
pub struct VoltageTrim {
    pub law: Box<dyn FieldController>,
    /// `V_ref` (p.u.): the terminal voltage of the steady state.
    pub v_ref: f64,
    /// `X_c` (p.u. of voltage per p.u. of reactive power, system base): 0 for none.
    pub reactive_droop: f64,
    /// `Q_ref` (p.u.): the steady state's `Q_e`.
    pub q_ref: f64,
    /// `1 / S` (rad per p.u.).
    pub inverse_sensitivity: f64,
    /// `T_V` (s).
    pub time_constant: f64,
    /// `ζ_max` (rad).
    pub range: f64,
}

impl VoltageTrim {
    /// `e = V_t − V_ref + X_c (Q_e − Q_ref)`. Without a droop the reactive power does not
    /// enter at all (a NaN `Q_e` stays out).
    fn error(&self, m: &LocalMeasurement) -> f64 {
        let droop = match self.reactive_droop {
            0.0 => 0.0,
            x_c => x_c * (m.q_e - self.q_ref),
        };
        m.v_t - self.v_ref + droop
    }

    /// `ζ + e / S`, before the bound.
    fn demand(&self, m: &LocalMeasurement, z: &[f64]) -> f64 {
        z[0] + self.inverse_sensitivity * self.error(m)
    }

    /// `δ_ref − δ0 = sat(ζ + e / S)` (`max`/`min`, not `clamp`: no panic on a bad range).
    fn shift(&self, m: &LocalMeasurement, z: &[f64]) -> f64 {
        self.demand(m, z).max(-self.range).min(self.range)
    }

    /// The measurement with the angle taken from the reference moved by `shift`.
    fn shifted(m: &LocalMeasurement, shift: f64) -> LocalMeasurement {
        LocalMeasurement {
            delta: m.delta - shift,
            ..*m
        }
    }
}

impl FieldController for VoltageTrim {
    fn field_voltage(&self, m: &LocalMeasurement, z: &[f64]) -> f64 {
        self.law
            .field_voltage(&Self::shifted(m, self.shift(m, z)), &z[1..])
    }

    fn n_states(&self) -> usize {
        1 + self.law.n_states()
    }

    fn state_names(&self) -> Vec<&'static str> {
        let mut names = vec!["zeta"];
        names.extend(self.law.state_names());
        names
    }

    fn initial_states(&self, m: &LocalMeasurement, z: &mut [f64]) {
        z[0] = 0.0;
        let shifted = Self::shifted(m, self.shift(m, z));
        self.law.initial_states(&shifted, &mut z[1..]);
    }

    fn state_derivatives(&self, m: &LocalMeasurement, z: &[f64], dz: &mut [f64]) {
        // Back-calculation, `ζ' = (e/S + sat(ζ + e/S) − (ζ + e/S))/T_V`: the derivative stays
        // continuous, which a switch to ζ' = 0 on the bound would not be (the solver then
        // creeps along the switching surface: a 10 s run took 1–9 s in place of 20 ms).
        let shift = self.shift(m, z);
        dz[0] = (shift - z[0]) / self.time_constant;
        self.law
            .state_derivatives(&Self::shifted(m, shift), &z[1..], &mut dz[1..]);
    }
}

/// A frequency-following reference around a field law (`docs/theory.md` §8, "A frequency
/// reference that follows the system").
///
/// The laws measure `δ − δ0` and `ω` in the frame that turns at the nominal frequency. Next to
/// an infinite bus the system's frequency is nominal at every equilibrium, and that frame is
/// the right one. Without one, the governors' droop leaves the system at another frequency
/// after a change of load or topology. Every machine then runs at `ω_s ≠ 0`, its angle grows as
/// `ω_s t`, and the law reads that as its own error. This wrapper measures both against a
/// reference that follows the machine's own speed slowly:
///
/// `ω_r' = (ω − ω_r) / T_f`,  `θ' = ω_r`;  the law sees `δ − θ` and `ω − ω_r`,
///
/// a first-order lag of time constant `T_f` (the washout of a power system stabilizer's speed
/// input) and its integral. With `δ' = ω`, `(δ − θ)' = T_f ω_r'`: the law's angle is
/// `δ(0) + T_f (ω_r − ω(0))`, its prefault angle plus `T_f` times the lagged speed, and no
/// longer grows with the system's angle. At an equilibrium off nominal (`ω_r = ω = ω_s`) the law
/// sees no speed error and the constant angle error `T_f ω_s`, which a voltage loop around it
/// absorbs. Over a swing, which is much faster than `T_f`, the reference barely moves and the law
/// acts as designed. The states start at `ω_r = ω` and `θ = 0`; `δ − θ − T_f ω_r` is conserved,
/// one zero eigenvalue per machine.
pub struct FrequencyFollowing {
    pub law: Box<dyn FieldController>,
    /// `T_f` (s), positive.
    pub time_constant: f64,
}

impl FrequencyFollowing {
    /// The measurement against the reference `z = [ω_r, θ]`.
    fn relative(m: &LocalMeasurement, z: &[f64]) -> LocalMeasurement {
        LocalMeasurement {
            delta: m.delta - z[1],
            omega: m.omega - z[0],
            ..*m
        }
    }
}

impl FieldController for FrequencyFollowing {
    fn field_voltage(&self, m: &LocalMeasurement, z: &[f64]) -> f64 {
        self.law.field_voltage(&Self::relative(m, z), &z[2..])
    }

    fn n_states(&self) -> usize {
        2 + self.law.n_states()
    }

    fn state_names(&self) -> Vec<&'static str> {
        let mut names = vec!["omega_ref", "theta_ref"];
        names.extend(self.law.state_names());
        names
    }

    fn initial_states(&self, m: &LocalMeasurement, z: &mut [f64]) {
        z[0] = m.omega;
        z[1] = 0.0;
        let relative = Self::relative(m, z);
        self.law.initial_states(&relative, &mut z[2..]);
    }

    fn state_derivatives(&self, m: &LocalMeasurement, z: &[f64], dz: &mut [f64]) {
        dz[0] = (m.omega - z[0]) / self.time_constant;
        dz[1] = z[0];
        self.law
            .state_derivatives(&Self::relative(m, z), &z[2..], &mut dz[2..]);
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

/// A valve-opening law `x_e*(x)` in accelerating-power coordinates
/// `x = [δ − δ0, ω, P_m − P_e]` (docs/theory.md §9).
pub type OpeningLaw = Box<dyn Fn(&[f64; 3]) -> f64 + Send + Sync>;

/// The steam-valve loop in accelerating-power coordinates (docs/theory.md §9): the law gives
/// the valve opening `x_e*`, and the valve stage makes the governor's servo (5) a first-order
/// lag of time constant `T_f` toward it,
///
/// ```text
/// x_e*  = law(δ − δ0, ω, P_m − P_e) + (P_e − P_m0)/K_m − (T_m/K_m)(Q_e + E'_q² B_ii) ω
/// P_c   = P_c0 + ΔX_e + K_e ω/(R ω0) + (T_e/T_f)(x_e* − ΔX_e)     ⇒   ΔX_e' = (x_e* − ΔX_e)/T_f
/// ```
///
/// The last two terms of `x_e*` cancel what is local in the accelerating power's rate, the
/// electrical power's deviation over `T_m` and the own-speed part of `P_e'` (with the design
/// topology's `B_ii`); they are present only with [`cancelling_own_speed`](Self::cancelling_own_speed).
pub struct AcceleratingValveAdapter {
    law: OpeningLaw,
    delta0: f64,
    p_m0: f64,
    x_e0: f64,
    p_c0: f64,
    k_m: f64,
    /// `T_m/K_m`, `K_e/(R ω0)` and `T_e/T_f`, fixed at construction: the command is on the
    /// right-hand side's path.
    t_m_over_k_m: f64,
    droop: f64,
    speedup: f64,
    own_susceptance: Option<f64>,
}

impl AcceleratingValveAdapter {
    /// The law on `machine` at its steady state `op`, the valve driven as a lag of `valve_lag`
    /// (s); `omega0` is the plant's synchronous speed (rad/s).
    pub fn new(
        law: OpeningLaw,
        machine: &MachineData,
        op: &MachineOperatingPoint,
        omega0: f64,
        valve_lag: f64,
    ) -> Self {
        Self {
            law,
            delta0: op.delta0,
            p_m0: op.p_m0,
            x_e0: op.x_e0,
            p_c0: op.p_c0,
            k_m: machine.k_m,
            t_m_over_k_m: machine.t_m / machine.k_m,
            droop: machine.k_e / (machine.r * omega0),
            speedup: machine.t_e / valve_lag,
            own_susceptance: None,
        }
    }

    /// Also cancels the local parts of the accelerating power's rate, with the design
    /// topology's driving-point susceptance `b_ii` (p.u.).
    pub fn cancelling_own_speed(mut self, b_ii: f64) -> Self {
        self.own_susceptance = Some(b_ii);
        self
    }

    /// `x = [δ − δ0, ω, P_m − P_e]`.
    pub fn deviation(&self, m: &LocalMeasurement) -> [f64; 3] {
        [m.delta - self.delta0, m.omega, m.p_m - m.p_e]
    }

    /// The opening `x_e*` the valve is driven toward (deviation from `X_e0`).
    pub fn opening(&self, m: &LocalMeasurement) -> f64 {
        let local = self.own_susceptance.map_or(0.0, |b| {
            (m.p_e - self.p_m0) / self.k_m
                - self.t_m_over_k_m * (m.q_e + m.e_q_prime * m.e_q_prime * b) * m.omega
        });
        (self.law)(&self.deviation(m)) + local
    }
}

impl ValveController for AcceleratingValveAdapter {
    fn valve_command(&self, m: &LocalMeasurement) -> f64 {
        let opened = m.x_e - self.x_e0;
        self.p_c0 + opened + self.droop * m.omega + self.speedup * (self.opening(m) - opened)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A law that returns the angle it sees, so the tests read the moved reference off it.
    struct Angle;

    impl FieldController for Angle {
        fn field_voltage(&self, m: &LocalMeasurement, _z: &[f64]) -> f64 {
            m.delta
        }
    }

    fn trim() -> VoltageTrim {
        VoltageTrim {
            law: Box::new(Angle),
            v_ref: 1.05,
            reactive_droop: 0.0,
            q_ref: 0.2,
            inverse_sensitivity: 2.0,
            time_constant: 0.2,
            range: 0.3,
        }
    }

    fn at(v_t: f64) -> LocalMeasurement {
        LocalMeasurement {
            t: 0.0,
            delta: 0.5,
            omega: 0.0,
            p_e: 1.0,
            q_e: 0.2,
            i_d: 0.3,
            i_q: 0.9,
            p_m: f64::NAN,
            x_e: f64::NAN,
            v_t,
            e_q_prime: 1.1,
        }
    }

    /// At the set point with ζ = 0 the loop changes nothing: the law's own command, and
    /// `ζ' = 0`, so the steady state stays an equilibrium.
    #[test]
    fn the_voltage_loop_leaves_the_steady_state_alone() {
        let (t, mut z, mut dz) = (trim(), [f64::NAN], [f64::NAN]);
        t.initial_states(&at(1.05), &mut z);
        assert_eq!(z, [0.0]);
        assert_eq!(t.field_voltage(&at(1.05), &z), 0.5);
        t.state_derivatives(&at(1.05), &z, &mut dz);
        assert_eq!(dz, [0.0]);
        assert_eq!((t.n_states(), t.state_names()), (1, vec!["zeta"]));
    }

    /// A voltage 0.01 p.u. high moves the reference up by `e/S + ζ` (the law sees a smaller
    /// angle), `ζ' = e/(T_V S)`; at the range the reference saturates and the integrator stops
    /// pushing outward, but comes back at once. A voltage dip that saturates the reference by
    /// its proportional part alone (a fault) takes ζ to the bound, not past it.
    #[test]
    fn the_voltage_loop_is_a_pi_law_of_the_voltage_error_with_a_bounded_reference() {
        let t = trim();
        let (e, mut dz) = (0.01, [0.0]);
        let seen = t.field_voltage(&at(1.05 + e), &[0.1]);
        assert!((seen - (0.5 - 0.1 - 2.0 * e)).abs() < 1e-15, "{seen}");
        t.state_derivatives(&at(1.05 + e), &[0.1], &mut dz);
        assert!((dz[0] - 2.0 * e / 0.2).abs() < 1e-15, "{dz:?}");
        assert_eq!(t.field_voltage(&at(1.5), &[0.1]), 0.5 - 0.3);
        // On the bound, ζ tracks it: ζ' = (ζ_max − ζ)/T_V, 0 at ζ = ζ_max, inward beyond.
        t.state_derivatives(&at(1.05 + e), &[0.3], &mut dz);
        assert_eq!(dz, [0.0]);
        t.state_derivatives(&at(1.05 + e), &[0.4], &mut dz);
        assert!((dz[0] - (0.3 - 0.4) / 0.2).abs() < 1e-12, "{dz:?}");
        t.state_derivatives(&at(1.05 - e), &[0.3], &mut dz);
        assert!(dz[0] < 0.0);
        // A dip that saturates the reference by e/S alone: ζ heads for the bound, not past it.
        t.state_derivatives(&at(0.5), &[0.0], &mut dz);
        assert!((dz[0] - (-0.3 / 0.2)).abs() < 1e-12, "{dz:?}");
        t.state_derivatives(&at(0.5), &[-0.3], &mut dz);
        assert!(dz[0].abs() < 1e-12, "{dz:?}");
        assert_eq!(t.field_voltage(&at(0.5), &[0.0]), 0.5 + 0.3);
    }

    /// With a reactive droop the error is `V_t − V_ref + X_c (Q_e − Q_ref)`: more reactive
    /// power reads as a higher voltage, and at `Q_e = Q_ref` nothing changes.
    #[test]
    fn a_reactive_droop_adds_the_reactive_power_to_the_voltage_error() {
        let t = VoltageTrim {
            reactive_droop: 0.05,
            ..trim()
        };
        let (mut z, mut dz) = ([f64::NAN], [0.0]);
        t.initial_states(&at(1.05), &mut z);
        t.state_derivatives(&at(1.05), &z, &mut dz);
        assert_eq!((z, dz), ([0.0], [0.0]));
        let more = LocalMeasurement { q_e: 0.4, ..at(1.05) };
        t.state_derivatives(&more, &[0.0], &mut dz);
        assert!((dz[0] - 2.0 * 0.05 * 0.2 / 0.2).abs() < 1e-15, "{dz:?}");
        // The same as a voltage X_c ΔQ higher without the droop.
        let mut plain = [0.0];
        trim().state_derivatives(&at(1.05 + 0.05 * 0.2), &[0.0], &mut plain);
        assert!((plain[0] - dz[0]).abs() < 1e-12, "{plain:?} {dz:?}");
    }

    /// The frequency-following reference leaves the steady state alone, makes the law see a
    /// machine that runs steadily off the nominal frequency with no speed error and a constant
    /// angle (`ω = ω_r`, `δ − θ = δ(0) + T_f ω_s`), and moves only at `1/T_f` under a swing.
    #[test]
    fn a_frequency_following_reference_sees_a_steady_frequency_offset_as_rest() {
        struct Speed;
        impl FieldController for Speed {
            fn field_voltage(&self, m: &LocalMeasurement, _z: &[f64]) -> f64 {
                m.omega
            }
        }
        let f = FrequencyFollowing {
            law: Box::new(trim()),
            time_constant: 10.0,
        };
        assert_eq!(f.state_names(), vec!["omega_ref", "theta_ref", "zeta"]);
        let (mut z, mut dz) = ([f64::NAN; 3], [f64::NAN; 3]);
        f.initial_states(&at(1.05), &mut z);
        assert_eq!(z, [0.0, 0.0, 0.0]);
        assert_eq!(f.field_voltage(&at(1.05), &z), 0.5);
        f.state_derivatives(&at(1.05), &z, &mut dz);
        assert_eq!(dz, [0.0, 0.0, 0.0]);
        // Running at ω_s = 0.01 rad/s with the reference caught up, from the start above: the
        // conserved `δ − θ − T_f ω_r` puts θ at δ − 0.5 − T_f ω_s. The law sees its prefault
        // angle plus T_f ω_s, constant, and only θ moves (with the system's angle).
        let off = LocalMeasurement {
            omega: 0.01,
            delta: 0.5 + 1.0,
            ..at(1.05)
        };
        let z = [0.01, 1.0 - 10.0 * 0.01, 0.0];
        assert!((f.field_voltage(&off, &z) - (0.5 + 10.0 * 0.01)).abs() < 1e-15);
        f.state_derivatives(&off, &z, &mut dz);
        assert_eq!(dz[0], 0.0);
        assert_eq!(dz[1], 0.01);
        // A swing: ω_r follows at 1/T_f, and the law sees the speed less its reference.
        let g = FrequencyFollowing {
            law: Box::new(Speed),
            time_constant: 10.0,
        };
        let swing = LocalMeasurement {
            omega: 2.0,
            ..at(1.05)
        };
        g.state_derivatives(&swing, &[0.0, 0.0], &mut dz[..2]);
        assert_eq!(dz[..2], [0.2, 0.0]);
        assert_eq!(g.field_voltage(&swing, &[0.5, 0.0]), 1.5);
    }

    /// Following the governor moves the power reference by the governor's change of `P_m`, in
    /// the law's `x_3` and in (62) alike; a measurement without `P_m` (NaN) keeps `P_m0`.
    #[test]
    fn an_adapter_that_follows_the_governor_moves_its_power_reference_with_it() {
        let machine = MachineData {
            name: "m".into(),
            bus: crate::BusId(0),
            x_d: 1.8,
            x_d_prime: 0.3,
            x_t: 0.0,
            r_a: 0.0,
            x_ad: None,
            t_d0: 5.0,
            h: 4.0,
            d: 2.0,
            t_m: 0.3,
            t_e: 0.1,
            r: 0.05,
            k_m: 1.0,
            k_e: 1.0,
            k_c: 1.0,
            saturation: None,
            field_limits: crate::FieldLimits::default(),
            valve_limits: crate::ValveLimits::default(),
        };
        let op = MachineOperatingPoint {
            delta0: 0.5,
            e_q_prime0: 1.1,
            e_q0: 1.6,
            e_f0: 1.6,
            p_m0: 0.9,
            p_e0: 0.9,
            q_e0: 0.2,
            i_d0: 0.3,
            i_q0: 0.9,
            v_t0: 1.05,
            x_e0: 0.9,
            p_c0: 0.9,
            v_ref: None,
            p_ref: None,
        };
        let plain = ExcitationAdapter::new(linear_excitation_law([0.0, 0.0, -1.0]), &machine, &op);
        let following = ExcitationAdapter::new(linear_excitation_law([0.0, 0.0, -1.0]), &machine, &op)
            .following_governor(0.8);
        let mut m = at(1.05);
        m.p_m = 0.85;
        assert_eq!(plain.deviation(&m)[2], 1.0 - 0.9);
        assert!((following.deviation(&m)[2] - (1.0 - 0.95)).abs() < 1e-15);
        // v_f = −x_3, and (62)'s numerator holds P_ref: u_f moves by the reference twice.
        let du = following.u_f(&m, following.v_f(&m)) - plain.u_f(&m, plain.v_f(&m));
        assert!((du - 2.0 * 0.05 / (machine.k_c * m.i_q)).abs() < 1e-12, "{du}");
        m.p_m = f64::NAN;
        assert_eq!(following.deviation(&m), plain.deviation(&m));
    }

    /// An offset law forwards its inner law's states.
    #[test]
    fn an_offset_law_forwards_the_states_of_the_law_it_shifts() {
        let o = OffsetField {
            law: Box::new(trim()),
            offset: 1.0,
        };
        assert_eq!(o.n_states(), 1);
        assert_eq!(o.field_voltage(&at(1.05), &[0.0]), 1.5);
        let mut dz = [0.0];
        o.state_derivatives(&at(1.06), &[0.0], &mut dz);
        assert!(dz[0] > 0.0);
    }
}
