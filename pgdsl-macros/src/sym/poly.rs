//! Polynomials in one argument, for truncated series.

use super::{Arena, Id, Node, Rational};

impl Arena {
    /// `Σ_k coeffs[k] · x^k`, canonical:
    /// - trailing zero coefficients dropped;
    /// - the empty polynomial is `0`, a constant one is that number;
    /// - a polynomial in a number is folded.
    pub fn poly(&mut self, x: Id, coeffs: &[Rational]) -> Id {
        let mut c: Vec<Rational> = coeffs.to_vec();
        while c.last().is_some_and(|r| r.is_zero()) {
            c.pop();
        }
        match c.len() {
            0 => return self.zero(),
            1 => return self.num(c[0]),
            _ => {}
        }
        if let Some(v) = self.as_num(x) {
            // Horner in exact arithmetic.
            let mut acc = Rational::ZERO;
            for k in c.iter().rev() {
                let p = acc.mul(v).and_then(|p| p.add(*k));
                acc = self.checked(p);
            }
            return self.num(acc);
        }
        self.intern(Node::Poly(x, c.into_boxed_slice()))
    }
}
