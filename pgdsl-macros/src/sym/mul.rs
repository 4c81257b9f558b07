//! Canonical products.

use std::collections::BTreeMap;

use super::{Arena, Id, Node, Rational};

impl Arena {
    /// The product of `factors`, canonical:
    /// - `a · (b · c) = a · b · c` (flattened);
    /// - `1 · a = a`, `0 · a = 0`, constants folded into one leading factor;
    /// - `aᵖ · aᵠ = aᵖ⁺ᵠ` (like bases combined; `a⁰ = 1` dropped);
    /// - `a · (b/a + c) = b + a·c`: a sum factor whose terms cancel a factor
    ///   of the rest of the product is distributed over those terms only
    ///   (see [`Arena::cancel_into_sum`]);
    /// - factors sorted by id.
    ///
    /// Combining powers is valid wherever both sides are defined, which is
    /// all the synthesis needs (`x^½ · x^½ = x` for the `x ≥ 0` where `√x` exists).
    pub fn mul(&mut self, factors: Vec<Id>) -> Id {
        let mut coef = Rational::ONE;
        let mut powers: BTreeMap<Id, Rational> = BTreeMap::new();
        let mut stack = factors;
        stack.reverse();
        while let Some(f) = stack.pop() {
            match self.node(f).clone() {
                Node::Mul(inner) => stack.extend(inner.iter().rev().copied()),
                Node::Num(c) => {
                    let p = coef.mul(c);
                    coef = self.checked(p);
                }
                Node::Pow(b, e) => {
                    let prev = powers.get(&b).copied().unwrap_or(Rational::ZERO);
                    let s = prev.add(e);
                    let s = self.checked(s);
                    powers.insert(b, s);
                }
                _ => {
                    let prev = powers.get(&f).copied().unwrap_or(Rational::ZERO);
                    let s = prev.add(Rational::ONE);
                    let s = self.checked(s);
                    powers.insert(f, s);
                }
            }
        }
        if coef.is_zero() {
            return self.zero();
        }
        let mut out: Vec<Id> = Vec::with_capacity(powers.len() + 1);
        let mut spliced = false;
        for (base, e) in powers {
            if e.is_zero() {
                continue;
            }
            let f = self.pow(base, e);
            // `√2 · √2` rebuilds as the number 2: fold it into the coefficient.
            match self.node(f) {
                Node::Num(c) => {
                    let c = *c;
                    let p = coef.mul(c);
                    coef = self.checked(p);
                }
                Node::Mul(_) => {
                    // `(a·b)^½ · (a·b)^½` collapsed to the product `a·b`,
                    // whose factors may repeat bases already collected.
                    spliced = true;
                    out.push(f);
                }
                _ => out.push(f),
            }
        }
        if coef.is_zero() {
            return self.zero();
        }
        if !spliced && let Some(id) = self.cancel_into_sum(coef, &out) {
            return id;
        }
        if spliced {
            let k = self.num(coef);
            out.push(k);
            return self.mul(out);
        }
        out.sort();
        if !coef.is_one() || out.is_empty() {
            let k = self.num(coef);
            out.insert(0, k);
        }
        match out.len() {
            1 => out[0],
            _ => self.intern(Node::Mul(out.into_boxed_slice())),
        }
    }

    /// `k · Π others · (t₁ + … + t_n)` where some terms `t_i` contain the
    /// reciprocal of a factor of `others` (or the factor, of a reciprocal):
    /// `Σ_cancelling k·others·t_i + k·others·(Σ_rest t_j)`. Only the
    /// cancelling terms are multiplied out: `t_d0 · (p_e/t_d0 + c) = p_e + t_d0·c`
    /// saves the division and keeps the rest of the sum one factor.
    fn cancel_into_sum(&mut self, coef: Rational, factors: &[Id]) -> Option<Id> {
        if factors.len() < 2 {
            return None;
        }
        for (i, &f) in factors.iter().enumerate() {
            let Node::Add(terms) = self.node(f).clone() else {
                continue;
            };
            let others: Vec<Id> = factors
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, &g)| g)
                .collect();
            let outer = self.exponents(&others);
            let (cancelling, rest): (Vec<Id>, Vec<Id>) = terms.iter().partition(|&&t| {
                self.exponents(&[t]).iter().any(|(b, e)| {
                    outer
                        .iter()
                        .any(|(ob, oe)| ob == b && oe.add(*e).is_ok_and(|s| s.is_zero()))
                })
            });
            if cancelling.is_empty() {
                continue;
            }
            let k = self.num(coef);
            let mut outer_factors = others.clone();
            outer_factors.push(k);
            let mut sum: Vec<Id> = cancelling
                .into_iter()
                .map(|t| {
                    let mut fs = outer_factors.clone();
                    fs.push(t);
                    self.mul(fs)
                })
                .collect();
            if !rest.is_empty() {
                let rest = self.add(rest);
                outer_factors.push(rest);
                sum.push(self.mul(outer_factors));
            }
            return Some(self.add(sum));
        }
        None
    }

    /// A product's factors as `(base, exponent)` (numbers left out).
    fn exponents(&self, factors: &[Id]) -> Vec<(Id, Rational)> {
        let mut out = Vec::new();
        for &f in factors {
            match self.node(f) {
                Node::Num(_) => {}
                Node::Mul(fs) => out.extend(self.exponents(&fs.clone())),
                Node::Pow(b, e) => out.push((*b, *e)),
                _ => out.push((f, Rational::ONE)),
            }
        }
        out
    }
}
