//! The steam-valve loop (63) in accelerating-power coordinates: the practical method's valve
//! loop (`docs/theory.md` §9).
//!
//! The paper's coordinates put the interconnection `g = P_e − P_m0` into the swing equation,
//! at level 0 of the chain, and the only bound the class offers for it is the sin-type (64):
//! the weighting is (90), and the law needs φ', φ'' and φ''' through the three levels the
//! interconnection reaches; on NPCC its gradients are 1e21–1e49. Measured at the machine, the
//! accelerating power `P_a = P_m − P_e` is a state of its own: the swing equation is then free
//! of the network, which enters one level lower as `h = −(P_e − P_m0)/T_m − P_e'`. `P_e'` is
//! linear in the speeds, so the bound has linear terms, the weighting is the constant (54) and
//! the law is linear.
//!
//! The law of this model is the valve opening `x_e` that drives `P_a` (r = 1). The valve
//! itself, the governor's servo (5), is driven toward it by the valve stage of the plant's
//! adapter (`plant::AcceleratingValveAdapter`), which makes the servo a first-order lag: the
//! command filter of command-filtered backstepping, realized by the actuator.

use pgdsl::backstepping;

backstepping! {
    /// Steam-valve loop of one generator in accelerating-power coordinates, r = 1, with the
    /// valve opening as its input:
    /// `δ' = ω`, `ω' = −D/(2H) ω + ω0/(2H) P_a + d`, `P_a' = −P_a/T_m + (K_m/T_m) ΔX_e + h`,
    /// with `P_a = P_m − P_e`, `h = −(P_e − P_m0)/T_m − P_e'` bounded by
    /// `|h| ≤ Σ_j (h_sin_j |sin(δ_j − δ_j0)| + h_lin_j |ω_j|)` (`docs/theory.md` §9).
    pub system SteamValveAccel {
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
        }
        z = [delta, omega];
        chain = [p_a];
        input x_e;
        disturbance d;
        interconnection h_net;

        /// Swing equation (1).
        d/dt delta = omega;
        /// Swing equation (2), driven by the accelerating power P_a = P_m − P_e.
        d/dt omega = -damping / (2 * h) * omega + omega0 / (2 * h) * p_a + d;
        /// Turbine (4) less the electrical power's rate: the network enters here.
        d/dt p_a = -p_a / t_m + k_m / t_m * x_e + h_net;

        |h_net| <= sum_j(h_sin[j] * |sin(delta[j])| + h_lin[j] * |omega[j]|);

        /// The frequency deviation, eq. (65).
        output y = omega / (2 * pi);
    }
}
