//! Checks that a generated controller keeps its promises, at given states:
//! its partial derivatives are the derivatives of its virtual controls, and
//! its dissipation inequalities hold against the worst admissible
//! interconnections and disturbances.

use crate::design::Plan;
use crate::domination::Solution;
use crate::model::Subsystem;

/// Central differences with one Richardson step: error O(h⁴).
fn derivative(f: &dyn Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    let d = |h: f64| (f(x + h) - f(x - h)) / (2.0 * h);
    (4.0 * d(h / 2.0) - d(h)) / 3.0
}

/// The worst normwise-relative error of one emitted gradient: `max_k |g_k − fd_k| / max(‖g‖∞, ‖fd‖∞)`.
#[derive(Clone, Debug, PartialEq)]
pub struct GradientError {
    /// `"grad_xi_star_2"` or `"storage_gradient"`.
    pub function: String,
    pub error: f64,
}

/// Compares every emitted gradient of `sub` at `x` with finite differences of
/// the function it differentiates (step `h` relative to `max(1, |x_k|)`).
pub fn gradient_errors(sub: &dyn Subsystem, x: &[f64], h: f64) -> Vec<GradientError> {
    let info = sub.info();
    let mut out = Vec::new();
    let fd_gradient = |f: &dyn Fn(&[f64]) -> f64, len: usize| -> Vec<f64> {
        (0..len)
            .map(|k| {
                let g = |v: f64| {
                    let mut y = x.to_vec();
                    y[k] = v;
                    f(&y)
                };
                derivative(&g, x[k], h * x[k].abs().max(1.0))
            })
            .collect()
    };
    let compare = |name: String, g: Vec<f64>, fd: Vec<f64>| {
        let norm = g.iter().chain(&fd).fold(0.0_f64, |m, v| m.max(v.abs()));
        let err = g
            .iter()
            .zip(&fd)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0_f64, f64::max);
        GradientError {
            function: name,
            error: if norm > 0.0 { err / norm } else { err },
        }
    };
    for m in 1..=info.r {
        let len = info.kappa + m - 1;
        let g = sub.virtual_control_gradient(m, x);
        let fd = fd_gradient(&|y| sub.virtual_control(m, y), len);
        out.push(compare(format!("grad_xi_star_{m}"), g, fd));
    }
    let g = sub.storage_gradient(x);
    let fd = fd_gradient(&|y| sub.storage(y), x.len());
    out.push(compare("storage_gradient".into(), g, fd));
    out
}

/// The z-blocks of all subsystems.
fn z_blocks<'a>(plans: &[Plan], x: &'a [Vec<f64>]) -> Vec<&'a [f64]> {
    plans.iter().zip(x).map(|(p, xi)| &xi[..p.info.kappa]).collect()
}

/// The interconnection residue of subsystem `i`'s inequality,
/// `I_i = Σ_s n_s Σ_j ρ_j⁻¹ β_{i,s,j}(z_j)²`, with `β_{i,s,j}` the part of the
/// bound of Δ_s caused by subsystem j.
pub fn interconnection_residue(plans: &[Plan], i: usize, x: &[Vec<f64>]) -> f64 {
    let z = z_blocks(plans, x);
    plans[i]
        .bounds
        .iter()
        .map(|bound| {
            let per_j: f64 = (0..plans.len())
                .map(|j| {
                    let beta: f64 = bound
                        .terms
                        .iter()
                        .map(|t| {
                            let v = z[j][t.info.coordinate];
                            t.values[j]
                                * match t.info.kind {
                                    crate::design::TermKind::Sin => v.sin().abs(),
                                    crate::design::TermKind::Linear => v.abs(),
                                }
                        })
                        .sum();
                    beta * beta / plans[j].design.rho
                })
                .sum();
            bound.info.splits as f64 * per_j
        })
        .sum()
}

/// Interconnection values and disturbances applied to every subsystem.
#[derive(Clone, Debug, PartialEq)]
pub struct Exogenous {
    /// `delta[i][s]`: the value of Δ_s in subsystem i.
    pub delta: Vec<Vec<f64>>,
    /// `d[i]`.
    pub d: Vec<f64>,
}

/// The admissible interconnections and disturbances that make each `W_i'`
/// largest: `Δ_s = ±β_s(z)` with the sign of `∂W_i/∂x · ∂x'/∂Δ_s`, and the `d`
/// that maximizes `W_i' − n^d τ d²` (W_i' is affine in d).
pub fn worst_case(subs: &[&dyn Subsystem], plans: &[Plan], x: &[Vec<f64>]) -> Exogenous {
    let z = z_blocks(plans, x);
    let mut delta = Vec::new();
    let mut d = Vec::new();
    for (i, sub) in subs.iter().enumerate() {
        let xi = &x[i];
        let u = sub.control(xi);
        let ns = plans[i].bounds.len();
        let grad = sub.storage_gradient(xi);
        let zero = vec![0.0; ns];
        let base = sub.dynamics(xi, u, &zero, 0.0);
        let dot = |v: &[f64]| -> f64 { grad.iter().zip(v).zip(&base).map(|((g, a), b)| g * (a - b)).sum() };
        let deltas: Vec<f64> = (0..ns)
            .map(|s| {
                let mut e = zero.clone();
                e[s] = 1.0;
                let dir = dot(&sub.dynamics(xi, u, &e, 0.0));
                let beta = plans[i].bounds[s].value(&z);
                if dir >= 0.0 { beta } else { -beta }
            })
            .collect();
        let w1 = dot(&sub.dynamics(xi, u, &zero, 1.0));
        let nd_tau = plans[i].info.n_d as f64 * plans[i].design.tau;
        d.push(if nd_tau > 0.0 { w1 / (2.0 * nd_tau) } else { 0.0 });
        delta.push(deltas);
    }
    Exogenous { delta, d }
}

/// Slack of the dissipation inequalities at one global state.
#[derive(Clone, Debug, PartialEq)]
pub struct Dissipation {
    /// `bound_i − W_i'` of each subsystem's inequality (50)/(83): ≥ 0 when it holds.
    pub subsystem_slack: Vec<f64>,
    /// `Σ_i [−l_i λmin(Q_i)|z_i|² − 2Σ c ξ̃² + n^d τ d²] − Σ_i W_i'`, the summed
    /// inequality (56)/(92) after domination: ≥ 0 when it holds.
    pub total_slack: f64,
    /// Size of the terms involved, to judge rounding: slacks above `−1e-12·scale` hold.
    pub scale: f64,
    /// `W_i'` along the given dynamics.
    pub w_dot: Vec<f64>,
}

impl Dissipation {
    /// Whether every inequality holds up to rounding (`tol` relative to [`Self::scale`]).
    pub fn holds(&self, tol: f64) -> bool {
        let floor = -tol * self.scale;
        self.total_slack >= floor && self.subsystem_slack.iter().all(|&s| s >= floor)
    }
}

/// Evaluates both dissipation inequalities at `x` with the exogenous inputs `ex`.
pub fn dissipation(
    subs: &[&dyn Subsystem],
    plans: &[Plan],
    solution: &Solution,
    x: &[Vec<f64>],
    ex: &Exogenous,
) -> Dissipation {
    let mut subsystem_slack = Vec::new();
    let mut w_dot = Vec::new();
    let mut total_rhs = 0.0;
    let mut scale = 0.0;
    for (i, sub) in subs.iter().enumerate() {
        let xi = &x[i];
        let plan = &plans[i];
        let info = plan.info;
        let u = sub.control(xi);
        let grad = sub.storage_gradient(xi);
        let f = sub.dynamics(xi, u, &ex.delta[i], ex.d[i]);
        let wd: f64 = grad.iter().zip(&f).map(|(g, v)| g * v).sum();
        let residue = interconnection_residue(plans, i, x);
        let bound = sub.dissipation_bound(xi, ex.d[i], residue);
        subsystem_slack.push(bound - wd);
        w_dot.push(wd);
        let z2: f64 = xi[..info.kappa].iter().map(|v| v * v).sum();
        let mut rhs = -plan.design.l * solution.subsystems[i].lambda_min_q * z2;
        for m in 1..=info.r {
            let tilde = xi[info.kappa + m - 1] - sub.virtual_control(m, xi);
            rhs -= 2.0 * plan.design.c[m - 1] * tilde * tilde;
        }
        rhs += info.n_d as f64 * plan.design.tau * ex.d[i] * ex.d[i];
        total_rhs += rhs;
        scale +=
            grad.iter().zip(&f).map(|(g, v)| (g * v).abs()).sum::<f64>() + bound.abs() + residue + rhs.abs();
    }
    let total_slack = total_rhs - w_dot.iter().sum::<f64>();
    Dissipation {
        subsystem_slack,
        total_slack,
        scale,
        w_dot,
    }
}
