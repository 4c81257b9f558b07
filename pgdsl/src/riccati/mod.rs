//! The algebraic Riccati equation of step 0, eq. (39):
//!
//! ```text
//! AᵀP + PA − 2ε P B Bᵀ P + Q = 0,      P = Pᵀ ≻ 0,   A − 2ε B Bᵀ P Hurwitz.
//! ```
//!
//! This is the standard continuous-time algebraic Riccati equation (CARE) with input weight
//! R = 1/(2ε). Write `S := 2ε B Bᵀ` throughout. The solution is the `P` of `V0 = zᵀPz`
//! (docs/theory.md §2, step 0); the paper's P matrices of (93) and (101) come back out of
//! [`solve_riccati`] (see the tests).
//!
//! Method (no crate implements it, so it is written here):
//! 1. Balance the Hamiltonian by the substitution P = P̃/γ (below), so that its two
//!    off-diagonal blocks have equal norm.
//! 2. Matrix sign function of the Hamiltonian `H = [[A, −S], [−Q, −Aᵀ]]` by the Newton
//!    iteration with determinant scaling, `Z ← (Z/c + c Z⁻¹)/2`, `c = |det Z|^{1/(2n)}`.
//! 3. The stable invariant subspace `ker(sign H + I)` is the graph `range [I; P]`; P solves an
//!    overdetermined (2n×n) linear system, solved in the least-squares sense by SVD.
//! 4. Newton–Kleinman refinement on the unbalanced equation (one Lyapunov equation per step)
//!    while the residual decreases, then symmetrize.
//! 5. A-posteriori checks: closed loop Hurwitz beyond rounding level, P positive definite,
//!    residual small (see [`solve_riccati`] for the exact acceptance rule).
//!
//! An ordered real Schur form would be the textbook alternative to step 2, but nalgebra's Schur
//! decomposition cannot reorder eigenvalues.

use nalgebra::DMatrix;
use thiserror::Error;

use crate::linalg::{
    self, LinalgError, asymmetry, first_non_finite, spectral_abscissa, symmetrize, symmetry_tolerance,
};

mod refine;
mod sign;
#[cfg(test)]
mod tests;

use refine::{certified_hurwitz, closed_loop, newton_kleinman, normalised_residual, term_relative_residual};
use sign::{hamiltonian, matrix_sign, stable_graph};

/// Largest accepted normalised residual (see [`Riccati::residual`]), unless the term-relative
/// residual is below [`RELATIVE_RESIDUAL_TOLERANCE`].
pub const RESIDUAL_TOLERANCE: f64 = 1e-10;

/// Largest accepted term-relative residual
/// `‖R(P)‖_F / (2‖A‖_F‖P‖_F + ‖S‖_F‖P‖_F² + ‖Q‖_F)`, `S = 2εBBᵀ`, unless the normalised
/// residual is below [`RESIDUAL_TOLERANCE`]. The refinement reaches O(ε) ≈ 2·10⁻¹⁶; this
/// allows four decades of slack.
pub const RELATIVE_RESIDUAL_TOLERANCE: f64 = 1e-12;

/// Stabilizing solution of eq. (39), with its a-posteriori quality measures.
#[derive(Clone, Debug, PartialEq)]
pub struct Riccati {
    /// P = Pᵀ ≻ 0 solving eq. (39).
    pub p: DMatrix<f64>,
    /// Normalised residual `‖AᵀP + PA − 2εPBBᵀP + Q‖_F / max(1, ‖Q‖_F)`.
    ///
    /// Relative to ‖Q‖ because Q is the only inhomogeneous term (P scales with it), but
    /// absolute for ‖Q‖ < 1 so that a tiny or zero Q does not turn rounding noise into a large
    /// relative error. It is a backward error: with R the residual matrix, P solves (39)
    /// exactly with Q replaced by Q − R, so V0 = zᵀPz keeps its Lyapunov property as long as
    /// ‖R‖ is well below λmin(Q).
    pub residual: f64,
    /// Spectral abscissa of the closed loop `A − 2εBBᵀP` (negative: Hurwitz).
    pub closed_loop_abscissa: f64,
}

/// Why eq. (39) could not be solved.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RiccatiError {
    /// A, B or Q has the wrong shape.
    #[error("`{name}` is {rows}×{cols}, expected {expected}")]
    DimensionMismatch {
        name: &'static str,
        rows: usize,
        cols: usize,
        expected: String,
    },
    /// An entry of A, B or Q is NaN or infinite.
    #[error("`{name}[({row}, {col})]` = {value} is not finite")]
    NonFinite {
        name: &'static str,
        row: usize,
        col: usize,
        value: f64,
    },
    /// ε must be finite and positive.
    #[error("ε must be finite and > 0, got {epsilon}")]
    InvalidEpsilon { epsilon: f64 },
    /// Q is not symmetric to [`linalg::SYMMETRY_RTOL`].
    #[error("`Q` is not symmetric: max |q_ij − q_ji| = {asymmetry:e} exceeds {tolerance:e}")]
    QNotSymmetric { asymmetry: f64, tolerance: f64 },
    /// Q has a negative eigenvalue beyond rounding level.
    #[error("`Q` is not positive semidefinite: λmin(Q) = {lambda_min:e}")]
    QNotPositiveSemidefinite { lambda_min: f64 },
    /// No stabilizing solution exists (or none could be found): (A, B) is not stabilizable, or
    /// the Hamiltonian has eigenvalues on the imaginary axis.
    #[error("no stabilizing solution: {reason}")]
    NoStabilizingSolution { reason: String },
    /// The computed P is not (numerically) positive definite; possible when Q is only
    /// semidefinite and (Q, A) has unobservable stable modes.
    #[error("the computed `P` is not positive definite: λmin(P) = {lambda_min:e}")]
    NotPositiveDefinite { lambda_min: f64 },
    /// The computed P does not make `A − 2εBBᵀP` Hurwitz with a margin above rounding level
    /// (n·ε·‖A − 2εBBᵀP‖_F).
    #[error(
        "the closed loop A − 2εBBᵀP is not Hurwitz beyond rounding level: spectral abscissa \
         {abscissa:e}"
    )]
    NotStabilizing { abscissa: f64 },
    /// The final residual exceeds both [`RESIDUAL_TOLERANCE`] (normalised, see
    /// [`Riccati::residual`]) and [`RELATIVE_RESIDUAL_TOLERANCE`] (relative to the size of the
    /// terms of (39)).
    #[error(
        "inaccurate solution: normalised residual {residual:e} exceeds {RESIDUAL_TOLERANCE:e} \
         and term-relative residual {relative_residual:e} exceeds {RELATIVE_RESIDUAL_TOLERANCE:e}"
    )]
    Inaccurate { residual: f64, relative_residual: f64 },
    /// An internal eigenvalue computation failed to converge.
    #[error(transparent)]
    Linalg(#[from] LinalgError),
}

/// Stabilizing solution of eq. (39), `AᵀP + PA − 2εPBBᵀP + Q = 0`.
///
/// * `a`: n×n with n ≥ 1 (the z-block matrix A, κ = n);
/// * `b`: n×m with m ≥ 1 (a single column in the synthesis; any m is accepted);
/// * `q`: n×n, symmetric positive semidefinite (Qᵀ = Q ≻ 0 in the design);
/// * `epsilon`: ε > 0.
///
/// On success P is symmetric and numerically positive definite, `A − 2εBBᵀP` is Hurwitz with
/// its spectral abscissa beyond rounding level (n·ε·‖A − 2εBBᵀP‖_F), and either the
/// normalised residual is at most [`RESIDUAL_TOLERANCE`] or the term-relative residual is at
/// most [`RELATIVE_RESIDUAL_TOLERANCE`]. The second case covers ill-conditioned problems
/// (weakly controllable unstable or lightly damped uncontrollable modes, ‖P‖ ≫ 1), where
/// rounding alone lifts the normalised residual; there, compare [`Riccati::residual`] with
/// λmin(Q)/‖Q‖_F before relying on P. Never panics on any input.
pub fn solve_riccati(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    epsilon: f64,
) -> Result<Riccati, RiccatiError> {
    validate(a, b, q, epsilon)?;
    let n = a.nrows();
    let s = b * b.transpose() * (2.0 * epsilon);

    // Step 1. P = P̃/γ turns (39) into AᵀP̃ + P̃A − P̃(S/γ)P̃ + γQ = 0. γ = √(‖S‖/‖Q‖) equalises
    // the off-diagonal blocks of the Hamiltonian. Without it, data like the paper's
    // (‖S‖ ≈ 4·10⁴, ‖Q‖ ≈ 1) give a needlessly ill-conditioned sign iteration.
    let (s_norm, q_norm) = (s.norm(), q.norm());
    let gamma = if s_norm > 0.0 && q_norm > 0.0 {
        (s_norm / q_norm).sqrt()
    } else {
        1.0
    };
    let hamiltonian = hamiltonian(a, &(&s / gamma), &(q * gamma));

    // Steps 2 and 3.
    let sign = matrix_sign(&hamiltonian).map_err(|reason| RiccatiError::NoStabilizingSolution { reason })?;
    let p_scaled = stable_graph(&sign, n).map_err(|reason| RiccatiError::NoStabilizingSolution { reason })?;
    let p0 = symmetrize(&(p_scaled / gamma));

    // The refinement is a Newton iteration for the stabilizing solution only if it starts from
    // a stabilizing P; a non-stabilizing P here means the Hamiltonian's spectrum was split
    // wrongly, i.e. eigenvalues sit on (or within rounding of) the imaginary axis.
    let closed_loop0 = closed_loop(a, &s, &p0);
    let abscissa0 = spectral_abscissa(&closed_loop0);
    if !certified_hurwitz(&closed_loop0, abscissa0) {
        return Err(RiccatiError::NoStabilizingSolution {
            reason: format!(
                "the stable subspace found by the sign iteration does not stabilize the closed \
                 loop (spectral abscissa {abscissa0:e}): the Hamiltonian has eigenvalues on or \
                 within rounding of the imaginary axis"
            ),
        });
    }

    // Step 4.
    let p = newton_kleinman(a, &s, q, p0);
    let residual = normalised_residual(a, &s, q, &p);
    let a_cl = closed_loop(a, &s, &p);
    let closed_loop_abscissa = spectral_abscissa(&a_cl);
    if !certified_hurwitz(&a_cl, closed_loop_abscissa) {
        return Err(RiccatiError::NotStabilizing {
            abscissa: closed_loop_abscissa,
        });
    }
    let (lambda_min, lambda_max) = linalg::symmetric_eigen_range(&p)?;
    // Numerically positive definite: λmin above the rounding level n·ε·λmax of the eigenvalue
    // computation, not merely above zero.
    if lambda_min <= n as f64 * f64::EPSILON * lambda_max {
        return Err(RiccatiError::NotPositiveDefinite { lambda_min });
    }
    // Accept a residual that is small against Q (the documented measure) or at rounding
    // level against the terms it is computed from: for weakly controllable unstable modes ‖P‖
    // is large, and rounding alone lifts the normalised residual to about ε‖S‖‖P‖²/‖Q‖,
    // although P is then as accurate as the data allow. NaN fails both tests.
    let relative_residual = term_relative_residual(a, &s, q, &p);
    if !(residual <= RESIDUAL_TOLERANCE || relative_residual <= RELATIVE_RESIDUAL_TOLERANCE) {
        return Err(RiccatiError::Inaccurate {
            residual,
            relative_residual,
        });
    }
    Ok(Riccati {
        p,
        residual,
        closed_loop_abscissa,
    })
}

/// Checks the shapes, finiteness, ε, and symmetry and semidefiniteness of Q.
fn validate(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, epsilon: f64) -> Result<(), RiccatiError> {
    let n = a.nrows();
    if !a.is_square() || n == 0 {
        return Err(RiccatiError::DimensionMismatch {
            name: "A",
            rows: a.nrows(),
            cols: a.ncols(),
            expected: "a non-empty square matrix".to_owned(),
        });
    }
    if b.nrows() != n || b.ncols() == 0 {
        return Err(RiccatiError::DimensionMismatch {
            name: "B",
            rows: b.nrows(),
            cols: b.ncols(),
            expected: format!("{n}×m with m ≥ 1"),
        });
    }
    if q.shape() != (n, n) {
        return Err(RiccatiError::DimensionMismatch {
            name: "Q",
            rows: q.nrows(),
            cols: q.ncols(),
            expected: format!("{n}×{n}"),
        });
    }
    for (name, m) in [("A", a), ("B", b), ("Q", q)] {
        if let Some((row, col, value)) = first_non_finite(m) {
            return Err(RiccatiError::NonFinite {
                name,
                row,
                col,
                value,
            });
        }
    }
    if !epsilon.is_finite() || epsilon <= 0.0 {
        return Err(RiccatiError::InvalidEpsilon { epsilon });
    }
    let (asym, tolerance) = (asymmetry(q), symmetry_tolerance(q));
    if asym > tolerance {
        return Err(RiccatiError::QNotSymmetric {
            asymmetry: asym,
            tolerance,
        });
    }
    let (lambda_min, _) = linalg::symmetric_eigen_range(q)?;
    // Same rounding allowance as the symmetry test: MᵀM with singular M may come out with
    // λmin ≈ −ε‖Q‖.
    if lambda_min < -symmetry_tolerance(q) {
        return Err(RiccatiError::QNotPositiveSemidefinite { lambda_min });
    }
    Ok(())
}
