//! The transient energy of classical machines on a lossless network, the check of the
//! network code (derivation in `test_plant_multimachine::classical_transient_energy_is_conserved`).

use nalgebra::DMatrix;
use systems::plant::{
    MachineControl, OperatingPoint, Plant, Scenario, SimOptions, SimResult, StateVar, Trace, simulate_from,
    state_index,
};

/// An open-loop run of `horizon` seconds from the steady state `op` with the machines' speeds
/// set to `kick` (rad/s), at rtol = atol = 1e-12: the energy checks' disturbance.
pub fn kicked_open_loop_run(plant: &Plant, op: &OperatingPoint, kick: &[f64], horizon: f64) -> SimResult {
    let mut x0 = op.state.clone();
    for (i, w) in kick.iter().enumerate() {
        x0[state_index(i, StateVar::Omega)] = *w;
    }
    let options = SimOptions {
        rtol: 1e-12,
        atol: 1e-12,
        ..SimOptions::default()
    };
    let open: Vec<_> = kick.iter().map(|_| MachineControl::open_loop()).collect();
    simulate_from(plant, op, &x0, &open, &Scenario::new(horizon), &options).unwrap()
}

/// `E = Σ_i (H_i/ω0) ω_i² − Σ_i P_mi (δ_i − δ_i0) − Σ_{i<j} E_i E_j B_ij (cos δ_ij − cos δ_ij0)`
/// (p.u.·s), constant along every solution when `B` is symmetric, `G = 0`, `D = 0` and
/// `E'_q`, `P_m` are held.
pub struct TransientEnergy {
    h: Vec<f64>,
    omega0: f64,
    p_m: Vec<f64>,
    e_q: Vec<f64>,
    delta0: Vec<f64>,
    b: DMatrix<f64>,
}

impl TransientEnergy {
    pub fn new(plant: &Plant, op: &OperatingPoint, b: DMatrix<f64>) -> Self {
        Self {
            h: plant.machines().iter().map(|m| m.h).collect(),
            omega0: plant.omega0(),
            p_m: op.machines.iter().map(|m| m.p_m0).collect(),
            e_q: op.machines.iter().map(|m| m.e_q_prime0).collect(),
            delta0: op.machines.iter().map(|m| m.delta0).collect(),
            b,
        }
    }

    /// `E` at angles `delta` (rad) and speeds `omega` (rad/s).
    pub fn at(&self, delta: &[f64], omega: &[f64]) -> f64 {
        let (d0, n) = (&self.delta0, self.h.len());
        let mut v = 0.0;
        for i in 0..n {
            v += self.h[i] / self.omega0 * omega[i] * omega[i] - self.p_m[i] * (delta[i] - d0[i]);
            for j in i + 1..n {
                v -= self.e_q[i]
                    * self.e_q[j]
                    * self.b[(i, j)]
                    * ((delta[i] - delta[j]).cos() - (d0[i] - d0[j]).cos());
            }
        }
        v
    }

    /// `max_t |E(t) − E(0)| / E(0)` over the rows of `trace`, with `E(0)` at the initial
    /// angles and the speeds `kick`.
    pub fn max_relative_drift(&self, trace: &Trace, kick: &[f64]) -> (f64, f64) {
        let e0 = self.at(&self.delta0, kick);
        let mut worst: f64 = 0.0;
        for k in 0..trace.len() {
            let delta: Vec<f64> = trace
                .machines
                .iter()
                .map(|m| m.delta_deg[k].to_radians())
                .collect();
            let omega: Vec<f64> = trace.machines.iter().map(|m| m.omega[k]).collect();
            worst = worst.max((self.at(&delta, &omega) - e0).abs() / e0);
        }
        (e0, worst)
    }
}
