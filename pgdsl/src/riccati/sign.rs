//! Steps 2–3 of the solver: the matrix sign function of the Hamiltonian and
//! the stable invariant subspace as the graph of P.

use nalgebra::{DMatrix, SVD};

use crate::linalg::first_non_finite;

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

/// The Hamiltonian matrix `[[A, −S], [−Q, −Aᵀ]]` of eq. (39); its stable invariant subspace is
/// `range [I; P]` for the stabilizing P.
pub(super) fn hamiltonian(a: &DMatrix<f64>, s: &DMatrix<f64>, q: &DMatrix<f64>) -> DMatrix<f64> {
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
pub(super) fn matrix_sign(h: &DMatrix<f64>) -> Result<DMatrix<f64>, String> {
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
pub(super) fn stable_graph(sign: &DMatrix<f64>, n: usize) -> Result<DMatrix<f64>, String> {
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
