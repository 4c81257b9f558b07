//! The true interconnection terms seen by each subsystem, computed from the full plant
//! state (for certificate checks against the declared bounds (93), (101)).

use super::electrical::{Electrical, node_voltages};
use super::init::OperatingPoint;
use super::network::ReducedNetwork;
use super::state::{STATES_PER_MACHINE, StateVar, state_index};

/// Excitation interconnection `γ_i` of (16).
///
/// Derivation (saturation off, (62) applied): with `P_e = E'_qi I_qi` and
/// `I_qi = Σ_j E'_qj (G_ij cos δ_ij + B_ij sin δ_ij)`,
/// `P_e' = E'_qi' I_qi + E'_qi Σ_j E'_qj' (G cos + B sin) + E'_qi Σ_j E'_qj (B cos − G sin)(ω_i − ω_j)`.
/// The `ω_i` part is `ω_i E'_qi (−I_di) = −Q_ei ω_i`; (3), (6) and (62) give
/// `E'_qi' I_qi = (1/T'd0)(v_f − ΔP_e) + Q_ei ω_i`, so the `Q_e ω` terms cancel and
///
/// `ΔP_e' = (1/T'd0)(v_f − ΔP_e) + γ_i`,
/// `γ_i = E'_qi Σ_j E'_qj' (G_ij cos δ_ij + B_ij sin δ_ij) − E'_qi Σ_j E'_qj (B_ij cos δ_ij − G_ij sin δ_ij) ω_j`,
///
/// the sums running over all machines including `i` (infinite buses have `E' ' = ω = 0`).
/// Lossless (`G = 0`): `γ_i = E'_qi Σ_j E'_qj' B_ij sin δ_ij − E'_qi Σ_j E'_qj B_ij cos δ_ij ω_j`.
/// `dx` is the plant derivative at `x` (it supplies `E'_qj'`).
pub fn excitation_interconnection(net: &ReducedNetwork, x: &[f64], dx: &[f64]) -> Vec<f64> {
    let (e, theta) = node_voltages(net, x);
    let n = net.n_machines;
    (0..n)
        .map(|i| {
            let mut sum = 0.0;
            for j in 0..n {
                let (s, c) = (theta[i] - theta[j]).sin_cos();
                let (g, b) = (net.g[(i, j)], net.b[(i, j)]);
                let e_dot_j = dx[state_index(j, StateVar::EqPrime)];
                let omega_j = x[j * STATES_PER_MACHINE + StateVar::Omega as usize];
                sum += e_dot_j * (g * c + b * s) - e[j] * (b * c - g * s) * omega_j;
            }
            e[i] * sum
        })
        .collect()
}

/// Steam-valve interconnection `g_i = P_ei − P_m0i` (docs/theory.md §4: `Δ_0 = −g_i`).
pub fn steam_valve_interconnection(el: &[Electrical], op: &OperatingPoint) -> Vec<f64> {
    el.iter()
        .zip(&op.machines)
        .map(|(el, m)| el.p_e - m.p_m0)
        .collect()
}
