//! Tests of the Riccati solver: the paper's P matrices, random systems, error cases.
use super::refine::residual_matrix;
use super::*;
use crate::linalg::solve_lyapunov;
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
