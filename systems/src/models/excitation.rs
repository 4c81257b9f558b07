//! The excitation control loop, eq. (33) of Guo, Hill & Wang (2000), §4.1.
//!
//! After direct feedback linearization (14)–(17) each generator is
//! `z = (δ − δ0, ω)`, `ξ = ΔP_e = P_e − P_m0`, with the interconnection
//! `γ_i` of (16) bounded by (34). The design of §4.1 follows from this
//! declaration alone; the physical field voltage comes from the inverse
//! transform (62) (in `plant`).

use pgdsl::{Design, backstepping};

backstepping! {
    /// Excitation loop of one generator, eq. (33):
    /// `δ' = ω`, `ω' = −D/(2H) ω − ω0/(2H) ΔP_e + d`, `ΔP_e' = (v_f − ΔP_e)/T'd0 + γ`,
    /// `|γ| ≤ Σ_j (γ_1j |sin(δ_j − δ_j0)| + γ_2j |ω_j|)` (34).
    #[paper(excitation)]
    pub system Excitation {
        params {
            /// Inertia constant H (s).
            h > 0,
            /// Damping constant D (p.u.).
            damping >= 0,
            /// Synchronous speed ω0 (rad/s).
            omega0 > 0,
            /// Direct-axis transient open-circuit time constant T'd0 (s).
            t_d0 > 0,
        }
        z = [delta, omega];
        chain = [p_e];
        input v_f;
        disturbance d;
        interconnection gamma;

        /// Swing equation (1).
        d/dt delta = omega;
        /// Swing equation (2), with ΔP_e = P_e − P_m0 and the disturbance d in rad/s².
        d/dt omega = -damping / (2 * h) * omega - omega0 / (2 * h) * p_e + d;
        /// Electrical power after feedback linearization, (14).
        d/dt p_e = -p_e / t_d0 + v_f / t_d0 + gamma;

        |gamma| <= sum_j(gamma1[j] * |sin(delta[j])| + gamma2[j] * |omega[j]|);

        /// The frequency deviation, eq. (35).
        output y = omega / (2 * pi);
    }
}

impl ExcitationParams {
    /// One generator of Table 1.
    pub fn new(h: f64, damping: f64, omega0: f64, t_d0: f64) -> Self {
        ExcitationParams {
            h,
            damping,
            omega0,
            t_d0,
        }
    }
}

/// The design constants of Section 5.1: Q = 0.8 I, ε = 14, ρ = 0.1, τ = 0.5,
/// l = 2, c = 0.1 (see the ambiguity table for the garbled `l`).
pub fn paper_design() -> Design {
    Design {
        q: Design::scaled_identity(2, 0.8),
        epsilon: 14.0,
        rho: 0.1,
        tau: 0.5,
        l: 2.0,
        c: vec![0.1; 1],
    }
}
