//! A third physical model, declared only through the DSL: the steam-valve
//! loop of §4.2 with a reheater stage, r = 3.
//!
//! A reheat turbine delays the power of the valve's steam by the reheater
//! volume: valve X_e → high-pressure stage (steam chest, T_m) → reheater
//! (T_RH) → mechanical power. Keeping only the reheated stage's output as
//! P_m (the all-reheat cascade, F_HP = 0) gives a lower-triangular chain
//! `ξ = (ΔP_m, ΔP_HP, ΔX_e)` that the design of §4.2 extends by one step.
//! The reference case takes T_RH = 7 s, a typical reheater time constant
//! (Kundur, *Power System Stability and Control*, Table 9.1: 4–11 s).

use pgdsl::{Design, backstepping};

use super::steam_valve::SteamValveParams;

backstepping! {
    /// Reheat steam-valve loop of one generator, r = 3:
    /// `ω' = −D/(2H) ω + ω0/(2H) (ΔP_m − g) + d`, `ΔP_m' = (ΔP_HP − ΔP_m)/T_RH`,
    /// `ΔP_HP' = −ΔP_HP/T_m + (K_m/T_m) ΔX_e`, `ΔX_e' = −K_e/(T_e R ω0) ω − ΔX_e/T_e + u/T_e`,
    /// with `|g| ≤ Σ_j g_j |sin(δ_j − δ_j0)|` as in (64).
    pub system ReheatSteamValve {
        params {
            /// Inertia constant H (s).
            h > 0,
            /// Damping constant D (p.u.).
            damping >= 0,
            /// Synchronous speed ω0 (rad/s).
            omega0 > 0,
            /// Reheater time constant T_RH (s).
            t_rh > 0,
            /// Steam-chest (high-pressure) time constant T_m (s).
            t_m > 0,
            /// Turbine gain K_m.
            k_m,
            /// Governor time constant T_e (s).
            t_e > 0,
            /// Regulation constant R (p.u.).
            r > 0,
            /// Governor gain K_e.
            k_e,
        }
        z = [delta, omega];
        chain = [p_m, p_hp, x_e];
        input p_c;
        disturbance d;
        interconnection g;

        /// Swing equation (1).
        d/dt delta = omega;
        /// Swing equation (2) with the interconnection g = P_e − P_m0.
        d/dt omega = -damping / (2 * h) * omega + omega0 / (2 * h) * (p_m - g) + d;
        /// Reheater: the low-pressure power follows the high-pressure stage.
        d/dt p_m = (p_hp - p_m) / t_rh;
        /// Steam chest, (4).
        d/dt p_hp = -p_hp / t_m + k_m / t_m * x_e;
        /// Valve and governor, (5).
        d/dt x_e = -k_e / (t_e * r * omega0) * omega - x_e / t_e + p_c / t_e;

        |g| <= sum_j(g_sin[j] * |sin(delta[j])|);

        /// The frequency deviation, eq. (65).
        output y = omega / (2 * pi);
    }
}

impl ReheatSteamValveParams {
    /// The steam-valve machine of Table 1 with a reheater of time constant `t_rh`.
    pub fn with_reheater(p: &SteamValveParams, t_rh: f64) -> Self {
        ReheatSteamValveParams {
            h: p.h,
            damping: p.damping,
            omega0: p.omega0,
            t_rh,
            t_m: p.t_m,
            k_m: p.k_m,
            t_e: p.t_e,
            r: p.r,
            k_e: p.k_e,
        }
    }
}

/// Section 5.2's design constants, one more `c` for the reheater step.
pub fn paper_design() -> Design {
    Design {
        q: Design::scaled_identity(2, 0.8),
        epsilon: 20.0,
        rho: 0.005,
        tau: 0.5,
        l: 2.0,
        c: vec![0.01; 3],
    }
}
