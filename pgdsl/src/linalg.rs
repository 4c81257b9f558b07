//! Small dense linear-algebra helpers for the synthesis.
//!
//! The matrices of the design are tiny (state dimension κ ≤ 6, the Hamiltonian of eq. (39) at
//! most 12×12), so every routine here favours robustness and simplicity over asymptotic cost:
//! the Lyapunov solver uses the Kronecker-product form (an n²×n² linear system) instead of
//! Bartels–Stewart.
//!
//! The input checks ([`first_non_finite`], [`asymmetry`], [`symmetry_tolerance`]) are public so
//! that the other modules (the Riccati solver, the domination step) can report their own typed
//! errors with the same definitions of "finite" and "symmetric".

use nalgebra::{DMatrix, DVector, Schur, SymmetricEigen};
use thiserror::Error;

/// Relative tolerance of the symmetry test: `max |m_ij − m_ji| ≤ SYMMETRY_RTOL · ‖M‖_F`.
///
/// Loose enough to accept matrices assembled in floating point (for example `MᵀM`, whose two
/// triangles are rounded independently), tight enough to reject any genuine asymmetry.
pub const SYMMETRY_RTOL: f64 = 1e-12;

/// Errors of the linear-algebra helpers.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LinalgError {
    /// A matrix that must be square is not.
    #[error("`{name}` must be square, got {rows}×{cols}")]
    NotSquare {
        name: &'static str,
        rows: usize,
        cols: usize,
    },
    /// A matrix has no entries where at least one is needed.
    #[error("`{name}` is empty (0×0)")]
    Empty { name: &'static str },
    /// A matrix does not have the shape its partner requires.
    #[error("`{name}` is {rows}×{cols}, expected {expected_rows}×{expected_cols}")]
    DimensionMismatch {
        name: &'static str,
        rows: usize,
        cols: usize,
        expected_rows: usize,
        expected_cols: usize,
    },
    /// An entry is NaN or infinite.
    #[error("`{name}[({row}, {col})]` = {value} is not finite")]
    NonFinite {
        name: &'static str,
        row: usize,
        col: usize,
        value: f64,
    },
    /// A matrix that must be symmetric is not (see [`SYMMETRY_RTOL`]).
    #[error("`{name}` is not symmetric: max |m_ij − m_ji| = {asymmetry:e} exceeds {tolerance:e}")]
    NotSymmetric {
        name: &'static str,
        asymmetry: f64,
        tolerance: f64,
    },
    /// A linear system is singular to working precision.
    #[error("{what} is singular to working precision (pivot ratio {pivot_ratio:e})")]
    Singular { what: &'static str, pivot_ratio: f64 },
    /// An iterative eigenvalue algorithm hit its iteration cap.
    #[error("{what} did not converge")]
    NoConvergence { what: &'static str },
}

/// The first non-finite entry of `m` in column-major order, as `(row, col, value)`.
pub fn first_non_finite(m: &DMatrix<f64>) -> Option<(usize, usize, f64)> {
    // Column-major traversal matches nalgebra's storage, so the reported index is the first one
    // a user scanning the matrix literal column by column would find.
    (0..m.ncols())
        .flat_map(|j| (0..m.nrows()).map(move |i| (i, j)))
        .map(|(i, j)| (i, j, m[(i, j)]))
        .find(|&(_, _, v)| !v.is_finite())
}

/// Largest violation of symmetry, `max_{i<j} |m_ij − m_ji|` (0 for a 0×0 or 1×1 matrix).
///
/// The caller must pass a square matrix; entries outside the square part are ignored.
pub fn asymmetry(m: &DMatrix<f64>) -> f64 {
    let n = m.nrows().min(m.ncols());
    let mut worst = 0.0_f64;
    for j in 0..n {
        for i in 0..j {
            worst = worst.max((m[(i, j)] - m[(j, i)]).abs());
        }
    }
    worst
}

/// The symmetry tolerance for `m`: [`SYMMETRY_RTOL`] times its Frobenius norm.
pub fn symmetry_tolerance(m: &DMatrix<f64>) -> f64 {
    SYMMETRY_RTOL * m.norm()
}

/// `(M + Mᵀ)/2`, exactly symmetric in floating point (addition commutes in IEEE arithmetic).
pub fn symmetrize(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

fn check_square(name: &'static str, m: &DMatrix<f64>) -> Result<(), LinalgError> {
    if m.is_square() {
        Ok(())
    } else {
        Err(LinalgError::NotSquare {
            name,
            rows: m.nrows(),
            cols: m.ncols(),
        })
    }
}

fn check_finite(name: &'static str, m: &DMatrix<f64>) -> Result<(), LinalgError> {
    match first_non_finite(m) {
        None => Ok(()),
        Some((row, col, value)) => Err(LinalgError::NonFinite {
            name,
            row,
            col,
            value,
        }),
    }
}

fn check_symmetric(name: &'static str, m: &DMatrix<f64>) -> Result<(), LinalgError> {
    let asymmetry = asymmetry(m);
    let tolerance = symmetry_tolerance(m);
    if asymmetry <= tolerance {
        Ok(())
    } else {
        Err(LinalgError::NotSymmetric {
            name,
            asymmetry,
            tolerance,
        })
    }
}

/// Iteration cap for the QR-type eigenvalue algorithms: a few sweeps per eigenvalue is typical,
/// so this bound is only reached by pathological input, where we prefer an error to a hang
/// (nalgebra's own `new` constructors iterate without bound).
fn eigen_iteration_cap(n: usize) -> usize {
    1000 * (n + 1)
}

/// The extreme eigenvalues `(λmin, λmax)` of a symmetric matrix.
///
/// `m` must be square, non-empty, finite and symmetric to [`SYMMETRY_RTOL`]; it is symmetrized
/// before the decomposition so that the rounding-level asymmetry cannot leak into the result.
/// Used for λmin(Q), λmax(P) of the domination step (docs/theory.md §2, step r+1).
pub fn symmetric_eigen_range(m: &DMatrix<f64>) -> Result<(f64, f64), LinalgError> {
    const NAME: &str = "matrix";
    check_square(NAME, m)?;
    if m.nrows() == 0 {
        return Err(LinalgError::Empty { name: NAME });
    }
    check_finite(NAME, m)?;
    check_symmetric(NAME, m)?;
    let n = m.nrows();
    let eigen = SymmetricEigen::try_new(symmetrize(m), f64::EPSILON, eigen_iteration_cap(n)).ok_or(
        LinalgError::NoConvergence {
            what: "symmetric eigenvalue iteration",
        },
    )?;
    let values = eigen.eigenvalues;
    Ok((values.min(), values.max()))
}

/// Spectral abscissa `max_i Re λ_i(M)`.
///
/// Returns `−∞` for a 0×0 matrix (maximum over no eigenvalues) and NaN when `m` is not square,
/// has a non-finite entry, or the real Schur iteration does not converge, so that
/// [`is_hurwitz`] is false in all of those cases.
pub fn spectral_abscissa(m: &DMatrix<f64>) -> f64 {
    if !m.is_square() || first_non_finite(m).is_some() {
        return f64::NAN;
    }
    let n = m.nrows();
    if n == 0 {
        return f64::NEG_INFINITY;
    }
    match Schur::try_new(m.clone(), f64::EPSILON, eigen_iteration_cap(n)) {
        Some(schur) => schur
            .complex_eigenvalues()
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max),
        None => f64::NAN,
    }
}

/// Whether every eigenvalue of `m` has negative real part.
///
/// False when the abscissa is NaN (see [`spectral_abscissa`]).
pub fn is_hurwitz(m: &DMatrix<f64>) -> bool {
    spectral_abscissa(m) < 0.0
}

/// Solution `X = Xᵀ` of the Lyapunov equation `AᵀX + XA + Q = 0`.
///
/// This is the equation behind `V0 = zᵀPz` of eq. (39) with B = 0, and the linear step of the
/// Newton–Kleinman refinement in [`crate::riccati`]. It has a unique solution iff no two
/// eigenvalues of A sum to zero; for Hurwitz A and Q ⪰ 0 the solution is X ⪰ 0.
///
/// Method: with `vec` stacking columns, `vec(AᵀX + XA) = (I ⊗ Aᵀ + Aᵀ ⊗ I) vec X`, an n²×n²
/// system solved by LU with full pivoting. The cost is O(n⁶), negligible for the κ ≤ 6 of the
/// synthesis. The system is declared singular when the smallest pivot is below n²·ε times the
/// largest (full pivoting makes the pivot ratio a reliable rank indicator). The result is
/// symmetrized, which removes the rounding-level asymmetry of the linear solve.
///
/// `Q` must be symmetric: the equation then preserves symmetry and the symmetrization is exact
/// in exact arithmetic.
pub fn solve_lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
    check_square("A", a)?;
    let n = a.nrows();
    if q.shape() != (n, n) {
        return Err(LinalgError::DimensionMismatch {
            name: "Q",
            rows: q.nrows(),
            cols: q.ncols(),
            expected_rows: n,
            expected_cols: n,
        });
    }
    check_finite("A", a)?;
    check_finite("Q", q)?;
    check_symmetric("Q", q)?;
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }

    let dim = n * n;
    // Column-major vectorisation: vec(X)[i + n·j] = X[(i, j)].
    let idx = |i: usize, j: usize| i + n * j;
    let mut kron = DMatrix::<f64>::zeros(dim, dim);
    for j in 0..n {
        for i in 0..n {
            let row = idx(i, j);
            for k in 0..n {
                // (AᵀX)_ij = Σ_k A_ki X_kj
                kron[(row, idx(k, j))] += a[(k, i)];
                // (XA)_ij = Σ_k X_ik A_kj
                kron[(row, idx(i, k))] += a[(k, j)];
            }
        }
    }
    let rhs = DVector::from_iterator(dim, q.iter().map(|v| -v));

    let lu = kron.full_piv_lu();
    let u = lu.u();
    let pivots = u.diagonal().map(f64::abs);
    let (min_pivot, max_pivot) = (pivots.min(), pivots.max());
    let pivot_ratio = if max_pivot > 0.0 {
        min_pivot / max_pivot
    } else {
        0.0
    };
    let singular = LinalgError::Singular {
        what: "the Lyapunov equation AᵀX + XA + Q = 0",
        pivot_ratio,
    };
    if pivot_ratio <= dim as f64 * f64::EPSILON {
        return Err(singular);
    }
    let x = lu.solve(&rhs).ok_or_else(|| singular.clone())?;
    let x = DMatrix::from_column_slice(n, n, x.as_slice());
    if first_non_finite(&x).is_some() {
        return Err(singular);
    }
    Ok(symmetrize(&x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_matrix(rng: &mut ChaCha8Rng, rows: usize, cols: usize) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
    }

    /// A random Hurwitz matrix: a random matrix shifted left past its spectral abscissa.
    fn random_hurwitz(rng: &mut ChaCha8Rng, n: usize) -> DMatrix<f64> {
        let m = random_matrix(rng, n, n);
        let shift = spectral_abscissa(&m) + rng.random_range(0.1..2.0);
        m - DMatrix::identity(n, n) * shift
    }

    fn lyapunov_residual(a: &DMatrix<f64>, x: &DMatrix<f64>, q: &DMatrix<f64>) -> f64 {
        (a.transpose() * x + x * a + q).norm()
    }

    #[test]
    fn eigen_range_of_diagonal_and_rotated_matrices() {
        let d = DMatrix::from_diagonal(&DVector::from_vec(vec![3.0, -1.5, 0.25]));
        assert_eq!(symmetric_eigen_range(&d).unwrap(), (-1.5, 3.0));

        // R diag(2, 5) Rᵀ with a rotation R: eigenvalues are preserved.
        let (c, s) = (0.3_f64.cos(), 0.3_f64.sin());
        let r = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]);
        let m = &r * DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 5.0]) * r.transpose();
        let (lo, hi) = symmetric_eigen_range(&m).unwrap();
        assert!((lo - 2.0).abs() < 1e-14 && (hi - 5.0).abs() < 1e-14);
    }

    #[test]
    fn eigen_range_rejects_bad_input() {
        let rect = DMatrix::<f64>::zeros(2, 3);
        assert!(matches!(
            symmetric_eigen_range(&rect),
            Err(LinalgError::NotSquare { rows: 2, cols: 3, .. })
        ));
        assert!(matches!(
            symmetric_eigen_range(&DMatrix::zeros(0, 0)),
            Err(LinalgError::Empty { .. })
        ));
        let mut nan = DMatrix::<f64>::identity(2, 2);
        nan[(1, 0)] = f64::NAN;
        assert!(matches!(
            symmetric_eigen_range(&nan),
            Err(LinalgError::NonFinite { row: 1, col: 0, .. })
        ));
        let skew = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0 + 1e-9, 1.0]);
        let err = symmetric_eigen_range(&skew).unwrap_err();
        assert!(matches!(err, LinalgError::NotSymmetric { .. }));
        assert!(err.to_string().contains("not symmetric"), "{err}");
        // Rounding-level asymmetry is accepted.
        let almost = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0 + 1e-15, 1.0]);
        assert!(symmetric_eigen_range(&almost).is_ok());
    }

    #[test]
    fn abscissa_and_hurwitz() {
        // Damped oscillator: eigenvalues −0.5 ± i·√(3)/2.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, -1.0]);
        assert!((spectral_abscissa(&a) + 0.5).abs() < 1e-14);
        assert!(is_hurwitz(&a));
        // Undamped oscillator: on the imaginary axis, not Hurwitz.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        assert!(spectral_abscissa(&a).abs() < 1e-14);
        assert!(!is_hurwitz(&a));
        // Upper triangular 4×4: eigenvalues are the diagonal.
        let t = DMatrix::from_row_slice(
            4,
            4,
            &[
                -1.0, 5.0, 2.0, 1.0, //
                0.0, -3.0, 7.0, 4.0, //
                0.0, 0.0, 0.5, 3.0, //
                0.0, 0.0, 0.0, -2.0,
            ],
        );
        assert!((spectral_abscissa(&t) - 0.5).abs() < 1e-13);
        assert!(!is_hurwitz(&t));
        assert!(spectral_abscissa(&DMatrix::zeros(2, 3)).is_nan());
        assert!(!is_hurwitz(&DMatrix::from_element(1, 1, f64::NAN)));
        assert_eq!(spectral_abscissa(&DMatrix::zeros(0, 0)), f64::NEG_INFINITY);
    }

    #[test]
    fn lyapunov_scalar_closed_form() {
        // 2aX + q = 0  ⇒  X = −q/(2a).
        let a = DMatrix::from_element(1, 1, -0.7);
        let q = DMatrix::from_element(1, 1, 3.0);
        let x = solve_lyapunov(&a, &q).unwrap();
        assert!((x[(0, 0)] - 3.0 / 1.4).abs() < 1e-15);
    }

    #[test]
    fn lyapunov_random_systems_have_small_residual() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut worst = 0.0_f64;
        for n in 1..=6 {
            for _ in 0..20 {
                let a = random_hurwitz(&mut rng, n);
                let m = random_matrix(&mut rng, n, n);
                let q = m.transpose() * &m + DMatrix::identity(n, n) * 0.1;
                let x = solve_lyapunov(&a, &q).unwrap();
                assert_eq!(asymmetry(&x), 0.0);
                let scale = a.norm() * x.norm() + q.norm();
                let rel = lyapunov_residual(&a, &x, &q) / scale;
                worst = worst.max(rel);
                assert!(rel < 1e-14, "n = {n}: relative residual {rel:e}");
                // Hurwitz A and Q ≻ 0 give X ≻ 0.
                assert!(symmetric_eigen_range(&x).unwrap().0 > 0.0);
            }
        }
        eprintln!("lyapunov: worst relative residual {worst:e}");
    }

    #[test]
    fn lyapunov_errors() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        let q = DMatrix::identity(2, 2);
        // ±i sum to zero: singular.
        assert!(matches!(
            solve_lyapunov(&a, &q),
            Err(LinalgError::Singular { .. })
        ));
        assert!(matches!(
            solve_lyapunov(&a, &DMatrix::identity(3, 3)),
            Err(LinalgError::DimensionMismatch {
                name: "Q",
                rows: 3,
                cols: 3,
                expected_rows: 2,
                expected_cols: 2,
            })
        ));
        assert!(matches!(
            solve_lyapunov(&DMatrix::zeros(2, 1), &q),
            Err(LinalgError::NotSquare { name: "A", .. })
        ));
        let mut bad = -DMatrix::<f64>::identity(2, 2);
        bad[(0, 1)] = f64::INFINITY;
        assert!(matches!(
            solve_lyapunov(&bad, &q),
            Err(LinalgError::NonFinite {
                name: "A",
                row: 0,
                col: 1,
                ..
            })
        ));
        let skew = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
        assert!(matches!(
            solve_lyapunov(&-DMatrix::<f64>::identity(2, 2), &skew),
            Err(LinalgError::NotSymmetric { name: "Q", .. })
        ));
    }

    #[test]
    fn error_messages_name_the_culprit() {
        let err = LinalgError::NonFinite {
            name: "A",
            row: 1,
            col: 0,
            value: f64::NAN,
        };
        assert_eq!(err.to_string(), "`A[(1, 0)]` = NaN is not finite");
        let err = LinalgError::DimensionMismatch {
            name: "Q",
            rows: 3,
            cols: 3,
            expected_rows: 2,
            expected_cols: 2,
        };
        assert_eq!(err.to_string(), "`Q` is 3×3, expected 2×2");
    }
}
