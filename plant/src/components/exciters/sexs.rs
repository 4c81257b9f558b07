//! SEXS: the simplified excitation system of the PSS/E model library (a PTI model, not one
//! of IEEE 421.5's): a lead-lag and a limited first-order lag on the voltage error, standing
//! for any exciter where only the overall gain, the transient gain reduction and the ceiling
//! are known.
//!
//! ```text
//!           V_s
//!            │+
//! V_ref ─(+)►(Σ)─ u ─►[(1 + sTA)/(1 + sTB)]─ y ─►[K/(1 + sTE)]──► E_fd
//!            ▲(−)                                EMIN ≤ · ≤ EMAX
//!           V_t                                  (non-windup)
//! ```
//!
//! - `u = V_ref + V_s − V_t` (no transducer lag: the input is the terminal voltage as given);
//! - `TA = (TA/TB)·TB`; `TB x_ll' = u − x_ll`, `y = (TA/TB) u + (1 − TA/TB) x_ll`;
//! - `TE e' = K y − e`, non-windup in `[EMIN, EMAX]`; `E_fd = e` read clipped.
//!
//! States `lead_lag, e_fd`. Bypasses: `TB = 0` (then `TA = 0`, `y = u`), `TE = 0`
//! (`E_fd = clamp(K y)`). Refused: `K ≤ 0`, `TA/TB < 0`, `EMAX ≤ EMIN`. Initialization:
//! `E_fd0` in `[EMIN, EMAX]` (else refused naming the limit), `x_ll = E_fd0/K`,
//! `V_ref = V_t0 + E_fd0/K`. No MVA base enters.
//!
//! # PSS/E and ANDES
//! ANDES 2.0's SEXS (`andes/models/exciter/sexs.py:50-81`) is the same: `LeadLag(TA, TB,
//! zero_out)` and `LagAntiWindup(K, TE, EMIN, EMAX)`, `vref = v + vf0/K`; its `vrange`s only
//! warn. No difference is known. None of the published files here has a SEXS;
//! `data/networks/psse/kundur/kundur_sexs.dyr` puts typical ones on Kundur's machines, and
//! `tests/test_reference_andes_standard.rs` compares them with ANDES.

use std::path::Path;

use grid::GridError;
use grid::dyr::Record;
use grid::dyr::schema::*;

use crate::components::blocks::{LeadLag, NonWindupLag};
use crate::components::{Bases, ComponentError, ExciterDynamics, Init, Vars};

/// SEXS: simplified excitation system.
/// Its `.dyr` record: the fields in record order (after `IBUS 'MODEL' ID`), with their
/// units and ranges.
pub const MODEL: &Model = &Model {
    name: "SEXS",
    role: Role::Exciter,
    fields: &[
        f("TA/TB", PerUnit, Finite),
        seconds("TB"),
        gain("K"),
        seconds("TE"),
        gain("EMIN"),
        gain("EMAX"),
    ],
    rules: &[],
};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sexs {
    /// `(1 + sTA)/(1 + sTB)`, `TA = (TA/TB)·TB`.
    pub lead_lag: LeadLag,
    /// `K/(1 + sTE)` within `[EMIN, EMAX]`.
    pub exciter: NonWindupLag,
}

impl Sexs {
    /// From a SEXS record (`file` names it in errors). No base conversion.
    pub fn from_record(r: &Record, _bases: &Bases, file: &Path) -> Result<Self, GridError> {
        let (ratio, tb) = (r.get("TA/TB"), r.get("TB"));
        let m = Self {
            lead_lag: LeadLag {
                t1: ratio * tb,
                t2: tb,
            },
            exciter: NonWindupLag {
                k: r.get("K"),
                t: r.get("TE"),
                lo: r.get("EMIN"),
                hi: r.get("EMAX"),
            },
        };
        if ratio < 0.0 {
            return Err(r.refuse(file, "TA/TB", "must not be negative"));
        }
        if m.exciter.k <= 0.0 {
            return Err(r.refuse(file, "K", "must be positive (V_ref = V_t0 + E_fd0/K)"));
        }
        if m.exciter.hi <= m.exciter.lo {
            return Err(r.refuse(
                file,
                "EMAX",
                &format!("must exceed EMIN = {}", r.value("EMIN").text),
            ));
        }
        Ok(m)
    }

    fn error(v: &Vars) -> f64 {
        v.v_ref + v.v_s - v.v_t
    }
}

impl ExciterDynamics for Sexs {
    fn states(&self) -> &'static [&'static str] {
        &["lead_lag", "e_fd"]
    }

    fn output(&self, x: &[f64], v: &Vars) -> f64 {
        let y = self.lead_lag.output(x[0], Self::error(v));
        self.exciter.output(x[1], y)
    }

    fn derivatives(&self, x: &[f64], v: &Vars, dx: &mut [f64]) {
        let u = Self::error(v);
        dx[0] = self.lead_lag.derivative(x[0], u);
        dx[1] = self.exciter.derivative(x[1], self.lead_lag.output(x[0], u));
    }

    fn initialize(&self, e_fd: f64, v: &Vars, x: &mut [f64]) -> Init<f64> {
        let (lo, hi) = (self.exciter.lo, self.exciter.hi);
        if !(lo..=hi).contains(&e_fd) {
            let side = if e_fd > hi { "EMAX" } else { "EMIN" };
            return Err(ComponentError {
                model: "SEXS",
                problem: format!(
                    "the steady field voltage E_fd0 = {e_fd:.4} lies outside [EMIN, EMAX] = [{lo:.4}, {hi:.4}]: past {side}"
                ),
            });
        }
        let v_ref = e_fd / self.exciter.k + v.v_t - v.v_s;
        // The input as the right-hand side will read it from the rounded V_ref: K times its
        // rounding reaches the output (≈ 1e-14), not the derivative divided by TE.
        let y = v_ref + v.v_s - v.v_t;
        x[0] = self.lead_lag.steady(y);
        x[1] = self.exciter.steady(y);
        Ok(v_ref)
    }

    fn at_limit(&self, x: &[f64], v: &Vars) -> bool {
        let y = self.lead_lag.output(x[0], Self::error(v));
        self.exciter.at_limit(x[1], y)
    }
}

#[cfg(test)]
mod tests {
    use super::super::dc::testing::{assert_equilibrium, record, step_response, vars};
    use super::*;
    use crate::components::testing::rk4;

    const BASES: Bases = Bases {
        system_mva: 100.0,
        machine_mva: 100.0,
    };

    /// TA/TB TB K TE EMIN EMAX.
    fn sexs(values: &str) -> Sexs {
        Sexs::from_record(&record("SEXS", values), &BASES, Path::new("t.dyr")).unwrap()
    }

    const DATA: &str = "0.1 10 100 0.1 0 4";

    #[test]
    fn the_steady_state_is_an_equilibrium() {
        let m = sexs(DATA);
        for (e_fd, v_t) in [(1.5, 0.95), (2.2, 1.0), (3.0, 1.05)] {
            assert_equilibrium(&m, e_fd, v_t);
        }
        let mut x = [0.0; 2];
        let e = m.initialize(4.5, &vars(1.0), &mut x).unwrap_err();
        assert!(
            e.to_string().starts_with("SEXS: the steady field voltage")
                && e.to_string().contains("past EMAX"),
            "{e}"
        );
    }

    /// `ΔE_fd/ΔV_ref = K (1 + sTA) / ((1 + sTB)(1 + sTE))`.
    #[test]
    fn a_small_reference_step_follows_the_transfer_function() {
        let m = sexs(DATA);
        let (ta, tb, k, te) = (1.0, 10.0, 100.0, 0.1);
        let num = [k, k * ta];
        let den = [1.0, tb + te, tb * te];
        let mut x = [0.0; 2];
        let mut v = vars(1.0);
        v.v_ref = m.initialize(2.2, &v, &mut x).unwrap() + 1e-3;
        let ts: Vec<f64> = (1..=30).map(|k| 0.1 * f64::from(k)).collect();
        let want = step_response(&num, &den, &ts, 1e-4);
        let mut t = 0.0;
        for (tk, w) in ts.iter().zip(&want) {
            rk4(&mut x, tk - t, 1e-4, |x, dx| m.derivatives(x, &v, dx));
            t = *tk;
            let got = m.output(&x, &v) - 2.2;
            assert!((got - 1e-3 * w).abs() < 1e-10, "t = {tk}: {got} vs {}", 1e-3 * w);
        }
    }

    #[test]
    fn the_output_stops_at_its_limit_and_leaves_at_once() {
        let m = sexs(DATA);
        let mut x = [0.0; 2];
        let mut v = vars(1.0);
        let v_ref0 = m.initialize(2.2, &v, &mut x).unwrap();
        v.v_ref = v_ref0 + 0.1; // K·TA/TB·0.1 = 1 at once, 10 in steady state: past EMAX
        rk4(&mut x, 20.0, 1e-4, |x, dx| m.derivatives(x, &v, dx));
        assert!(m.at_limit(&x, &v));
        assert_eq!(m.output(&x, &v), 4.0);
        assert!((x[1] - 4.0).abs() < 1e-2, "{}", x[1]);
        // The error reverses (strongly enough to beat the lead-lag's memory of it).
        v.v_ref = v_ref0 - 1.5;
        let mut dx = [0.0; 2];
        m.derivatives(&x, &v, &mut dx);
        assert!(dx[1] < -10.0, "{}", dx[1]);
        rk4(&mut x, 0.01, 1e-4, |x, dx| m.derivatives(x, &v, dx));
        assert!(m.output(&x, &v) < 3.9 && !m.at_limit(&x, &v));
    }

    #[test]
    fn zero_time_constants_bypass_their_blocks() {
        let m = sexs("0.1 0 100 0 0 4");
        let mut x = [0.0; 2];
        let mut v = vars(1.0);
        v.v_ref = m.initialize(2.2, &v, &mut x).unwrap();
        v.v_t = 0.999;
        assert!((m.output(&x, &v) - 100.0 * (v.v_ref - 0.999)).abs() < 1e-12);
        let mut dx = [1.0; 2];
        m.derivatives(&x, &v, &mut dx);
        assert_eq!(dx, [0.0, 0.0]);
        let e =
            Sexs::from_record(&record("SEXS", "0.1 10 0 0.1 0 4"), &BASES, Path::new("t.dyr")).unwrap_err();
        assert!(e.to_string().starts_with("t.dyr:1: field K:"), "{e}");
        let e =
            Sexs::from_record(&record("SEXS", "0.1 10 100 0.1 4 4"), &BASES, Path::new("t.dyr")).unwrap_err();
        assert!(e.to_string().starts_with("t.dyr:1: field EMAX:"), "{e}");
    }
}
