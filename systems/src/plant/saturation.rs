//! Magnetic saturation of the field, (96)–(97) with the physical sign.

use crate::plant::error::MachineError;

/// `S(E'_q) = (b/a) E'_q^n`, the extra field voltage saturation demands (eq. (96) repaired:
/// `T'd0 E'_q' = E_f − E_q − S(E'_q)`; the OCR's `(1 − k_f)` sign would be anti-saturation).
/// Data of (97): a, b, n per machine. For negative `E'_q` (never reached in practice but
/// possible in a trial stage of the solver) the odd extension `sgn(E)|E|^n` keeps `S` real
/// and monotone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturation {
    a: f64,
    b: f64,
    n: f64,
}

impl Saturation {
    /// Checked constructor: `a > 0`, `b ≥ 0`, `n ≥ 1`. `machine` names the owner in errors.
    pub fn new(machine: &str, a: f64, b: f64, n: f64) -> Result<Self, MachineError> {
        let err = |parameter, value, problem| MachineError {
            machine: machine.to_string(),
            parameter,
            value,
            problem,
        };
        if !(a.is_finite() && a > 0.0) {
            return Err(err("saturation.a", a, "must be positive"));
        }
        if !(b.is_finite() && b >= 0.0) {
            return Err(err("saturation.b", b, "must be non-negative"));
        }
        if !(n.is_finite() && n >= 1.0) {
            return Err(err("saturation.n", n, "exponent must be at least 1"));
        }
        Ok(Self { a, b, n })
    }

    pub fn a(&self) -> f64 {
        self.a
    }

    pub fn b(&self) -> f64 {
        self.b
    }

    pub fn n(&self) -> f64 {
        self.n
    }

    /// `S(E'_q)`, eq. (96)–(97).
    pub fn value(&self, e_q_prime: f64) -> f64 {
        (self.b / self.a) * e_q_prime.signum() * e_q_prime.abs().powf(self.n)
    }

    /// `dS/dE'_q = n (b/a) |E'_q|^(n−1)`.
    pub fn derivative(&self, e_q_prime: f64) -> f64 {
        self.n * (self.b / self.a) * e_q_prime.abs().powf(self.n - 1.0)
    }
}
