//! Tests of ϖ, F, G and the weighting functions against finite differences, the closed forms
//! and high-precision references.
use super::varpi::COEFFS;
use super::*;
use std::f64::consts::PI;

const EPS: f64 = f64::EPSILON;

/// Logarithmic grid from `lo` to `hi` with `n` points.
fn log_grid(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
    let (a, b) = (lo.ln(), hi.ln());
    (0..n).map(move |i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
}

/// Checks `df(t)` against the central difference of `f` with step h, to the tolerance the
/// difference itself allows: truncation `m3·h²/6` (m3 bounds |f'''| near t) plus rounding
/// `4ε·|f|/h`. Returns the error relative to that tolerance.
fn check_central(f: impl Fn(f64) -> f64, df: impl Fn(f64) -> f64, t: f64, h: f64, m3: f64) -> f64 {
    let (fp, fm) = (f(t + h), f(t - h));
    let fd = (fp - fm) / (2.0 * h);
    let tol = m3 * h * h / 6.0 + 4.0 * EPS * fp.abs().max(fm.abs()) / h;
    let err = (fd - df(t)).abs();
    assert!(
        err <= tol,
        "at t = {t:e}: difference {fd:e}, derivative {:e}, error {err:e} > {tol:e}",
        df(t)
    );
    err / tol
}

/// Step for a point t: 1e-5, but small enough to keep t ± h in (0, ∞).
fn step(t: f64) -> f64 {
    1e-5_f64.min(t / 2.0)
}

fn far_from_knee(t: f64, knee: f64, h: f64) -> bool {
    (t - knee).abs() > 2.0 * h
}

#[test]
fn coefficients_match_the_factorial_form() {
    // c_k = (−1)^k 2^{2k+1}/(2k+2)!; (2k+2)! is exact in f64 up to 22!, i.e. k ≤ 10.
    let mut factorial = 2.0_f64;
    for (k, &c) in COEFFS.iter().enumerate().take(11) {
        if k > 0 {
            factorial *= ((2 * k + 1) * (2 * k + 2)) as f64;
        }
        let exact = (-1.0_f64).powi(k as i32) * 2.0_f64.powi(2 * k as i32 + 1) / factorial;
        assert!((c - exact).abs() <= 4.0 * EPS * exact.abs(), "c_{k}");
    }
    assert_eq!(COEFFS[0], 1.0);
    assert_eq!(COEFFS[1], -1.0 / 3.0);
    assert!((COEFFS[2] - 2.0 / 45.0).abs() < EPS * 0.05);
    assert!((COEFFS[3] + 1.0 / 315.0).abs() < EPS * 0.01);
}

#[test]
fn varpi_derivatives_match_finite_differences() {
    let mut worst = 0.0_f64;
    for s in log_grid(1e-8, 3.0, 400) {
        let h = step(s);
        if !far_from_knee(s, VARPI_KNEE, h) {
            continue;
        }
        // |ϖ'''| ≤ 3 and |ϖ''''| ≤ 10 on (0, ∞) away from the knee.
        worst = worst.max(check_central(varpi, varpi_d1, s, h, 3.0));
        worst = worst.max(check_central(varpi_d1, varpi_d2, s, h, 10.0));
    }
    eprintln!("ϖ finite differences: worst error / tolerance {worst:.2}");
}

#[test]
fn varpi_sq_derivatives_match_finite_differences() {
    let mut worst = 0.0_f64;
    for x in log_grid(1e-16, 10.0, 400) {
        let h = step(x);
        if !far_from_knee(x, VARPI_SQ_KNEE, h) {
            continue;
        }
        for j in 1..=MAX_VARPI_SQ_ORDER {
            // |F^{(j+2)}| ≤ 1 on (0, ∞) away from the knee (largest just right of it).
            let r = check_central(|t| varpi_sq(t, j - 1), |t| varpi_sq(t, j), x, h, 1.0);
            worst = worst.max(r);
        }
        // G' = F.
        let r = check_central(varpi_sq_integral, |t| varpi_sq(t, 0), x, h, 1.0);
        worst = worst.max(r);
    }
    eprintln!("F, G finite differences: worst error / tolerance {worst:.2}");
}

#[test]
fn varpi_is_decreasing() {
    let mut previous = varpi(0.0);
    assert_eq!(previous, 1.0);
    for i in 1..=100_000 {
        let s = i as f64 * 1e-4;
        let value = varpi(s);
        assert!(value < previous, "ϖ({s}) = {value} ≥ {previous}");
        assert!(varpi_d1(s) < 0.0, "ϖ'({s}) ≥ 0");
        previous = value;
    }
    assert!(varpi(1e300) >= 0.0 && varpi(f64::INFINITY) == 0.0);
}

#[test]
fn varpi_is_c1_at_the_knee_and_its_curvature_jumps() {
    let left = VARPI_KNEE;
    let right = VARPI_KNEE.next_up();
    assert!(left <= VARPI_KNEE && right > VARPI_KNEE);
    let value = 4.0 / (PI * PI);
    let slope = -16.0 / (PI * PI * PI);
    for s in [left, right] {
        assert!((varpi(s) - value).abs() < 1e-12 * value, "ϖ({s})");
        assert!((varpi_d1(s) - slope).abs() < 1e-12 * slope.abs(), "ϖ'({s})");
    }
    assert!((varpi(left) - varpi(right)).abs() < 1e-15);
    assert!((varpi_d1(left) - varpi_d1(right)).abs() < 1e-15);
    // ϖ''(π/2−) = −8/π² + 96/π⁴, ϖ''(π/2+) = 96/π⁴.
    let pi2 = PI * PI;
    let (d2_left, d2_right) = (varpi_d2(left), varpi_d2(right));
    assert!((d2_left - (-8.0 / pi2 + 96.0 / (pi2 * pi2))).abs() < 1e-12);
    assert!((d2_right - 96.0 / (pi2 * pi2)).abs() < 1e-12);
    assert!((d2_right - d2_left - 8.0 / pi2).abs() < 1e-12);

    // The same in x: F, F' continuous; ϖ'' = 2F' + 4xF'', so F'' jumps by
    // (8/π²)/(4x) = 8/π⁴ at x = π²/4.
    let (xl, xr) = (VARPI_SQ_KNEE, VARPI_SQ_KNEE.next_up());
    for j in 0..=1 {
        let (l, r) = (varpi_sq(xl, j), varpi_sq(xr, j));
        assert!((l - r).abs() < 1e-12 * l.abs(), "F^({j})");
    }
    let jump = varpi_sq(xr, 2) - varpi_sq(xl, 2);
    assert!((jump - 2.0 / pi2 / xl).abs() < 1e-12, "F'' jump {jump}");
    // G is continuous (and C¹, G' = F being continuous).
    let (gl, gr) = (varpi_sq_integral(xl), varpi_sq_integral(xr));
    assert!((gl - gr).abs() < 2.0 * EPS * gl, "G: {gl} vs {gr}");
    assert_eq!(gl, CIN_PI);
}

// Closed forms on the sin branch (from sympy), for cross-checking the series where both
// are valid. With u = √x:
// F = sin²u/u², F' = (u sin 2u − 2 sin²u)/(2u⁴),
// F'' = (u² cos 2u /2 − 5u sin 2u /4 + 2 sin²u)/u⁶,
// F''' = (−4u³ sin 2u − 18u² cos 2u + 33u sin 2u − 48 sin²u)/(8u⁸).
fn f_closed(x: f64, order: usize) -> f64 {
    let u = x.sqrt();
    let (sin2, s2u, c2u) = (u.sin().powi(2), (2.0 * u).sin(), (2.0 * u).cos());
    match order {
        0 => sin2 / x,
        1 => (u * s2u - 2.0 * sin2) / (2.0 * x * x),
        2 => (x * c2u / 2.0 - 5.0 * u * s2u / 4.0 + 2.0 * sin2) / (x * x * x),
        3 => (-4.0 * u * x * s2u - 18.0 * x * c2u + 33.0 * u * s2u - 48.0 * sin2) / (8.0 * x * x * x * x),
        _ => unreachable!(),
    }
}

/// ϖ, ϖ', ϖ'' in closed form on (0, π/2].
fn varpi_closed(s: f64, order: usize) -> f64 {
    let (sin2, s2s, c2s) = (s.sin().powi(2), (2.0 * s).sin(), (2.0 * s).cos());
    match order {
        0 => sin2 / (s * s),
        1 => (s * s2s - 2.0 * sin2) / (s * s * s),
        2 => 2.0 * (s * s * c2s - 2.0 * s * s2s + 3.0 * sin2) / (s * s * s * s),
        _ => unreachable!(),
    }
}

#[test]
fn series_agree_with_closed_forms_on_the_sin_branch() {
    // From x = 0.3 on, the closed forms lose at most ~2·10⁴ ulp (F''' is the worst), so
    // 1e-11 relative is a fair tolerance; below that the closed forms are the inaccurate
    // side and the small-argument test below takes over.
    let mut worst = [0.0_f64; 4];
    for i in 0..=1000 {
        let x = 0.3 + (VARPI_SQ_KNEE - 0.3) * i as f64 / 1000.0;
        for (j, w) in worst.iter_mut().enumerate() {
            let (series, closed) = (varpi_sq(x, j), f_closed(x, j));
            let rel = ((series - closed) / series).abs();
            assert!(rel < 1e-11, "F^({j})({x}): {series} vs {closed}");
            *w = w.max(rel);
        }
        let s = x.sqrt();
        for j in 0..=1 {
            let (series, closed) = ([varpi, varpi_d1][j](s), varpi_closed(s, j));
            assert!(((series - closed) / series).abs() < 1e-13, "ϖ^({j})({s})");
        }
        // ϖ'' has a zero near s = 1.303: compare absolutely.
        assert!((varpi_d2(s) - varpi_closed(s, 2)).abs() < 1e-12, "ϖ''({s})");
    }
    eprintln!("series vs closed forms on [0.3, π²/4], relative, F..F''': {worst:?}");
}

#[test]
fn small_arguments_follow_the_leading_terms() {
    // For s ≤ 1e-3 three terms of each series are exact to < 1e-20 relative.
    for s in log_grid(1e-8, 1e-3, 100) {
        let x = s * s;
        let v = 1.0 - x / 3.0 + 2.0 * x * x / 45.0;
        let d1 = s * (-2.0 / 3.0 + 8.0 * x / 45.0 - 6.0 * x * x / 315.0);
        let d2 = -2.0 / 3.0 + 24.0 * x / 45.0 - 30.0 * x * x / 315.0;
        assert!((varpi(s) - v).abs() <= 2.0 * EPS * v, "ϖ({s})");
        assert!((varpi_d1(s) - d1).abs() <= 4.0 * EPS * d1.abs(), "ϖ'({s})");
        assert!((varpi_d2(s) - d2).abs() <= 4.0 * EPS * d2.abs(), "ϖ''({s})");
        // F''' = 6c₃ + 24c₄x + 60c₅x² + …, c₄ = 2/14175, c₅ = −2/467775.
        let f3 = -6.0 / 315.0 + 48.0 * x / 14175.0 - 120.0 * x * x / 467775.0;
        assert!((varpi_sq(x, 3) - f3).abs() <= 4.0 * EPS * f3.abs(), "F'''({x})");
    }
    assert_eq!(varpi(0.0), 1.0);
    assert_eq!(varpi_d1(0.0), 0.0);
    assert_eq!(varpi_d2(0.0), -2.0 / 3.0);
    assert_eq!(varpi_sq(0.0, 1), -1.0 / 3.0);
    assert_eq!(varpi_sq_integral(0.0), 0.0);
}

#[test]
fn outside_the_domain_is_nan() {
    for f in [varpi, varpi_d1, varpi_d2, varpi_sq_integral] {
        assert!(f(-1e-300).is_nan() && f(f64::NAN).is_nan());
    }
    assert!(varpi_sq(-1.0, 0).is_nan());
    assert_eq!(varpi(-0.0), 1.0);
}

#[test]
fn one_over_x_branch() {
    let x = 7.5;
    assert_eq!(varpi_sq(x, 0), 1.0 / x);
    assert!((varpi_sq(x, 1) + 1.0 / (x * x)).abs() < EPS / (x * x));
    assert!((varpi_sq(x, 2) - 2.0 / x.powi(3)).abs() < 2.0 * EPS / x.powi(3));
    assert!((varpi_sq(x, 3) + 6.0 / x.powi(4)).abs() < 2.0 * EPS * 6.0 / x.powi(4));
    assert_eq!(varpi_sq(f64::INFINITY, 3), 0.0);
    let g = CIN_PI + (x / VARPI_SQ_KNEE).ln();
    assert_eq!(varpi_sq_integral(x), g);
}

// Double-double arithmetic (Dekker/Knuth error-free transformations) for a reference value
// of Cin(π) accurate far beyond f64.
#[derive(Clone, Copy)]
struct Dd(f64, f64);

fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let v = s - a;
    Dd(s, (a - (s - v)) + (b - v))
}

impl Dd {
    fn add(self, o: Dd) -> Dd {
        let Dd(s, e) = two_sum(self.0, o.0);
        let Dd(hi, lo) = two_sum(s, e + self.1 + o.1);
        Dd(hi, lo)
    }
    fn mul(self, o: Dd) -> Dd {
        let p = self.0 * o.0;
        let e = self.0.mul_add(o.0, -p);
        let Dd(hi, lo) = two_sum(p, e + self.0 * o.1 + self.1 * o.0);
        Dd(hi, lo)
    }
    fn div_f64(self, d: f64) -> Dd {
        let q = self.0 / d;
        // Remainder self − q·d, exactly via FMA.
        let r = Dd(self.0, self.1).add(Dd(-q * d, -q.mul_add(d, -(q * d))));
        let Dd(hi, lo) = two_sum(q, r.0 / d);
        Dd(hi, lo)
    }
}

#[test]
fn cin_pi_from_a_double_double_series() {
    // π to ~32 digits: the f64 π plus its rounding error, which sin(π_f64) = sin(π − π_f64)
    // returns exactly up to a relative O(10⁻³²).
    let pi = Dd(PI, PI.sin());
    let pi2 = pi.mul(pi);
    // Cin(π) = Σ_{k≥1} (−1)^{k+1} π^{2k} / (2k·(2k)!): term_k = term_{k−1}·(−π²)/((2k−1)(2k)).
    let mut term = pi2.div_f64(2.0); // π²/2!
    let mut sum = term.div_f64(2.0); // k = 1: π²/(2·2!)
    for k in 2..60 {
        term = term.mul(pi2).div_f64(-(((2 * k - 1) * (2 * k)) as f64));
        sum = sum.add(term.div_f64((2 * k) as f64));
    }
    let reference = sum.0 + sum.1;
    eprintln!(
        "Cin(π) = {reference:.17} (double-double series), {CIN_PI:.17} (f64), \
         difference {:e}",
        CIN_PI - reference
    );
    assert!((CIN_PI - reference).abs() <= 4.0 * EPS * reference);
    // Sanity check of the digits, 1.648277638704507…, also confirmed by Cin(π) =
    // γ + ln π − Ci(π) at 50 digits (mpmath) when this test was written.
    assert_eq!(format!("{reference:.12}"), "1.648277638705");
    // Independent check by quadrature: composite Simpson of 2 sin²(t/2)/t on [0, π].
    let n = 20_000;
    let h = PI / n as f64;
    let integrand = |t: f64| {
        if t == 0.0 {
            0.0
        } else {
            2.0 * (t / 2.0).sin().powi(2) / t
        }
    };
    let simpson = (0..=n)
        .map(|i| {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * integrand(i as f64 * h)
        })
        .sum::<f64>()
        * h
        / 3.0;
    assert!((simpson - reference).abs() < 1e-12, "Simpson {simpson}");
}

#[test]
fn constructors_check_their_parameters() {
    assert_eq!(Weighting::linear(2.5), Ok(Weighting::Linear { phi_p: 2.5 }));
    assert_eq!(
        Weighting::sin(2.0, 0.0, 0.8),
        Ok(Weighting::Sin {
            l: 2.0,
            k: 0.0,
            lambda_max: 0.8
        })
    );
    assert_eq!(
        Weighting::linear(0.0),
        Err(WeightingError::NotPositive {
            name: "phi_p",
            value: 0.0
        })
    );
    assert!(matches!(
        Weighting::linear(f64::NAN),
        Err(WeightingError::NonFinite { name: "phi_p", .. })
    ));
    assert_eq!(
        Weighting::sin(2.0, -1.0, 0.8),
        Err(WeightingError::Negative {
            name: "k",
            value: -1.0
        })
    );
    assert!(matches!(
        Weighting::sin(-2.0, 1.0, 0.8),
        Err(WeightingError::NotPositive { name: "l", .. })
    ));
    assert!(matches!(
        Weighting::sin(2.0, 1.0, f64::INFINITY),
        Err(WeightingError::NonFinite {
            name: "lambda_max",
            ..
        })
    ));
    assert!(matches!(
        Weighting::sin(2.0, 1.0, 0.0),
        Err(WeightingError::NotPositive {
            name: "lambda_max",
            ..
        })
    ));
    assert_eq!(
        WeightingError::Negative {
            name: "k",
            value: -1.0
        }
        .to_string(),
        "weighting parameter `k` must be ≥ 0, got -1"
    );
}

#[test]
fn linear_weighting() {
    let w = Weighting::linear(3.0).unwrap();
    assert_eq!(w.phi(2.0), 6.0);
    assert_eq!(w.derivative(1, 2.0), 3.0);
    for order in 2..=4 {
        assert_eq!(w.derivative(order, 2.0), 0.0);
    }
    assert!(w.phi(-1.0).is_nan());
}

#[test]
fn sin_weighting_follows_eq_90() {
    // P of (101), generator 1: λmax ≈ 0.80362; l = 2 and an arbitrary K.
    let (l, k, lambda_max) = (2.0, 37.5, 0.80362);
    let w = Weighting::sin(l, k, lambda_max).unwrap();
    assert_eq!(w.phi(0.0), 0.0);
    assert_eq!(w.derivative(1, 0.0), l + k);
    let mut previous = 0.0;
    for v0 in log_grid(1e-10, 1e3, 300) {
        // φ'(V0) = l + K ϖ(η(V0)), η = √(V0/λmax).
        let eta = (v0 / lambda_max).sqrt();
        let expected = l + k * varpi(eta);
        assert!((w.derivative(1, v0) - expected).abs() < 1e-14 * expected);
        // K∞: increasing, φ ≥ l·V0.
        let phi = w.phi(v0);
        assert!(phi > previous && phi >= l * v0);
        previous = phi;
        // Each derivative against the central difference of the one below.
        let h = step(v0) * lambda_max;
        let knee = VARPI_SQ_KNEE * lambda_max;
        if far_from_knee(v0, knee, h) {
            for order in 1..=Weighting::MAX_ORDER {
                check_central(
                    |t| w.derivative(order - 1, t),
                    |t| w.derivative(order, t),
                    v0,
                    h,
                    // |φ^{(j+2)}| ≤ K/λmax^{j+1}·1 for the F bound used above.
                    k / lambda_max.powi(order as i32 + 1) + 1e-300,
                );
            }
        }
    }
}

#[test]
#[should_panic(expected = "order 5 exceeds 4")]
fn derivative_order_is_bounded() {
    Weighting::linear(1.0).unwrap().derivative(5, 1.0);
}
