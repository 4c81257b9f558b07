//! IEEET1: the 1968 IEEE type 1 excitation system (IEEE Committee Report, "Computer
//! representation of excitation systems", 1968) of the PSS/E model library: a DC commutator
//! exciter under a continuously acting regulator, the IEEEX1 loop **without its lead-lag**,
//! constant regulator limits. The loop, its saturation, PSS/E's automatic KE and VRMAX are
//! [`super::dc`]'s.
//!
//! ```text
//!                                   V_s
//!                                    │+
//! V_t ─►[1/(1+sTR)]─ v_c ─(−)──────►(Σ)◄──(+)── V_ref
//!                                    │(−) v_f
//!                                    ▼
//!                              u ─►[KA/(1+sTA)]─ v_r ─►(Σ)─►[1/(sTE)]─┬─ e = E_fd
//!                                 VRMIN ≤ · ≤ VRMAX   (−)│             │
//!                                 (non-windup)           └── V_FE ◄────┤
//!       v_f ◄──[sKF/(1+sTF)]◄──────────────────────────────────────────┘
//! ```
//!
//! - `TR v_c' = V_t − v_c`; `u = V_ref + V_s − v_c − v_f`;
//! - `TA v_r' = KA u − v_r`, non-windup in `[VRMIN, VRMAX]`;
//! - `TE e' = v_r − (KE + SE(e))·e`, `SE` PSS/E's quadratic through `(E1, SE(E1))`,
//!   `(E2, SE(E2))`;
//! - `v_f = (KF/TF)(e − x_f)`, `TF x_f' = e − x_f`; `E_fd = e`.
//!
//! States `v_c, v_r, e_fd, rate_feedback, k_e`. Bypasses `TR = 0`, `TA = 0`; `KF = 0` removes
//! the feedback. Refused: `KA ≤ 0`, `TE ≤ 0`, `TF = 0` with `KF ≠ 0`, `VRMAX ≤ VRMIN`,
//! saturation points no curve passes through. Initialization: `V_R0 = (KE + SE(E_fd0))·E_fd0`
//! in `[VRMIN, VRMAX]`, `V_ref = V_t0 + V_R0/KA`.
//!
//! # PSS/E, IEEE and ANDES
//! - The 1968 report draws the amplifier's limits on its output without distinguishing windup;
//!   PSS/E, ANDES (`LagAntiWindup`, `andes/models/exciter/ieeet1.py:140-146`) and OpenIPSL's
//!   PSS/E IEEET1 implement them **non-windup**, as here.
//! - **VRMAX = 0**: PSS/E's ceiling `(KE + SE(E2))·E2` (or `SE(E2)·E2`), `VRMIN = −VRMAX`;
//!   ANDES: no upper limit, `VRMAX + 999` (`ieeet1.py:92-97`), VRMIN kept.
//! - **KE = 0**: PSS/E's `KE = VRMAX/(10·E_fd0) − SE(E_fd0)`; ANDES literal
//!   (`ieeet1.py:103-115`).
//! - `Switch` is not used (PSS/E, ANDES "switch unused in PSS/E", PowerWorld "not used").
//!
//! None of the published files here has an IEEET1; `data/networks/psse/kundur/kundur_ieeet1.dyr`
//! puts typical ones on Kundur's machines, and `tests/test_reference_andes_standard.rs` compares
//! them with ANDES. [`Ieeet1::andes`] gives ANDES's reading.

use std::path::Path;

use grid::GridError;
use grid::dyr::Record;
use grid::dyr::schema::*;

use super::dc::{DcExciter, LimitScaling, ZeroKe, ZeroVrmax};
use crate::components::Bases;

/// IEEET1: IEEE type 1 exciter (1968).
/// Its `.dyr` record: the fields in record order (after `IBUS 'MODEL' ID`), with their
/// units and ranges.
pub const MODEL: &Model = &Model {
    name: "IEEET1",
    role: Role::Exciter,
    fields: &[
        seconds("TR"),
        gain("KA"),
        seconds("TA"),
        gain("VRMAX"),
        gain("VRMIN"),
        gain("KE"),
        seconds("TE"),
        gain("KF"),
        seconds("TF"),
        f("Switch", Code, Finite),
        gain("E1"),
        gain("SE(E1)"),
        gain("E2"),
        gain("SE(E2)"),
    ],
    rules: &[],
};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ieeet1 {
    /// The DC loop without lead-lag, with constant limits.
    pub dc: DcExciter,
}

impl Ieeet1 {
    /// From an IEEET1 record (`file` names it in errors). No base conversion.
    pub fn from_record(r: &Record, _bases: &Bases, file: &Path) -> Result<Self, GridError> {
        Ok(Self {
            dc: DcExciter::from_record(r, file, "IEEET1", false, "TF", LimitScaling::Constant, None)?,
        })
    }

    /// ANDES 2.0's reading of the same data: `VRMAX = 0` no upper limit (999), `KE = 0`
    /// literal.
    pub fn andes(mut self) -> Self {
        self.dc.zero_vrmax = ZeroVrmax::Unlimited;
        self.dc.zero_ke = ZeroKe::Literal;
        self
    }
}

super::dc::forward_to_dc_loop!(Ieeet1);

#[cfg(test)]
mod tests {
    use super::super::dc::ANDES_NO_LIMIT;
    use super::super::dc::testing::*;
    use super::*;
    use crate::components::ExciterDynamics;
    use crate::components::blocks::clamp;
    use crate::components::testing::rk4;

    const BASES: Bases = Bases {
        system_mva: 100.0,
        machine_mva: 250.0,
    };

    /// TR KA TA VRMAX VRMIN KE TE KF TF Switch E1 SE(E1) E2 SE(E2).
    fn ieeet1(values: &str) -> Ieeet1 {
        Ieeet1::from_record(&record("IEEET1", values), &BASES, Path::new("t.dyr")).unwrap()
    }

    const DATA: &str = "0.02 40 0.04 7.3 -7.3 1.0 0.8 0.03 1.0 0 2.4 0.03 5.0 0.5";

    #[test]
    fn the_steady_state_is_an_equilibrium() {
        let m = ieeet1(DATA);
        assert_eq!(m.states(), ["v_c", "v_r", "e_fd", "rate_feedback", "k_e"]);
        for (e_fd, v_t) in [(1.5, 0.95), (2.2, 1.0), (3.0, 1.05)] {
            assert_equilibrium(&m, e_fd, v_t);
        }
        // KE = 0 and VRMAX = 0: PSS/E's ceiling SE(E2)·E2 = 2.5, V_R0 = 0.25.
        let auto = ieeet1(&DATA.replace("7.3 -7.3 1.0", "0 -7.3 0"));
        assert_eq!(auto.dc.limits(), (-2.5, 2.5));
        let x = assert_equilibrium(&auto, 2.2, 1.0);
        assert!((x[1] - 0.25).abs() < 1e-12);
        let a = auto.andes();
        assert_eq!(a.dc.limits(), (-7.3, ANDES_NO_LIMIT));
        let x = assert_equilibrium(&a, 2.2, 1.0);
        assert!((x[1] - a.dc.saturation.value(2.2) * 2.2).abs() < 1e-12);
    }

    #[test]
    fn a_small_reference_step_follows_the_transfer_function() {
        let m = ieeet1(&DATA.replace("2.4 0.03 5.0 0.5", "0 0 0 0"));
        let tf = dc_transfer(40.0, 0.04, 0.0, 0.0, 1.0, 0.8, 0.03, 1.0);
        let (worst, odd, largest) = step_against(&m, 2.2, 1.0, 1e-3, tf);
        println!(
            "{}: step {worst:.2e}, odd part {odd:.2e} of {largest:.2e}",
            MODEL.name
        );
        assert!(
            worst.max(odd) < 1e-9 * largest,
            "{worst:e}, {odd:e} of {largest:e}"
        );
        let m = ieeet1(DATA);
        let s = m.dc.saturation;
        let tf = dc_transfer(
            40.0,
            0.04,
            0.0,
            0.0,
            1.0 + 2.0 * s.b * (2.2 - s.a),
            0.8,
            0.03,
            1.0,
        );
        let (worst, odd, largest) = step_against(&m, 2.2, 1.0, 1e-3, tf);
        println!(
            "{}: step {worst:.2e}, odd part {odd:.2e} of {largest:.2e}",
            MODEL.name
        );
        // The quadratic saturation's second-order term is about 0.4 % of the response; the
        // odd part is free of it.
        assert!(
            worst < 1e-2 * largest && odd < 1e-4 * largest,
            "{worst:e}, {odd:e} of {largest:e}"
        );
    }

    #[test]
    fn the_regulator_stops_at_its_limit_and_leaves_at_once() {
        let m = ieeet1(DATA);
        let mut x = [0.0; 5];
        let mut v = vars(1.0);
        let v_ref0 = m.initialize(2.2, &v, &mut x).unwrap();
        v.v_ref = v_ref0 - 2.0; // KA·u ≈ −80 ≪ VRMIN
        rk4(&mut x, 1.0, 1e-4, |x, dx| m.derivatives(x, &v, dx));
        assert!(m.at_limit(&x, &v) && (x[1] + 7.3).abs() < 1e-9, "{}", x[1]);
        v.v_ref = v_ref0 + 2.0;
        let mut dx = [0.0; 5];
        m.derivatives(&x, &v, &mut dx);
        assert!(dx[1] > 100.0, "{}", dx[1]);
        rk4(&mut x, 0.002, 1e-4, |x, dx| m.derivatives(x, &v, dx));
        assert!(m.dc.v_r(&x, &v) > -7.3 + 0.5 && !m.at_limit(&x, &v));
        // A steady state past the limit is refused.
        let e = ieeet1(&DATA.replace("7.3 -7.3", "2 -2"))
            .initialize(2.2, &vars(1.0), &mut x)
            .unwrap_err();
        assert!(
            e.to_string().starts_with("IEEET1: the steady regulator output"),
            "{e}"
        );
    }

    #[test]
    fn zero_time_constants_bypass_their_blocks() {
        let m = ieeet1("0 40 0 7.3 -7.3 1.0 0.8 0 0 0 0 0 0 0");
        let mut x = [0.0; 5];
        let mut v = vars(1.0);
        v.v_ref = m.initialize(2.2, &v, &mut x).unwrap();
        v.v_t = 0.99;
        let mut dx = [0.0; 5];
        m.derivatives(&x, &v, &mut dx);
        let v_r = clamp(40.0 * (v.v_ref - 0.99), -7.3, 7.3);
        assert!((m.dc.v_r(&x, &v) - v_r).abs() < 1e-12);
        assert!((dx[2] - (v_r - 2.2) / 0.8).abs() < 1e-12);
        assert_eq!([dx[0], dx[1], dx[3], dx[4]], [0.0; 4]);
        let e = Ieeet1::from_record(
            &record("IEEET1", "0 40 0 7.3 -7.3 1.0 0.8 0.05 0 0 0 0 0 0"),
            &BASES,
            Path::new("t.dyr"),
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("t.dyr:1: field TF:"), "{e}");
    }
}
