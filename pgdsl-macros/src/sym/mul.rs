//! Canonical products.

use std::collections::BTreeMap;

use super::{Arena, Id, Node, Rational};

impl Arena {
    /// The product of `factors`, canonical:
    /// - `a · (b · c) = a · b · c` (flattened);
    /// - `1 · a = a`, `0 · a = 0`, constants folded into one leading factor;
    /// - `aᵖ · aᵠ = aᵖ⁺ᵠ` (like bases combined; `a⁰ = 1` dropped);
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
}
