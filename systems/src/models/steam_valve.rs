//! The steam-valve control loop, eq. (63) of Guo, Hill & Wang (2000), §4.2,
//! in deviation coordinates (docs/theory.md §4): the paper writes absolute
//! δ, P_m, X_e, but then the origin would be a zero-power state.

use pgdsl::{Design, backstepping};

backstepping! {
    /// Steam-valve loop of one generator, eq. (63), r = 2:
    /// `δ' = ω`, `ω' = −D/(2H) ω + ω0/(2H) (ΔP_m − g) + d`,
    /// `ΔP_m' = −ΔP_m/T_m + (K_m/T_m) ΔX_e`,
    /// `ΔX_e' = −K_e/(T_e R ω0) ω − ΔX_e/T_e + u/T_e`,
    /// with `g = P_e − P_m0` bounded by `|g| ≤ Σ_j g_j |sin(δ_j − δ_j0)|` (64).
    #[paper(steam_valve)]
    pub system SteamValve {
        params {
            /// Inertia constant H (s).
            h > 0,
            /// Damping constant D (p.u.).
            damping >= 0,
            /// Synchronous speed ω0 (rad/s).
            omega0 > 0,
            /// Turbine time constant T_m (s).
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
        chain = [p_m, x_e];
        input p_c;
        disturbance d;
        interconnection g;

        /// Swing equation (1).
        d/dt delta = omega;
        /// Swing equation (2) with the interconnection g = P_e − P_m0.
        d/dt omega = -damping / (2 * h) * omega + omega0 / (2 * h) * (p_m - g) + d;
        /// Turbine, (4).
        d/dt p_m = -p_m / t_m + k_m / t_m * x_e;
        /// Valve and governor, (5).
        d/dt x_e = -k_e / (t_e * r * omega0) * omega - x_e / t_e + p_c / t_e;

        |g| <= sum_j(g_sin[j] * |sin(delta[j])|);

        /// The frequency deviation, eq. (65).
        output y = omega / (2 * pi);
    }
}

/// The design constants of Section 5.2: Q = 0.8 I, ε = 20, ρ = 0.005, τ = 0.5,
/// l = 2, c₁ = c₂ = 0.01.
pub fn paper_design() -> Design {
    Design {
        q: Design::scaled_identity(2, 0.8),
        epsilon: 20.0,
        rho: 0.005,
        tau: 0.5,
        l: 2.0,
        c: vec![0.01; 2],
    }
}
