//! How slow the valve stage of the loop in accelerating-power coordinates may be
//! (`docs/theory.md` §9).
//!
//! The law gives the opening `x_e* = g_δ δ + g_ω ω + g_a P_a` (its local cancellations do
//! their work in the model), and the stage makes the valve a lag `ΔX_e' = (x_e* − ΔX_e)/T_f`.
//! With the interconnection and the disturbance at zero, one machine's loop is then
//!
//! ```text
//! δ' = ω,  ω' = −a ω + b P_a,  P_a' = −m P_a + k ΔX_e,  ΔX_e' = f (g_δ δ + g_ω ω + g_a P_a − ΔX_e)
//! a = D/(2H), b = ω0/(2H), m = 1/T_m, k = K_m/T_m, f = 1/T_f
//! ```
//!
//! whose characteristic polynomial is
//! `s⁴ + (a + m + f) s³ + (a m + a f + m f − f k g_a) s² + (a m f − f k (b g_ω + a g_a)) s − f k b g_δ`.
//! The design assumes `ΔX_e = x_e*` (T_f → 0). A lag that makes this quartic unstable makes the
//! design's own model unstable. On NPCC that is what the network does too: the unlimited-valve
//! runs are lost for every lag this check refuses and settle for the ones it admits.

use pgdsl::Subsystem;

use crate::models::{SteamValveAccel, SteamValveAccelParams};

/// The opening law's gains `(g_δ, g_ω, g_a)`, and the model's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValveStage {
    pub params: SteamValveAccelParams,
    pub gains: [f64; 3],
}

impl ValveStage {
    /// The stage of one designed machine: its parameters and its (linear) law's gains.
    pub fn of(c: &SteamValveAccel) -> Self {
        let unit = |k: usize| {
            let mut x = [0.0; 3];
            x[k] = 1.0;
            Subsystem::control(c, &x)
        };
        Self {
            params: c.params,
            gains: [unit(0), unit(1), unit(2)],
        }
    }

    /// The coefficients `[c3, c2, c1, c0]` of the monic quartic above for the lag `t_f`.
    pub fn characteristic(&self, t_f: f64) -> [f64; 4] {
        let p = &self.params;
        let (a, b) = (p.damping / (2.0 * p.h), p.omega0 / (2.0 * p.h));
        let (m, k, f) = (1.0 / p.t_m, p.k_m / p.t_m, 1.0 / t_f);
        let [g_d, g_w, g_a] = self.gains;
        [
            a + m + f,
            a * m + a * f + m * f - f * k * g_a,
            a * m * f - f * k * (b * g_w + a * g_a),
            -f * k * b * g_d,
        ]
    }

    /// Whether the loop with the lag `t_f` is asymptotically stable: the Hurwitz conditions
    /// of a monic quartic, every coefficient positive, `c3 c2 > c1` and
    /// `c3 c2 c1 > c1² + c3² c0`.
    pub fn is_stable(&self, t_f: f64) -> bool {
        let [c3, c2, c1, c0] = self.characteristic(t_f);
        [c3, c2, c1, c0].iter().all(|&c| c > 0.0) && c3 * c2 > c1 && c3 * c2 * c1 > c1 * c1 + c3 * c3 * c0
    }

    /// The largest lag (s) with which the loop stays stable, to a relative 1e-6, searched in
    /// [1e-5 s, 1e3 s]; `None` if it is unstable even at 1e-5 s (the law itself does not
    /// stabilize its model), `Some(1e3)` if it is stable throughout.
    pub fn largest_stable_lag(&self) -> Option<f64> {
        let (mut lo, mut hi) = (1e-5_f64, 1e3_f64);
        if !self.is_stable(lo) {
            return None;
        }
        if self.is_stable(hi) {
            return Some(hi);
        }
        // Bisection in the logarithm: stable at `lo`, unstable at `hi`.
        while hi / lo > 1.0 + 1e-6 {
            let mid = (lo * hi).sqrt();
            match self.is_stable(mid) {
                true => lo = mid,
                false => hi = mid,
            }
        }
        Some(lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix4;

    /// The loop matrix itself, for an independent check of the closed form.
    fn loop_matrix(v: &ValveStage, t_f: f64) -> Matrix4<f64> {
        let p = &v.params;
        let [g_d, g_w, g_a] = v.gains;
        let f = 1.0 / t_f;
        Matrix4::new(
            0.0,
            1.0,
            0.0,
            0.0,
            0.0,
            -p.damping / (2.0 * p.h),
            p.omega0 / (2.0 * p.h),
            0.0,
            0.0,
            0.0,
            -1.0 / p.t_m,
            p.k_m / p.t_m,
            f * g_d,
            f * g_w,
            f * g_a,
            -f,
        )
    }

    fn stage(damping: f64, gains: [f64; 3]) -> ValveStage {
        ValveStage {
            params: SteamValveAccelParams {
                h: 34.8,
                damping,
                omega0: 376.99111843077515,
                t_m: 6.0,
                k_m: 1.0,
            },
            gains,
        }
    }

    /// The Hurwitz test agrees with the eigenvalues of the loop matrix, over lags from 1 ms to
    /// 10 s, with and without damping, for gains of the size NPCC's design has.
    #[test]
    fn the_hurwitz_test_is_the_sign_of_the_largest_eigenvalue() {
        for (damping, gains) in [
            (0.0, [-553.9183, -590.5458, -198.0103]),
            (2.0, [-553.9183, -590.5458, -198.0103]),
            (0.0, [-20.0, -30.0, -5.0]),
            (0.0, [5.0, -30.0, -5.0]),
        ] {
            let v = stage(damping, gains);
            for k in 0..40 {
                let t_f = 1e-3 * 10f64.powf(f64::from(k) / 10.0);
                let largest = (loop_matrix(&v, t_f).complex_eigenvalues().iter())
                    .map(|e| e.re)
                    .fold(f64::NEG_INFINITY, f64::max);
                if largest.abs() > 1e-6 {
                    assert_eq!(
                        v.is_stable(t_f),
                        largest < 0.0,
                        "T_f = {t_f}: largest Re λ = {largest}"
                    );
                }
            }
        }
    }

    /// NPCC's 21_1 at μ = 0.253 (`data/design/npcc_practical_valve.toml`): stable below about
    /// 0.06 s, where the network's unlimited-valve runs settle at 0.04 s and are lost at 0.1 s.
    #[test]
    fn the_largest_stable_lag_of_an_npcc_machine() {
        let v = stage(0.0, [-553.9183, -590.5458, -198.0103]);
        let t = v.largest_stable_lag().unwrap();
        assert!((0.055..0.065).contains(&t), "{t}");
        assert!(v.is_stable(0.04) && !v.is_stable(0.1));
        // A law that pushes the angle away (g_δ > 0) is unstable at any lag.
        assert_eq!(stage(0.0, [5.0, -30.0, -5.0]).largest_stable_lag(), None);
    }
}
