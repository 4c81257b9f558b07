//! ϖ of eq. (87) and its companions F(x) = ϖ(√x), G = ∫F, by their series (see the
//! accuracy notes of the parent module).

use std::f64::consts::FRAC_PI_2;

/// The knee s = π/2 of eq. (87), where ϖ switches from sin²s/s² to 1/s².
pub const VARPI_KNEE: f64 = FRAC_PI_2;

/// The knee in x = s²: π²/4 (rounded product of the f64 π/2 with itself, so that
/// `s ≤ VARPI_KNEE ⇔ s·s ≤ VARPI_SQ_KNEE` up to rounding of s·s).
pub const VARPI_SQ_KNEE: f64 = FRAC_PI_2 * FRAC_PI_2;

/// Highest derivative order of F provided by [`varpi_sq`] (φ'''' needs F''').
pub const MAX_VARPI_SQ_ORDER: usize = 3;

/// Number of series terms kept (see the module documentation for the truncation error).
pub const SERIES_TERMS: usize = 20;

/// Series coefficients `c_k = (−1)^k 2^{2k+1} / (2k+2)!` of F.
///
/// Computed from the ratio `c_k / c_{k−1} = −4 / ((2k+1)(2k+2))` at compile time; c_k carries
/// at most k roundings, and the terms of large k are too small for that to matter.
pub(super) const COEFFS: [f64; SERIES_TERMS] = series_coefficients();

const fn series_coefficients() -> [f64; SERIES_TERMS] {
    let mut c = [0.0; SERIES_TERMS];
    c[0] = 1.0;
    let mut k = 1;
    while k < SERIES_TERMS {
        c[k] = c[k - 1] * -4.0 / (((2 * k + 1) * (2 * k + 2)) as f64);
        k += 1;
    }
    c
}

/// `Cin(π) = G(π²/4) = ∫_0^π (1 − cos t)/t dt ≈ 1.6482776387045`, the value of G at the knee.
pub const CIN_PI: f64 = g_series(VARPI_SQ_KNEE);

/// `Σ_{k ≥ first} c_k·w(k)·x^{k−first}` by Horner's rule, smallest terms first.
fn horner(x: f64, first: usize, weight: impl Fn(usize) -> f64) -> f64 {
    (first..SERIES_TERMS)
        .rev()
        .fold(0.0, |acc, k| acc * x + COEFFS[k] * weight(k))
}

/// Falling factorial k(k−1)…(k−j+1), exact in f64 for the small k, j used here.
fn falling_factorial(k: usize, j: usize) -> f64 {
    ((k + 1 - j)..=k).map(|i| i as f64).product()
}

/// `F^{(j)}(x) = Σ_{k≥j} c_k k!/(k−j)! x^{k−j}`, the series branch of [`varpi_sq`].
fn f_series(x: f64, order: usize) -> f64 {
    horner(x, order, |k| falling_factorial(k, order))
}

/// `G(x) = Σ_{k≥0} c_k x^{k+1}/(k+1) = Cin(2√x)`, the series branch of [`varpi_sq_integral`].
///
/// A `const fn` (plain loop) so that [`CIN_PI`] is computed by the same arithmetic.
const fn g_series(x: f64) -> f64 {
    let mut acc = 0.0;
    let mut k = SERIES_TERMS;
    while k > 0 {
        k -= 1;
        acc = acc * x + COEFFS[k] / (k + 1) as f64;
    }
    acc * x
}

/// ϖ(s) of eq. (87): 1 at s = 0, sin²s/s² on (0, π/2], 1/s² beyond.
///
/// Decreasing from 1 to 0; NaN for s < 0 or NaN.
pub fn varpi(s: f64) -> f64 {
    if s.is_nan() || s < 0.0 {
        f64::NAN
    } else if s <= VARPI_KNEE {
        f_series(s * s, 0)
    } else {
        1.0 / (s * s)
    }
}

/// ϖ'(s), the first derivative of eq. (87): `2s F'(s²)` on [0, π/2], `−2/s³` beyond.
///
/// Continuous at π/2 (−16/π³ from both sides). NaN for s < 0 or NaN.
pub fn varpi_d1(s: f64) -> f64 {
    if s.is_nan() || s < 0.0 {
        f64::NAN
    } else if s <= VARPI_KNEE {
        2.0 * s * f_series(s * s, 1)
    } else {
        -2.0 / (s * s * s)
    }
}

/// ϖ''(s), the second derivative of eq. (87): `Σ_{k≥1} c_k 2k(2k−1) s^{2k−2}` on [0, π/2],
/// `6/s⁴` beyond.
///
/// Jumps at π/2, from −8/π² + 96/π⁴ (left) to 96/π⁴ (right); at s = π/2 itself the left value
/// is returned. The series is summed with the combined weights 2k(2k−1) rather than as
/// 2F'(x) + 4xF''(x), which would add a cancellation of its own. ϖ'' has a simple zero (the
/// inflection of ϖ, near s ≈ 1.303) where only absolute accuracy is meaningful. NaN for s < 0
/// or NaN.
pub fn varpi_d2(s: f64) -> f64 {
    if s.is_nan() || s < 0.0 {
        f64::NAN
    } else if s <= VARPI_KNEE {
        horner(s * s, 1, |k| (2 * k * (2 * k - 1)) as f64)
    } else {
        let s2 = s * s;
        6.0 / (s2 * s2)
    }
}

/// `F^{(order)}(x)` with `F(x) := ϖ(√x)` (eq. (87) in the variable x = s² = V0/λmax(P)).
///
/// On [0, π²/4]: the series `Σ c_k x^k` differentiated term by term; beyond: `1/x`, so
/// `F^{(j)}(x) = (−1)^j j! / x^{j+1}`. F and F' are continuous at the knee, F'' jumps there
/// (at the knee itself the left value is returned). NaN for x < 0 or NaN.
///
/// # Panics
///
/// If `order > MAX_VARPI_SQ_ORDER` (3): a programming error, not a data error; the weighting
/// functions never need more.
pub fn varpi_sq(x: f64, order: usize) -> f64 {
    assert!(
        order <= MAX_VARPI_SQ_ORDER,
        "varpi_sq: derivative order {order} exceeds {MAX_VARPI_SQ_ORDER}"
    );
    if x.is_nan() || x < 0.0 {
        f64::NAN
    } else if x <= VARPI_SQ_KNEE {
        f_series(x, order)
    } else {
        // (−1)^j j! r^{j+1}, r = 1/x, by repeated multiplication (overflow-free for large x).
        let r = 1.0 / x;
        (1..=order).fold(r, |acc, j| -(j as f64) * acc * r)
    }
}

/// `G(x) := ∫_0^x F(t) dt` with `F(x) = ϖ(√x)`; `φ` of eq. (90) is `l·V0 + K λmax G(V0/λmax)`.
///
/// On [0, π²/4], `G(x) = Cin(2√x)`, `Cin(y) = ∫_0^y (1 − cos t)/t dt` (no elementary form),
/// from the series `Σ_{k≥1} (−1)^{k+1} (4x)^k / (2k·(2k)!)`; beyond, `G(x) = Cin(π) +
/// ln(x/(π²/4))`, continuous at the knee by construction. G is C² with G' = F. NaN for x < 0 or
/// NaN.
pub fn varpi_sq_integral(x: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        f64::NAN
    } else if x <= VARPI_SQ_KNEE {
        g_series(x)
    } else {
        CIN_PI + (x / VARPI_SQ_KNEE).ln()
    }
}
