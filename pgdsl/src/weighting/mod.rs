//! The K∞ weighting functions φ of the domination step (docs/theory.md §2, step r+1), eqs. (54),
//! (87), (88), (90).
//!
//! The storage function of subsystem i is `V = φ(V0)`, `V0 = zᵀPz`. Either φ is linear,
//! `φ(V0) = φ'·V0` (eq. (54): the interconnection bounds have a linear term), or its slope
//! follows the sin-type bounds, `φ'(V0) = l + K ϖ(η(V0))`, `η(V0) = √(V0/λmax(P))` (eq. (90)),
//! with the decreasing function ϖ of eq. (87) (as repaired in docs/theory.md §6):
//!
//! ```text
//! ϖ(s) = 1 (s = 0),   sin²s / s² (0 < s ≤ π/2),   1/s² (s > π/2).
//! ```
//!
//! ϖ is C¹ at π/2 (value 4/π², slope −16/π³ from both sides) and ϖ'' jumps there by −8/π², so
//! the control law is discontinuous where η = π/2 (the paper's Remark 6).
//!
//! Because V0 enters through η² = V0/λmax, the natural variable is x = s²:
//! `F(x) := ϖ(√x)` ([`varpi_sq`]) and `G(x) := ∫_0^x F` ([`varpi_sq_integral`]), so that
//! `φ(V0) = l·V0 + K λmax G(V0/λmax)` and `φ^{(j+1)}(V0) = K λmax^{−j} F^{(j)}(V0/λmax)`.
//!
//! # Evaluation and accuracy
//!
//! On the sin branch everything is evaluated from the power series in x,
//! `F(x) = sin²√x / x = Σ_{k≥0} c_k x^k`, `c_k = (−1)^k 2^{2k+1} / (2k+2)!`
//! (= 1 − x/3 + 2x²/45 − x³/315 + …), differentiated or integrated term by term; the 1/s² branch
//! is elementary. Why the series on the *whole* sin branch, i.e. why the switch point is the
//! knee π²/4 itself:
//! * cancellation: the closed forms of the derivatives subtract nearly equal terms; for
//!   F′ = (√x sin 2√x − 2 sin²√x)/(2x²) the loss is a factor ≈ 3/x, and it grows with the order
//!   (measured against 50-digit references: F′ loses 100 ulp near 0 and still 3 ulp at x = 1,
//!   F‴ loses 4·10⁸ ulp near 0 and 15 ulp at the knee). The series has none of that: for
//!   x ≤ π²/4 its terms are bounded by 1 in magnitude (4x ≤ π²) and alternate, so summing them
//!   loses at most a factor ≈ 5 at the knee; measured, every F^{(j)}, j ≤ 3, is within 1.5 ulp
//!   of the exact value on all of [0, π²/4].
//! * truncation: the series is entire; at the knee the terms after [`SERIES_TERMS`] = 20 are
//!   below 10⁻²⁶ relative even for F‴ (16–17 terms already reach 10⁻¹⁸), so no switch to the
//!   closed form is ever needed for accuracy.
//!
//! Arguments are norms and quadratic forms: negative (and NaN) arguments return NaN.

use thiserror::Error;

#[cfg(test)]
mod tests;
mod varpi;

pub use varpi::*;

/// Why the parameters of a [`Weighting`] were rejected.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum WeightingError {
    /// A parameter is NaN or infinite.
    #[error("weighting parameter `{name}` must be finite, got {value}")]
    NonFinite { name: &'static str, value: f64 },
    /// A parameter that must be strictly positive is not.
    #[error("weighting parameter `{name}` must be > 0, got {value}")]
    NotPositive { name: &'static str, value: f64 },
    /// A parameter that must be non-negative is negative.
    #[error("weighting parameter `{name}` must be ≥ 0, got {value}")]
    Negative { name: &'static str, value: f64 },
}

fn finite(name: &'static str, value: f64) -> Result<f64, WeightingError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(WeightingError::NonFinite { name, value })
    }
}

fn positive(name: &'static str, value: f64) -> Result<f64, WeightingError> {
    if finite(name, value)? > 0.0 {
        Ok(value)
    } else {
        Err(WeightingError::NotPositive { name, value })
    }
}

fn non_negative(name: &'static str, value: f64) -> Result<f64, WeightingError> {
    if finite(name, value)? >= 0.0 {
        Ok(value)
    } else {
        Err(WeightingError::Negative { name, value })
    }
}

/// The K∞ weighting function φ of one subsystem, `V = φ(V0)`.
///
/// Build it with the checked constructors [`Weighting::linear`] and [`Weighting::sin`]; the
/// variants are public for pattern matching and for the generated code.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Weighting {
    /// `φ(V0) = φ'·V0` with the constant slope `phi_p` of eq. (54).
    Linear { phi_p: f64 },
    /// `φ'(V0) = l + K ϖ(η(V0))`, `η(V0) = √(V0/λmax(P))`, eq. (90); `k` is K_i and
    /// `lambda_max` is λmax(P_i).
    Sin { l: f64, k: f64, lambda_max: f64 },
}

impl Weighting {
    /// Highest derivative order provided by [`Weighting::derivative`].
    pub const MAX_ORDER: usize = MAX_VARPI_SQ_ORDER + 1;

    /// Linear weighting `φ(V0) = phi_p·V0` of eq. (54); `phi_p` must be finite and > 0.
    pub fn linear(phi_p: f64) -> Result<Self, WeightingError> {
        Ok(Self::Linear {
            phi_p: positive("phi_p", phi_p)?,
        })
    }

    /// Nonlinear weighting `φ'(V0) = l + k ϖ(√(V0/λmax))` of eq. (90); all finite, `l > 0`,
    /// `k ≥ 0`, `lambda_max > 0`.
    pub fn sin(l: f64, k: f64, lambda_max: f64) -> Result<Self, WeightingError> {
        Ok(Self::Sin {
            l: positive("l", l)?,
            k: non_negative("k", k)?,
            lambda_max: positive("lambda_max", lambda_max)?,
        })
    }

    /// `φ(V0)`.
    ///
    /// Linear: `φ'·V0`. Sin: `l·V0 + K λmax G(V0/λmax)` with `G(x) = ∫_0^x ϖ(√t) dt`
    /// ([`varpi_sq_integral`]), the integral of eq. (90) with φ(0) = 0.
    pub fn phi(&self, v0: f64) -> f64 {
        self.derivative(0, v0)
    }

    /// `φ^{(order)}(V0)` for `order` in 0..=4 (0 is φ itself).
    ///
    /// Linear: `φ' = phi_p`, higher derivatives 0. Sin, with `x = V0/λmax`:
    /// * `φ'(V0) = l + K F(x)` (eq. (90): `F(x) = ϖ(η)`, `η = √x`),
    /// * `φ''(V0) = (K/λmax) F'(x)`, `φ'''(V0) = (K/λmax²) F''(x)`,
    ///   `φ''''(V0) = (K/λmax³) F'''(x)` (chain rule, dx/dV0 = 1/λmax).
    ///
    /// φ''' and φ'''' jump where η = π/2 (x = π²/4); there the left value is returned.
    /// V0 is a quadratic form: for V0 < 0 or NaN the result is NaN.
    ///
    /// # Panics
    ///
    /// If `order > 4` ([`Weighting::MAX_ORDER`]): a programming error, not a data error.
    pub fn derivative(&self, order: usize, v0: f64) -> f64 {
        assert!(
            order <= Self::MAX_ORDER,
            "Weighting::derivative: order {order} exceeds {}",
            Self::MAX_ORDER
        );
        if v0.is_nan() || v0 < 0.0 {
            return f64::NAN;
        }
        match *self {
            Self::Linear { phi_p } => match order {
                0 => phi_p * v0,
                1 => phi_p,
                _ => 0.0,
            },
            Self::Sin { l, k, lambda_max } => {
                let x = v0 / lambda_max;
                match order {
                    0 => l * v0 + k * lambda_max * varpi_sq_integral(x),
                    1 => l + k * varpi_sq(x, 0),
                    j => {
                        let chain = (1..j).fold(1.0, |acc, _| acc / lambda_max);
                        k * chain * varpi_sq(x, j - 1)
                    }
                }
            }
        }
    }
}
