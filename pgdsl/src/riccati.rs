//! The algebraic Riccati equation of step 0, eq. (39):
//!
//! ```text
//! AᵀP + PA − 2ε P B Bᵀ P + Q = 0,      P = Pᵀ ≻ 0,   A − 2ε B Bᵀ P Hurwitz.
//! ```
//!
//! This is the standard continuous-time algebraic Riccati equation (CARE) with input weight
//! R = 1/(2ε). Write `S := 2ε B Bᵀ` throughout. The solution is the `P` of `V0 = zᵀPz`
//! (synthesis §2, step 0); the paper's P matrices of (93) and (101) come back out of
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

use nalgebra::{DMatrix, SVD};
use thiserror::Error;

use crate::linalg::{
    self, LinalgError, asymmetry, first_non_finite, solve_lyapunov, spectral_abscissa, symmetrize,
    symmetry_tolerance,
};

/// Largest accepted normalised residual (see [`Riccati::residual`]), unless the term-relative
/// residual is below [`RELATIVE_RESIDUAL_TOLERANCE`].
pub const RESIDUAL_TOLERANCE: f64 = 1e-10;

/// Largest accepted term-relative residual
/// `‖R(P)‖_F / (2‖A‖_F‖P‖_F + ‖S‖_F‖P‖_F² + ‖Q‖_F)`, `S = 2εBBᵀ`, unless the normalised
/// residual is below [`RESIDUAL_TOLERANCE`]. The refinement reaches O(ε) ≈ 2·10⁻¹⁶; this
/// allows four decades of slack.
pub const RELATIVE_RESIDUAL_TOLERANCE: f64 = 1e-12;

/// Iteration cap of the sign iteration. With determinant scaling it converges in 10–20 steps
/// unless the Hamiltonian has eigenvalues on or very near the imaginary axis, where it cannot
/// converge at all.
const MAX_SIGN_STEPS: usize = 100;

/// Relative change `‖Z_{k+1} − Z_k‖_F / ‖Z_{k+1}‖_F` below which the sign iteration has
/// converged. Convergence is quadratic, so the iterate is then accurate to rounding level; any
/// remaining error is removed by the Newton–Kleinman refinement.
const SIGN_TOL: f64 = 1e-12;

/// Relative change below which scaling is switched off: near convergence `c → 1` and scaling
/// only perturbs the quadratic convergence of the unscaled iteration.
const SIGN_SCALING_OFF: f64 = 1e-2;

/// Relative change below which a non-decreasing change means stagnation at the rounding level of
/// an ill-conditioned problem, which is accepted as convergence (the refinement takes over).
const SIGN_STAGNATION: f64 = 1e-6;

/// The least-squares system of step 3 is rank deficient, and the stable subspace not a graph,
/// when its singular values spread beyond this ratio.
const GRAPH_RCOND: f64 = 1e-12;

/// Iteration cap of the Newton–Kleinman refinement; it normally stops after 1–3 steps, when the
/// residual stops decreasing.
const MAX_NEWTON_STEPS: usize = 20;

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

/// The Hamiltonian matrix `[[A, −S], [−Q, −Aᵀ]]` of eq. (39); its stable invariant subspace is
/// `range [I; P]` for the stabilizing P.
fn hamiltonian(a: &DMatrix<f64>, s: &DMatrix<f64>, q: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&-s);
    h.view_mut((n, 0), (n, n)).copy_from(&-q);
    h.view_mut((n, n), (n, n)).copy_from(&-a.transpose());
    h
}

/// `sign(H)` by the scaled Newton iteration `Z ← (Z/c + c Z⁻¹)/2`, `c = |det Z|^{1/dim}`.
///
/// Errors (as the reason string of [`RiccatiError::NoStabilizingSolution`]) on a singular or
/// non-finite iterate and on non-convergence, both symptoms of eigenvalues on the imaginary
/// axis: an imaginary eigenvalue iω maps to i(ω − 1/ω)/2, still imaginary, forever.
fn matrix_sign(h: &DMatrix<f64>) -> Result<DMatrix<f64>, String> {
    let dim = h.nrows();
    let mut z = h.clone();
    let mut scaling = true;
    let mut previous_change = f64::INFINITY;
    for step in 0..MAX_SIGN_STEPS {
        let lu = z.clone().lu();
        let singular = || {
            format!(
                "the sign iteration of the Hamiltonian met a singular iterate at step {step} \
                 (an eigenvalue on the imaginary axis, e.g. an uncontrollable marginal mode)"
            )
        };
        let inverse = lu.try_inverse().ok_or_else(singular)?;
        let next = if scaling {
            // log|det Z| from the LU diagonal: |det Z| itself over- or underflows easily.
            let log_abs_det: f64 = lu.u().diagonal().iter().map(|d| d.abs().ln()).sum();
            let c = (log_abs_det / dim as f64).exp();
            (&z / c + inverse * c) * 0.5
        } else {
            (&z + inverse) * 0.5
        };
        if first_non_finite(&next).is_some() {
            return Err(singular());
        }
        let change = (&next - &z).norm() / next.norm();
        z = next;
        if change <= SIGN_TOL || (!scaling && change < SIGN_STAGNATION && change >= previous_change) {
            return Ok(z);
        }
        if change < SIGN_SCALING_OFF {
            scaling = false;
        }
        previous_change = change;
    }
    Err(format!(
        "the sign iteration of the Hamiltonian did not converge in {MAX_SIGN_STEPS} steps \
         (last relative change {previous_change:.1e}): eigenvalues on or near the imaginary axis"
    ))
}

/// P̃ from `(sign H + I) [I; P̃] = 0`, i.e. the least-squares solution of
/// `[W12; W22 + I] P̃ = −[W11 + I; W21]` with `W = sign H`.
///
/// Rank deficiency means the stable subspace is not a graph over the state coordinates, which
/// happens when (A, B) has an unstable uncontrollable mode.
fn stable_graph(sign: &DMatrix<f64>, n: usize) -> Result<DMatrix<f64>, String> {
    let mut w_plus_i = sign.clone();
    for i in 0..2 * n {
        w_plus_i[(i, i)] += 1.0;
    }
    let lhs = w_plus_i.columns(n, n).into_owned();
    let rhs = -w_plus_i.columns(0, n).into_owned();
    let not_a_graph = || {
        "the stable invariant subspace of the Hamiltonian is not the graph of a matrix P \
         ((A, B) is not stabilizable: an unstable mode is uncontrollable)"
            .to_owned()
    };
    let svd = SVD::try_new(lhs, true, true, f64::EPSILON, 1000 * (n + 1))
        .ok_or_else(|| "the SVD of the stable-subspace system did not converge".to_owned())?;
    let sigma = &svd.singular_values;
    let (sigma_min, sigma_max) = (sigma.min(), sigma.max());
    if sigma_max == 0.0 || sigma_min <= GRAPH_RCOND * sigma_max {
        return Err(not_a_graph());
    }
    let p = svd
        .solve(&rhs, GRAPH_RCOND * sigma_max)
        .map_err(|e| format!("least-squares solve failed: {e}"))?;
    if first_non_finite(&p).is_some() {
        return Err(not_a_graph());
    }
    Ok(p)
}

/// Whether the spectral abscissa α of `a_cl` certifies it Hurwitz: α < −n·ε·‖a_cl‖_F.
///
/// Rounding perturbs the eigenvalues of the computed closed loop by at least about ε‖a_cl‖, so
/// a real part closer to the axis than that cannot be told apart from a marginal mode; for
/// example an undamped uncontrollable oscillator comes out with abscissa ≈ +1e-17 or −1e-17
/// depending on rounding, and must be rejected either way.
fn certified_hurwitz(a_cl: &DMatrix<f64>, abscissa: f64) -> bool {
    let margin = a_cl.nrows() as f64 * f64::EPSILON * a_cl.norm();
    abscissa < -margin
}

/// `A − S P`.
fn closed_loop(a: &DMatrix<f64>, s: &DMatrix<f64>, p: &DMatrix<f64>) -> DMatrix<f64> {
    a - s * p
}

/// `R(P) = AᵀP + PA − PSP + Q`, symmetrized.
fn residual_matrix(a: &DMatrix<f64>, s: &DMatrix<f64>, q: &DMatrix<f64>, p: &DMatrix<f64>) -> DMatrix<f64> {
    let ap = a.transpose() * p;
    symmetrize(&(&ap + ap.transpose() - p * s * p + q))
}

/// `‖R(P)‖_F / max(1, ‖Q‖_F)`, the measure documented at [`Riccati::residual`].
fn normalised_residual(a: &DMatrix<f64>, s: &DMatrix<f64>, q: &DMatrix<f64>, p: &DMatrix<f64>) -> f64 {
    residual_matrix(a, s, q, p).norm() / q.norm().max(1.0)
}

/// `‖R(P)‖_F / (2‖A‖_F‖P‖_F + ‖S‖_F‖P‖_F² + ‖Q‖_F)`: the residual against the size of the terms
/// it is computed from, O(ε) for a solution exact up to rounding, however large P is.
fn term_relative_residual(a: &DMatrix<f64>, s: &DMatrix<f64>, q: &DMatrix<f64>, p: &DMatrix<f64>) -> f64 {
    let p_norm = p.norm();
    let terms = 2.0 * a.norm() * p_norm + s.norm() * p_norm * p_norm + q.norm();
    let r = residual_matrix(a, s, q, p).norm();
    if terms > 0.0 { r / terms } else { r }
}

/// Newton–Kleinman refinement of a stabilizing P.
///
/// Newton's method on R(P) = 0: with `A_k = A − S P_k`, the correction Δ solves
/// `A_kᵀΔ + ΔA_k + R(P_k) = 0`, `P_{k+1} = P_k + Δ`. (This correction form is algebraically
/// Kleinman's `A_kᵀP_{k+1} + P_{k+1}A_k + Q + P_kSP_k = 0`, but it works on the residual, so it
/// refines to rounding level instead of recomputing P from scratch.) Steps are taken while they
/// reduce the residual; a step that does not, or whose Lyapunov equation is singular, is
/// discarded and the best P so far returned. The caller judges the final accuracy.
fn newton_kleinman(
    a: &DMatrix<f64>,
    s: &DMatrix<f64>,
    q: &DMatrix<f64>,
    mut p: DMatrix<f64>,
) -> DMatrix<f64> {
    let mut residual = normalised_residual(a, s, q, &p);
    for _ in 0..MAX_NEWTON_STEPS {
        if residual == 0.0 {
            break;
        }
        let r = residual_matrix(a, s, q, &p);
        let Ok(delta) = solve_lyapunov(&closed_loop(a, s, &p), &r) else {
            break;
        };
        let candidate = symmetrize(&(&p + delta));
        let candidate_residual = normalised_residual(a, s, q, &candidate);
        // Also stops on NaN.
        if candidate_residual.is_nan() || candidate_residual >= residual {
            break;
        }
        p = candidate;
        residual = candidate_residual;
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Synchronous speed ω0 = 314.159 rad/s (100π as rounded in Table 1).
    const OMEGA0: f64 = 314.159;

    fn col(values: &[f64]) -> DMatrix<f64> {
        DMatrix::from_column_slice(values.len(), 1, values)
    }

    /// The swing-equation block `A = [[0, 1], [0, −D/(2H)]]` of (33) and (63).
    fn swing_a(h: f64, d: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -d / (2.0 * h)])
    }

    fn round4(x: f64) -> f64 {
        (x * 1e4).round() / 1e4
    }

    fn assert_rounds_to(p: &DMatrix<f64>, expected: [[f64; 2]; 2]) {
        for i in 0..2 {
            for j in 0..2 {
                assert_eq!(
                    round4(p[(i, j)]),
                    expected[i][j],
                    "P[({i}, {j})] = {} does not round to {}",
                    p[(i, j)],
                    expected[i][j]
                );
            }
        }
    }

    /// The exact identity b·p12 = √(q/(2ε)) of the swing structure: the (1,1) entry of (39)
    /// reads −2ε (b p12)² + q = 0 because the first column of A vanishes.
    fn assert_p12_identity(p: &DMatrix<f64>, b: f64, q: f64, epsilon: f64) {
        let lhs = b.abs() * p[(0, 1)];
        let rhs = (q / (2.0 * epsilon)).sqrt();
        assert!(
            ((lhs - rhs) / rhs).abs() < 1e-12,
            "b·p12 = {lhs}, √(q/2ε) = {rhs}"
        );
    }

    fn paper_case(h: f64, d: f64, b_sign: f64, epsilon: f64) -> Riccati {
        let b = b_sign * OMEGA0 / (2.0 * h);
        let q = DMatrix::identity(2, 2) * 0.8;
        let sol = solve_riccati(&swing_a(h, d), &col(&[0.0, b]), &q, epsilon).unwrap();
        eprintln!(
            "H = {h}, D = {d}, ε = {epsilon}: P = {:?}, residual {:e}, abscissa {}",
            sol.p.as_slice(),
            sol.residual,
            sol.closed_loop_abscissa
        );
        assert!(sol.residual < 1e-12);
        assert!(sol.closed_loop_abscissa < 0.0);
        assert_p12_identity(&sol.p, b, 0.8, epsilon);
        sol
    }

    #[test]
    fn excitation_loop_reproduces_eq_93() {
        // B = [0, −ω0/(2H)]ᵀ, Q = 0.8 I, ε = 14; generator 1: H = 4, D = 5; generator 2:
        // H = 5.1, D = 3.
        let g1 = paper_case(4.0, 5.0, -1.0, 14.0);
        assert_rounds_to(&g1.p, [[0.8043, 0.0043], [0.0043, 0.0043]]);
        let g2 = paper_case(5.1, 3.0, -1.0, 14.0);
        assert_rounds_to(&g2.p, [[0.8055, 0.0055], [0.0055, 0.0055]]);
    }

    #[test]
    fn steam_valve_loop_reproduces_eq_101() {
        // Same A, B = [0, +ω0/(2H)]ᵀ, ε = 20.
        let g1 = paper_case(4.0, 5.0, 1.0, 20.0);
        assert_rounds_to(&g1.p, [[0.8036, 0.0036], [0.0036, 0.0036]]);
        let g2 = paper_case(5.1, 3.0, 1.0, 20.0);
        assert_rounds_to(&g2.p, [[0.8046, 0.0046], [0.0046, 0.0046]]);
    }

    #[test]
    fn sign_of_b_does_not_matter() {
        // (39) depends on B only through BBᵀ.
        let a = swing_a(4.0, 5.0);
        let q = DMatrix::identity(2, 2) * 0.8;
        let b = OMEGA0 / 8.0;
        let minus = solve_riccati(&a, &col(&[0.0, -b]), &q, 14.0).unwrap();
        let plus = solve_riccati(&a, &col(&[0.0, b]), &q, 14.0).unwrap();
        assert!((minus.p - plus.p).norm() < 1e-14);
    }

    /// The stabilizing root of 2ap − 2εb²p² + q = 0, p = (a + √(a² + 2εb²q))/(2εb²), written
    /// as q/(√(a² + 2εb²q) − a) to avoid cancellation for a < 0.
    fn scalar_closed_form(a: f64, b: f64, q: f64, epsilon: f64) -> f64 {
        let root = (a * a + 2.0 * epsilon * b * b * q).sqrt();
        if a > 0.0 {
            (a + root) / (2.0 * epsilon * b * b)
        } else {
            q / (root - a)
        }
    }

    #[test]
    fn scalar_case_matches_closed_form() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut worst = 0.0_f64;
        for _ in 0..200 {
            let a = rng.random_range(-5.0..5.0);
            let b = rng.random_range(0.1..5.0) * if rng.random::<bool>() { 1.0 } else { -1.0 };
            let q = rng.random_range(0.01..10.0);
            let epsilon = rng.random_range(0.05..30.0);
            let sol = solve_riccati(
                &DMatrix::from_element(1, 1, a),
                &DMatrix::from_element(1, 1, b),
                &DMatrix::from_element(1, 1, q),
                epsilon,
            )
            .unwrap();
            let p = scalar_closed_form(a, b, q, epsilon);
            let rel = ((sol.p[(0, 0)] - p) / p).abs();
            worst = worst.max(rel);
            assert!(rel < 1e-13, "a={a}, b={b}, q={q}, ε={epsilon}: rel error {rel:e}");
            // Closed loop a − 2εb²p = −√(a² + 2εb²q).
            let expected = -(a * a + 2.0 * epsilon * b * b * q).sqrt();
            assert!((sol.closed_loop_abscissa - expected).abs() < 1e-12 * expected.abs());
        }
        eprintln!("scalar: worst relative error against the closed form {worst:e}");
    }

    fn random_matrix(rng: &mut ChaCha8Rng, rows: usize, cols: usize) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
    }

    #[test]
    fn random_systems_are_solved_to_rounding_level() {
        // Random A (entries in [−2, 2)), B with one to three columns (controllable almost
        // surely), Q = CᵀC + 0.1 I, ε in [0.5, 20).
        //
        // Weakly controllable unstable modes make ‖P‖ reach 10³ and more; rounding alone then
        // puts the normalised residual near ε‖S‖‖P‖²/max(1, ‖Q‖), far above 1e-12. So assert
        // (i) the term-relative residual ‖R‖/(2‖A‖‖P‖ + ‖S‖‖P‖² + ‖Q‖) is O(ε) on every
        // system, and (ii) the normalised residual is below 1e-12 whenever that rounding floor
        // ε·(terms)/max(1, ‖Q‖) is below 1e-13, i.e. whenever 1e-12 is achievable with margin.
        let mut rng = ChaCha8Rng::seed_from_u64(2000);
        let (mut worst_normalised, mut worst_relative, mut well_conditioned) = (0.0_f64, 0.0_f64, 0);
        let mut worst_overall = 0.0_f64;
        let trials = 100;
        for n in 1..=6 {
            for trial in 0..trials {
                let m = 1 + trial % 3;
                let a = random_matrix(&mut rng, n, n) * 2.0;
                let b = random_matrix(&mut rng, n, m);
                let c = random_matrix(&mut rng, n, n);
                let q = c.transpose() * &c + DMatrix::identity(n, n) * 0.1;
                let epsilon = rng.random_range(0.5..20.0);
                let sol = solve_riccati(&a, &b, &q, epsilon)
                    .unwrap_or_else(|e| panic!("n = {n}, trial {trial}: {e}\nA = {a}B = {b}Q = {q}"));
                let s = &b * b.transpose() * (2.0 * epsilon);
                assert!(sol.closed_loop_abscissa < 0.0);
                assert!(linalg::is_hurwitz(&(&a - &s * &sol.p)));
                assert_eq!(asymmetry(&sol.p), 0.0);
                assert!(linalg::symmetric_eigen_range(&sol.p).unwrap().0 > 0.0);

                let p_norm = sol.p.norm();
                let terms = 2.0 * a.norm() * p_norm + s.norm() * p_norm * p_norm + q.norm();
                let relative = residual_matrix(&a, &s, &q, &sol.p).norm() / terms;
                assert!(
                    relative < 4.0 * f64::EPSILON,
                    "n = {n}, trial {trial}: {relative:e}"
                );
                worst_relative = worst_relative.max(relative);
                worst_overall = worst_overall.max(sol.residual);
                if f64::EPSILON * terms / q.norm().max(1.0) < 1e-13 {
                    well_conditioned += 1;
                    assert!(sol.residual < 1e-12, "n = {n}, trial {trial}: {:e}", sol.residual);
                    worst_normalised = worst_normalised.max(sol.residual);
                }
            }
        }
        eprintln!(
            "random systems: term-relative residual ≤ {worst_relative:e} (all {}); normalised \
             residual ≤ {worst_normalised:e} on the {well_conditioned} well-conditioned ones, \
             ≤ {worst_overall:e} overall",
            6 * trials
        );
    }

    #[test]
    fn zero_input_with_hurwitz_a_is_the_lyapunov_solution() {
        // B = 0 with A Hurwitz is stabilizable; (39) degenerates to AᵀP + PA + Q = 0.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for n in 1..=6 {
            let m = random_matrix(&mut rng, n, n);
            let a = &m - DMatrix::identity(n, n) * (spectral_abscissa(&m) + 0.5);
            let q = DMatrix::identity(n, n);
            let sol = solve_riccati(&a, &DMatrix::zeros(n, 1), &q, 1.0).unwrap();
            let x = solve_lyapunov(&a, &q).unwrap();
            assert!((&sol.p - &x).norm() < 1e-12 * x.norm(), "n = {n}");
        }
    }

    fn expect_no_stabilizing_solution(result: Result<Riccati, RiccatiError>) -> String {
        match result {
            Err(e @ RiccatiError::NoStabilizingSolution { .. }) => e.to_string(),
            other => panic!("expected NoStabilizingSolution, got {other:?}"),
        }
    }

    #[test]
    fn unstable_a_without_input_has_no_stabilizing_solution() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, -1.0]);
        let msg = expect_no_stabilizing_solution(solve_riccati(
            &a,
            &DMatrix::zeros(2, 1),
            &DMatrix::identity(2, 2),
            1.0,
        ));
        assert!(msg.contains("not stabilizable"), "{msg}");
    }

    #[test]
    fn uncontrollable_marginal_mode_has_no_stabilizing_solution() {
        // Scalar integrator without input: eigenvalue 0 on the imaginary axis.
        let msg = expect_no_stabilizing_solution(solve_riccati(
            &DMatrix::zeros(1, 1),
            &DMatrix::zeros(1, 1),
            &DMatrix::identity(1, 1),
            1.0,
        ));
        eprintln!("integrator: {msg}");
        // Undamped oscillator (±i) that the input cannot reach, next to a controllable
        // unstable mode.
        let a = DMatrix::from_row_slice(
            3,
            3,
            &[
                0.0, 1.0, 0.0, //
                -1.0, 0.0, 0.0, //
                0.0, 0.0, 1.0,
            ],
        );
        let msg = expect_no_stabilizing_solution(solve_riccati(
            &a,
            &col(&[0.0, 0.0, 1.0]),
            &DMatrix::identity(3, 3),
            1.0,
        ));
        eprintln!("oscillator: {msg}");
        // The same with a Q that couples the modes: rounding now lets the sign iteration
        // converge, but the subspace it finds leaves the oscillator on the axis.
        let q = DMatrix::from_row_slice(
            3,
            3,
            &[
                2.0, 0.5, 0.1, //
                0.5, 1.0, 0.2, //
                0.1, 0.2, 1.0,
            ],
        );
        let msg = expect_no_stabilizing_solution(solve_riccati(&a, &col(&[0.0, 0.0, 1.0]), &q, 1.0));
        eprintln!("oscillator, coupled Q: {msg}");
    }

    #[test]
    fn unobservable_marginal_mode_has_no_stabilizing_solution() {
        // Controllable undamped oscillator with Q = 0: the Hamiltonian keeps the eigenvalues ±i.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        expect_no_stabilizing_solution(solve_riccati(&a, &col(&[0.0, 1.0]), &DMatrix::zeros(2, 2), 1.0));
    }

    #[test]
    fn lightly_damped_uncontrollable_mode_is_solved_with_honest_residual() {
        // Damping 1e-6 on a mode the input cannot reach: the stabilizing solution exists, with
        // ‖P‖ of order 1/damping, so the normalised residual sits at its rounding floor
        // (≈ ε‖P‖) while the term-relative residual is O(ε).
        let d = 1e-6;
        let a = DMatrix::from_row_slice(
            3,
            3,
            &[
                -d, 1.0, 0.0, //
                -1.0, -d, 0.0, //
                0.3, 0.2, 1.0,
            ],
        );
        let b = col(&[0.0, 0.0, 1.0]);
        let q = DMatrix::identity(3, 3);
        let sol = solve_riccati(&a, &b, &q, 1.0).unwrap();
        eprintln!(
            "damping {d:e}: ‖P‖ = {:e}, residual {:e}, abscissa {:e}",
            sol.p.norm(),
            sol.residual,
            sol.closed_loop_abscissa
        );
        assert!(sol.p.norm() > 0.1 / d);
        assert!((sol.closed_loop_abscissa + d).abs() < 1e-3 * d);
        let s = &b * b.transpose() * 2.0;
        assert!(term_relative_residual(&a, &s, &q, &sol.p) < 4.0 * f64::EPSILON);
    }

    #[test]
    fn bad_dimensions_are_reported_with_shapes() {
        let a = swing_a(4.0, 5.0);
        let b = col(&[0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        let err = solve_riccati(&DMatrix::zeros(2, 3), &b, &q, 1.0).unwrap_err();
        assert_eq!(err.to_string(), "`A` is 2×3, expected a non-empty square matrix");
        let err = solve_riccati(&DMatrix::zeros(0, 0), &b, &q, 1.0).unwrap_err();
        assert!(matches!(err, RiccatiError::DimensionMismatch { name: "A", .. }));
        let err = solve_riccati(&a, &col(&[0.0, 1.0, 2.0]), &q, 1.0).unwrap_err();
        assert_eq!(err.to_string(), "`B` is 3×1, expected 2×m with m ≥ 1");
        let err = solve_riccati(&a, &DMatrix::zeros(2, 0), &q, 1.0).unwrap_err();
        assert!(matches!(err, RiccatiError::DimensionMismatch { name: "B", .. }));
        let err = solve_riccati(&a, &b, &DMatrix::identity(3, 3), 1.0).unwrap_err();
        assert_eq!(err.to_string(), "`Q` is 3×3, expected 2×2");
    }

    #[test]
    fn bad_epsilon_is_rejected() {
        let a = swing_a(4.0, 5.0);
        let b = col(&[0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        for epsilon in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let err = solve_riccati(&a, &b, &q, epsilon).unwrap_err();
            assert!(matches!(err, RiccatiError::InvalidEpsilon { .. }), "{err}");
        }
    }

    #[test]
    fn bad_q_is_rejected() {
        let a = swing_a(4.0, 5.0);
        let b = col(&[0.0, 1.0]);
        let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        match solve_riccati(&a, &b, &indefinite, 1.0) {
            Err(RiccatiError::QNotPositiveSemidefinite { lambda_min }) => {
                assert!((lambda_min + 1.0).abs() < 1e-15)
            }
            other => panic!("expected QNotPositiveSemidefinite, got {other:?}"),
        }
        let skew = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.0, 1.0]);
        assert!(matches!(
            solve_riccati(&a, &b, &skew, 1.0),
            Err(RiccatiError::QNotSymmetric { .. })
        ));
    }

    #[test]
    fn non_finite_input_is_located() {
        let a = swing_a(4.0, 5.0);
        let b = col(&[0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        let mut bad_a = a.clone();
        bad_a[(1, 1)] = f64::NAN;
        let err = solve_riccati(&bad_a, &b, &q, 1.0).unwrap_err();
        assert_eq!(err.to_string(), "`A[(1, 1)]` = NaN is not finite");
        let err = solve_riccati(&a, &col(&[f64::NEG_INFINITY, 1.0]), &q, 1.0).unwrap_err();
        assert!(matches!(
            err,
            RiccatiError::NonFinite {
                name: "B",
                row: 0,
                col: 0,
                ..
            }
        ));
        let mut bad_q = q.clone();
        bad_q[(0, 1)] = f64::NAN;
        assert!(matches!(
            solve_riccati(&a, &b, &bad_q, 1.0),
            Err(RiccatiError::NonFinite { name: "Q", .. })
        ));
    }

    #[test]
    fn semidefinite_q_with_stable_a_gives_singular_p() {
        // Q = 0 and A Hurwitz: the stabilizing solution is P = 0, not positive definite.
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
        let err = solve_riccati(&a, &col(&[1.0, 1.0]), &DMatrix::zeros(2, 2), 1.0).unwrap_err();
        assert!(matches!(err, RiccatiError::NotPositiveDefinite { .. }), "{err}");
    }
}
