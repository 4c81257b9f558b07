//! The contract between generated code and the runtime. Not a public API:
//! only `backstepping!` calls these, and they may change with it.

use nalgebra::DMatrix;

use crate::design::{BoundTerm, Design, DesignError, InterconnectionBound, ModelInfo, Plan, WeightingKind};
use crate::domination::SubsystemSolution;
use crate::linalg::symmetric_eigen_range;
use crate::model::Gains;
use crate::weighting::Weighting;

fn positive(model: &'static str, name: &'static str, value: f64) -> Result<(), DesignError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DesignError::InvalidConstant { model, name, value })
    }
}

fn finite(model: &'static str, what: impl Fn() -> String, values: &[f64]) -> Result<(), DesignError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(DesignError::NonFiniteModel {
            model,
            what: what(),
            value,
        }),
        None => Ok(()),
    }
}

fn check_design(info: &ModelInfo, design: &Design) -> Result<(), DesignError> {
    let m = info.name;
    positive(m, "epsilon", design.epsilon)?;
    positive(m, "rho", design.rho)?;
    positive(m, "tau", design.tau)?;
    positive(m, "l", design.l)?;
    if design.c.len() != info.r {
        return Err(DesignError::ChainConstants {
            model: m,
            expected: info.r,
            got: design.c.len(),
        });
    }
    for &c in &design.c {
        positive(m, "c", c)?;
    }
    let q = &design.q;
    if q.nrows() != info.kappa || q.ncols() != info.kappa {
        return Err(DesignError::QShape {
            model: m,
            rows: q.nrows(),
            cols: q.ncols(),
            kappa: info.kappa,
        });
    }
    match symmetric_eigen_range(q) {
        Ok((lo, _)) if lo > 0.0 => Ok(()),
        Ok((lo, _)) => Err(DesignError::QNotPositiveDefinite {
            model: m,
            reason: format!("λmin(Q) = {lo}"),
        }),
        Err(e) => Err(DesignError::QNotPositiveDefinite {
            model: m,
            reason: e.to_string(),
        }),
    }
}

/// Checks that every chain gain `b_m` is finite and nonzero.
pub fn check_chain_gains(info: &'static ModelInfo, gains: &[f64]) -> Result<(), DesignError> {
    for (m, &g) in gains.iter().enumerate() {
        if !g.is_finite() || g == 0.0 {
            return Err(DesignError::ZeroChainGain {
                model: info.name,
                m: m + 1,
                state: info.states[info.kappa + m],
                value: g,
            });
        }
    }
    Ok(())
}

/// Builds the checked [`Plan`] of one subsystem.
#[allow(clippy::too_many_arguments)]
/// A declared parameter constraint, `name op bound` (`h > 0`): a NaN
/// satisfies none.
pub fn check_param(
    info: &'static ModelInfo,
    param: &'static str,
    value: f64,
    op: &'static str,
    bound: f64,
) -> Result<(), DesignError> {
    let holds = match op {
        ">" => value > bound,
        ">=" => value >= bound,
        "<" => value < bound,
        "<=" => value <= bound,
        "!=" => value != bound && !value.is_nan(),
        _ => unreachable!("the macro emits only > >= < <= !="),
    };
    if holds {
        return Ok(());
    }
    Err(DesignError::ParamConstraint {
        model: info.name,
        param,
        value,
        op,
        bound,
    })
}

pub fn plan(
    info: &'static ModelInfo,
    a: &[f64],
    b: &[f64],
    chain_gains: &[f64],
    output_row: &[f64],
    design: &Design,
    coefficients: &[(&'static str, &[f64])],
) -> Result<Plan, DesignError> {
    let m = info.name;
    check_design(info, design)?;
    finite(m, || "an entry of A".into(), a)?;
    finite(m, || "an entry of B".into(), b)?;
    finite(m, || "an entry of the output row C".into(), output_row)?;
    check_chain_gains(info, chain_gains)?;
    let mut bounds = Vec::with_capacity(info.interconnections.len());
    for inter in info.interconnections {
        let mut terms = Vec::with_capacity(inter.terms.len());
        for term in inter.terms {
            let values = coefficients
                .iter()
                .find(|(name, _)| *name == term.coefficient)
                .map(|(_, v)| v.to_vec())
                .unwrap_or_default();
            if let Some((index, &value)) = values
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
            {
                return Err(DesignError::BadCoefficient {
                    model: m,
                    coefficient: term.coefficient,
                    index,
                    value,
                });
            }
            terms.push(BoundTerm { info: *term, values });
        }
        bounds.push(InterconnectionBound { info: *inter, terms });
    }
    let k = info.kappa;
    Ok(Plan {
        info,
        a: DMatrix::from_row_slice(k, k, a),
        b: DMatrix::from_column_slice(k, 1, b),
        chain_gains: chain_gains.to_vec(),
        output_row: output_row.to_vec(),
        design: design.clone(),
        bounds,
    })
}

/// The design values of one subsystem as the generated code reads them.
pub fn gains<const K: usize, const R: usize>(
    info: &'static ModelInfo,
    design: &Design,
    solution: &SubsystemSolution,
    sum_rho: f64,
) -> Result<Gains<K, R>, DesignError> {
    check_design(info, design)?;
    if solution.p.nrows() != K || solution.p.ncols() != K {
        return Err(DesignError::SolutionShape {
            model: info.name,
            expected: K,
            got: solution.p.nrows(),
        });
    }
    if !(sum_rho.is_finite() && sum_rho > 0.0) {
        return Err(DesignError::InvalidSumRho {
            model: info.name,
            value: sum_rho,
        });
    }
    let mut p = [[0.0; K]; K];
    let mut q = [[0.0; K]; K];
    for i in 0..K {
        for j in 0..K {
            p[i][j] = solution.p[(i, j)];
            q[i][j] = design.q[(i, j)];
        }
    }
    let mut c = [0.0; R];
    c.copy_from_slice(&design.c);
    Ok(Gains {
        p,
        q,
        epsilon: design.epsilon,
        rho: design.rho,
        tau: design.tau,
        l: design.l,
        sum_rho,
        c,
    })
}

fn kind(w: &Weighting) -> WeightingKind {
    match w {
        Weighting::Linear { .. } => WeightingKind::Linear,
        Weighting::Sin { .. } => WeightingKind::Sin,
    }
}

/// φ' of a linear weighting.
pub fn linear_weighting(info: &'static ModelInfo, w: &Weighting) -> Result<f64, DesignError> {
    match *w {
        Weighting::Linear { phi_p } => Ok(phi_p),
        _ => Err(DesignError::WeightingMismatch {
            model: info.name,
            expected: WeightingKind::Linear,
            got: kind(w),
        }),
    }
}

/// `(l, K, λmax)` of a sin-type weighting.
pub fn sin_weighting(info: &'static ModelInfo, w: &Weighting) -> Result<(f64, f64, f64), DesignError> {
    match *w {
        Weighting::Sin { l, k, lambda_max } => Ok((l, k, lambda_max)),
        _ => Err(DesignError::WeightingMismatch {
            model: info.name,
            expected: WeightingKind::Sin,
            got: kind(w),
        }),
    }
}

/// A slice as the fixed-size state of a model.
///
/// # Panics
///
/// If the length is not `N`.
pub fn state<const N: usize>(x: &[f64]) -> &[f64; N] {
    x.try_into()
        .unwrap_or_else(|_| panic!("expected a slice of length {N}, got {}", x.len()))
}

/// `Σ_k coeffs[k] x^k` by Horner's rule (the emitted series of ϖ and its integral).
///
/// Inlined into the generated laws: the coefficients are constants there, so the loop unrolls
/// and the independent series of a law (φ′, φ″, φ‴ at one `V0`) interleave. Each series is
/// the same chain of multiplies and adds either way.
#[inline]
pub fn horner(x: f64, coeffs: &[f64]) -> f64 {
    coeffs.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

/// `sign(x)` with `sign(0) = 0`: the a.e. derivative of `|x|`.
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}
