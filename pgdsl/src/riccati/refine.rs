//! Step 4–5 of the solver: residuals, Newton–Kleinman refinement and the
//! certified Hurwitz test.

use nalgebra::DMatrix;

use crate::linalg::{solve_lyapunov, symmetrize};

/// Iteration cap of the Newton–Kleinman refinement; it normally stops after 1–3 steps, when the
/// residual stops decreasing.
const MAX_NEWTON_STEPS: usize = 20;

/// Whether the spectral abscissa α of `a_cl` certifies it Hurwitz: α < −n·ε·‖a_cl‖_F.
///
/// Rounding perturbs the eigenvalues of the computed closed loop by at least about ε‖a_cl‖, so
/// a real part closer to the axis than that cannot be told apart from a marginal mode; for
/// example an undamped uncontrollable oscillator comes out with abscissa ≈ +1e-17 or −1e-17
/// depending on rounding, and must be rejected either way.
pub(super) fn certified_hurwitz(a_cl: &DMatrix<f64>, abscissa: f64) -> bool {
    let margin = a_cl.nrows() as f64 * f64::EPSILON * a_cl.norm();
    abscissa < -margin
}

/// `A − S P`.
pub(super) fn closed_loop(a: &DMatrix<f64>, s: &DMatrix<f64>, p: &DMatrix<f64>) -> DMatrix<f64> {
    a - s * p
}

/// `R(P) = AᵀP + PA − PSP + Q`, symmetrized.
pub(super) fn residual_matrix(
    a: &DMatrix<f64>,
    s: &DMatrix<f64>,
    q: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> DMatrix<f64> {
    let ap = a.transpose() * p;
    symmetrize(&(&ap + ap.transpose() - p * s * p + q))
}

/// `‖R(P)‖_F / max(1, ‖Q‖_F)`, the measure documented at [`Riccati::residual`].
pub(super) fn normalised_residual(
    a: &DMatrix<f64>,
    s: &DMatrix<f64>,
    q: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> f64 {
    residual_matrix(a, s, q, p).norm() / q.norm().max(1.0)
}

/// `‖R(P)‖_F / (2‖A‖_F‖P‖_F + ‖S‖_F‖P‖_F² + ‖Q‖_F)`: the residual against the size of the terms
/// it is computed from, O(ε) for a solution exact up to rounding, however large P is.
pub(super) fn term_relative_residual(
    a: &DMatrix<f64>,
    s: &DMatrix<f64>,
    q: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> f64 {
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
pub(super) fn newton_kleinman(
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
