//! What a decentralized controller may see: local measurements of its own machine only.

use super::components::Source;
use super::electrical::Electrical;
use super::state::MachineState;

/// Local measurements of one machine at time `t`. Everything here is measurable at the
/// generator: its own angle (w.r.t. the infinite bus, as in the paper), speed, electrical
/// powers and currents, terminal voltage and its own turbine. No other machine's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalMeasurement {
    /// Time (s).
    pub t: f64,
    /// `δ` (rad).
    pub delta: f64,
    /// `ω` (rad/s), relative speed.
    pub omega: f64,
    /// `P_e` (p.u.), (8).
    pub p_e: f64,
    /// `Q_e` (p.u.), (9).
    pub q_e: f64,
    /// `I_d` (p.u.), (10).
    pub i_d: f64,
    /// `I_q` (p.u.), (11).
    pub i_q: f64,
    /// `P_m` (p.u.): the paper's turbine state; on a library machine its governor's output
    /// (the shaft's mechanical power, `P_m0` when the run holds it), which the simulation
    /// fills in ([`LocalMeasurement::design_view`] alone leaves it NaN).
    pub p_m: f64,
    /// `X_e` (p.u.), valve opening; NaN on a library machine.
    pub x_e: f64,
    /// `V_t` (p.u.), (13).
    pub v_t: f64,
    /// `E'_q` (p.u.), the transient EMF: `V_t + j x'_d I` at the terminal, the state itself on
    /// the paper's machine.
    pub e_q_prime: f64,
}

impl LocalMeasurement {
    /// Assembles the measurement from a machine's state and electrical quantities.
    pub fn new(t: f64, s: &MachineState, el: &Electrical) -> Self {
        Self {
            t,
            delta: s.delta,
            omega: s.omega,
            p_e: el.p_e,
            q_e: el.q_e,
            i_d: el.i_d,
            i_q: el.i_q,
            p_m: s.p_m,
            x_e: s.x_e,
            v_t: el.v_t,
            e_q_prime: s.e_q_prime,
        }
    }

    /// What the one-axis design model would measure on a library machine: the design's
    /// transient EMF `E' = V + (r'_a + j x'_d) I` from the terminal voltage `V` and current
    /// `I` the library machine gives (its source behind its stator `r_a + j x`), then `δ`,
    /// `I_d`, `I_q`, `P_e`, `Q_e` in the frame of `E'`, (8)–(11) of the design model. At a
    /// steady state both models share (the same power flow) this is the design model's own
    /// measurement; in a transient it is the robustness test's honest input.
    ///
    /// In the machine's frame (`V e^{−jδ} = v_q − j v_d`, `I e^{−jδ} = I_q − j I_d`):
    /// `E' e^{−jδ} = (e_q + a I_q + b I_d) + j (b I_q − a I_d − e_d)` with `a = r'_a − r_a`,
    /// `b = x'_d − x`; its angle `φ` turns the currents into the design's frame.
    pub fn design_view(
        t: f64,
        source: Source,
        omega: f64,
        el: &Electrical,
        (r_a, x): (f64, f64),
        (r_design, x_design): (f64, f64),
    ) -> Self {
        let (a, b) = (r_design - r_a, x_design - x);
        let re = source.e_q + a * el.i_q + b * el.i_d;
        let im = b * el.i_q - a * el.i_d - source.e_d;
        let e_q_prime = re.hypot(im);
        let phi = im.atan2(re);
        let (s, c) = phi.sin_cos();
        let i_q = el.i_q * c - el.i_d * s;
        let i_d = el.i_d * c + el.i_q * s;
        Self {
            t,
            delta: source.delta + phi,
            omega,
            p_e: e_q_prime * i_q,
            q_e: e_q_prime * i_d,
            i_d,
            i_q,
            p_m: f64::NAN,
            x_e: f64::NAN,
            v_t: el.v_t,
            e_q_prime,
        }
    }
}
