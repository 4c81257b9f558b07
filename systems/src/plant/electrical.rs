//! Algebraic network quantities (8)–(13) of every machine for a given state.

use super::network::ReducedNetwork;
use super::state::{MachineState, STATES_PER_MACHINE};

/// Electrical quantities of one machine, (8)–(13). With losses (`G ≠ 0`) the sums carry the
/// usual `G cos + B sin` terms; for the paper's lossless network they are (8)–(11) exactly.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Electrical {
    /// `P_e = Σ_j E'_qi E'_qj (G_ij cos δ_ij + B_ij sin δ_ij)`, (8).
    pub p_e: f64,
    /// `Q_e = Σ_j E'_qi E'_qj (G_ij sin δ_ij − B_ij cos δ_ij)`, (9).
    pub q_e: f64,
    /// `I_d = Σ_j E'_qj (G_ij sin δ_ij − B_ij cos δ_ij)`, (10); `Q_e = E'_q I_d`.
    pub i_d: f64,
    /// `I_q = Σ_j E'_qj (G_ij cos δ_ij + B_ij sin δ_ij)`, (11); `P_e = E'_q I_q`.
    pub i_q: f64,
    /// `V_t = sqrt((E'_q − x'_d I_d)² + (x'_d I_q)²)`, (13): the generator terminal voltage
    /// behind `x'_d` (on the machine side of the step-up transformer).
    pub v_t: f64,
}

/// Magnitude and angle of every kept node: machines from the state, infinite buses fixed.
pub fn node_voltages(net: &ReducedNetwork, x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = net.n_machines;
    let mut e = Vec::with_capacity(net.n_nodes());
    let mut theta = Vec::with_capacity(net.n_nodes());
    for i in 0..n {
        e.push(x[i * STATES_PER_MACHINE + 2]);
        theta.push(x[i * STATES_PER_MACHINE]);
    }
    for &(v, angle) in &net.sources {
        e.push(v);
        theta.push(angle);
    }
    (e, theta)
}

/// (8)–(13) for every machine. `x_d_prime[i]` is machine i's `x'_d` (for (13)).
pub fn machine_electrical(net: &ReducedNetwork, x_d_prime: &[f64], x: &[f64]) -> Vec<Electrical> {
    let (e, theta) = node_voltages(net, x);
    (0..net.n_machines)
        .map(|i| {
            let e_q_prime = MachineState::read(x, i).e_q_prime;
            let (mut i_q, mut i_d, mut p_e, mut q_e) = (0.0, 0.0, 0.0, 0.0);
            for j in 0..net.n_nodes() {
                let (s, c) = (theta[i] - theta[j]).sin_cos();
                let (g, b) = (net.g[(i, j)], net.b[(i, j)]);
                // (10), (11)
                i_q += e[j] * (g * c + b * s);
                i_d += e[j] * (g * s - b * c);
                // (8), (9) summed as printed (not as E'_q·I), so P_e = E'_q I_q and
                // Q_e = E'_q I_d stay checkable identities.
                p_e += e_q_prime * e[j] * (g * c + b * s);
                q_e += e_q_prime * e[j] * (g * s - b * c);
            }
            let xp = x_d_prime[i];
            Electrical {
                p_e,
                q_e,
                i_d,
                i_q,
                v_t: (e_q_prime - xp * i_d).hypot(xp * i_q),
            }
        })
        .collect()
}
