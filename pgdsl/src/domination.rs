//! The domination step (docs/theory.md §2, step r+1): solve every subsystem's
//! Riccati equation (39), then choose each K∞ weighting φ_i so that
//! `φ_i' zᵢᵀQᵢzᵢ` dominates every interconnection term that subsystem `i`'s
//! states cause in the others, with margin `l_i λmin(Q_i) |z_i|²`.
//!
//! After the exchange of indices the interconnection residue of the whole
//! system is `Σ_i ρ_i⁻¹ Σ_j Σ_s n_{j,s} β_{j,s,i}(z_i)²`, with β_{j,s,i} the
//! part of subsystem j's bound of Δ_s that depends on z_i. With T active
//! terms, `(Σ_t a_t)² ≤ T Σ_t a_t²`, and
//! - a linear weighting uses `sin² x ≤ x²` and groups terms by coordinate:
//!   `φ_i' = l_i + (ρ_i λmin(Q_i))⁻¹ Σ_j Σ_s n_{j,s} T max_l Σ_{t on l} coef_t²` — eq. (54);
//! - a sin weighting uses `sin² z_l ≤ |z|² ϖ(|z|) ≤ |z|² ϖ(η(V0))`:
//!   `φ_i' = l_i + K_i ϖ(η_i)`, `K_i = (ρ_i λmin(Q_i))⁻¹ Σ_j Σ_s n_{j,s} T Σ_t coef_t²` — eq. (90).

use std::collections::BTreeMap;

use nalgebra::DMatrix;

use crate::design::{DesignError, Plan, TermKind, WeightingKind};
use crate::linalg::symmetric_eigen_range;
use crate::riccati::solve_riccati;
use crate::weighting::Weighting;

/// The solved design of one subsystem.
#[derive(Clone, Debug, PartialEq)]
pub struct SubsystemSolution {
    /// Stabilizing solution of (39).
    pub p: DMatrix<f64>,
    /// Its normalised residual (see [`crate::riccati::Riccati::residual`]).
    pub riccati_residual: f64,
    pub lambda_min_q: f64,
    pub lambda_max_p: f64,
    pub weighting: Weighting,
}

/// The L2-gain level from d to y of eq. (59)–(60), in two conventions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mu {
    /// `max_i n^d_i τ_i · max_i |C_i| / min_i l_i λmin(Q_i)`: the paper's (60),
    /// which divides by 2π where `|C|² = 1/(4π²)` belongs; it reproduces the
    /// printed 0.63/(2π) and 0.94/(2π).
    pub paper: f64,
    /// `max_i n^d_i τ_i · max_i |C_i|² / min_i l_i λmin(Q_i)`: the level the
    /// dissipation inequality actually proves for `∫|y|² ≤ μ ∫|d|² + …`.
    pub l2: f64,
}

/// The interconnected design: every subsystem solved and dominated.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    pub subsystems: Vec<SubsystemSolution>,
    /// Σ_j ρ_j, a design-time constant every controller uses.
    pub sum_rho: f64,
    pub mu: Mu,
}

impl Solution {
    /// Solves (39) for every subsystem and performs the domination step.
    pub fn solve(plans: &[Plan]) -> Result<Self, DesignError> {
        if plans.is_empty() {
            return Err(DesignError::Empty);
        }
        let n = plans.len();
        for (j, plan) in plans.iter().enumerate() {
            for bound in &plan.bounds {
                for term in &bound.terms {
                    if term.values.len() != n {
                        return Err(DesignError::CoefficientLength {
                            subsystem: j + 1,
                            model: plan.info.name,
                            coefficient: term.info.coefficient,
                            expected: n,
                            got: term.values.len(),
                        });
                    }
                }
            }
        }
        let mut solved = Vec::with_capacity(n);
        for (i, plan) in plans.iter().enumerate() {
            let riccati =
                solve_riccati(&plan.a, &plan.b, &plan.design.q, plan.design.epsilon).map_err(|source| {
                    DesignError::Riccati {
                        subsystem: i + 1,
                        model: plan.info.name,
                        source,
                    }
                })?;
            let (lambda_min_q, _) =
                symmetric_eigen_range(&plan.design.q).map_err(|e| DesignError::QNotPositiveDefinite {
                    model: plan.info.name,
                    reason: e.to_string(),
                })?;
            let (_, lambda_max_p) = symmetric_eigen_range(&riccati.p).map_err(|e| DesignError::Riccati {
                subsystem: i + 1,
                model: plan.info.name,
                source: e.into(),
            })?;
            solved.push((riccati, lambda_min_q, lambda_max_p));
        }
        let sum_rho: f64 = plans.iter().map(|p| p.design.rho).sum();

        let mut subsystems = Vec::with_capacity(n);
        for (i, plan) in plans.iter().enumerate() {
            let (riccati, lambda_min_q, lambda_max_p) = &solved[i];
            let (linear, sin) = domination_sums(plans, i)?;
            let scale = 1.0 / (plan.design.rho * lambda_min_q);
            let weighting = match plan.info.weighting {
                WeightingKind::Linear => Weighting::linear(plan.design.l + scale * linear),
                WeightingKind::Sin => Weighting::sin(plan.design.l, scale * sin, *lambda_max_p),
            }
            .map_err(|e| DesignError::Weighting {
                subsystem: i + 1,
                model: plan.info.name,
                reason: e.to_string(),
            })?;
            subsystems.push(SubsystemSolution {
                p: riccati.p.clone(),
                riccati_residual: riccati.residual,
                lambda_min_q: *lambda_min_q,
                lambda_max_p: *lambda_max_p,
                weighting,
            });
        }

        let margin = plans
            .iter()
            .zip(&subsystems)
            .map(|(p, s)| p.design.l * s.lambda_min_q)
            .fold(f64::INFINITY, f64::min);
        let supply = plans
            .iter()
            .map(|p| p.info.n_d as f64 * p.design.tau)
            .fold(0.0, f64::max);
        let c2 = plans.iter().map(Plan::output_gain_sq).fold(0.0, f64::max);
        let mu = Mu {
            paper: supply * c2.sqrt() / margin,
            l2: supply * c2 / margin,
        };
        Ok(Solution {
            subsystems,
            sum_rho,
            mu,
        })
    }
}

/// For target subsystem `i`: `Σ_j Σ_s n T max_l Σ_{t on l} coef²` (linear
/// weighting) and `Σ_j Σ_s n T Σ_t coef²` (sin weighting), over the bound
/// terms of every subsystem j with a nonzero coefficient for `i`.
fn domination_sums(plans: &[Plan], i: usize) -> Result<(f64, f64), DesignError> {
    let target = &plans[i];
    let mut linear = 0.0;
    let mut sin = 0.0;
    for (j, plan) in plans.iter().enumerate() {
        for bound in &plan.bounds {
            let active: Vec<_> = bound.terms.iter().filter(|t| t.values[i] > 0.0).collect();
            if active.is_empty() {
                continue;
            }
            let t_count = active.len() as f64;
            let splits = bound.info.splits as f64;
            let mut by_coordinate: BTreeMap<usize, f64> = BTreeMap::new();
            for term in &active {
                let c = term.values[i];
                if term.info.coordinate >= target.info.kappa {
                    return Err(DesignError::CoordinateOutOfRange {
                        target: i + 1,
                        from: j + 1,
                        interconnection: bound.info.name,
                        coordinate: term.info.coordinate,
                        kappa: target.info.kappa,
                    });
                }
                if target.info.weighting == WeightingKind::Sin && term.info.kind == TermKind::Linear {
                    return Err(DesignError::LinearTermOnSinWeighting {
                        target: i + 1,
                        target_model: target.info.name,
                        from: j + 1,
                        interconnection: bound.info.name,
                        coefficient: term.info.coefficient,
                        coordinate: term.info.coordinate,
                        value: c,
                    });
                }
                *by_coordinate.entry(term.info.coordinate).or_insert(0.0) += c * c;
                sin += splits * t_count * c * c;
            }
            let worst = by_coordinate.values().copied().fold(0.0, f64::max);
            linear += splits * t_count * worst;
        }
    }
    Ok((linear, sin))
}
