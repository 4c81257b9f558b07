//! Canonical sums.

use std::collections::BTreeMap;

use super::{Arena, Id, Node, Rational};

impl Arena {
    /// Splits a term into its rational coefficient and the rest:
    /// `c · t ↦ (c, t)`, `c ↦ (c, 1)`, `t ↦ (1, t)`.
    pub fn split_coefficient(&mut self, id: Id) -> (Rational, Option<Id>) {
        match self.node(id) {
            Node::Num(c) => (*c, None),
            Node::Mul(fs) => match self.node(fs[0]) {
                Node::Num(c) => {
                    let c = *c;
                    let rest: Vec<Id> = fs[1..].to_vec();
                    let rest = if rest.len() == 1 {
                        rest[0]
                    } else {
                        // Already canonical: sorted, no constant, no nested product.
                        self.intern(Node::Mul(rest.into_boxed_slice()))
                    };
                    (c, Some(rest))
                }
                _ => (Rational::ONE, Some(id)),
            },
            _ => (Rational::ONE, Some(id)),
        }
    }

    /// The sum of `terms`, canonical:
    /// - `a + (b + c) = a + b + c` (flattened);
    /// - `a + 0 = a`, constants folded into one leading term;
    /// - `c₁·t + c₂·t = (c₁ + c₂)·t` (like terms combined, zero terms dropped);
    /// - `a + c·(b + d) = a + c·b + c·d` (a scaled sum inside a sum is expanded);
    /// - terms sorted by id, so `a + b` and `b + a` are one node;
    /// - `−a − b = −1·(a + b)`: the term with the smallest id has a positive
    ///   coefficient, so a sum and its negation share one node (and CSE sees it).
    pub fn add(&mut self, terms: Vec<Id>) -> Id {
        let mut constant = Rational::ZERO;
        let mut like: BTreeMap<Id, Rational> = BTreeMap::new();
        let mut stack = terms;
        stack.reverse();
        while let Some(t) = stack.pop() {
            if let Node::Add(inner) = self.node(t) {
                stack.extend(inner.iter().rev().copied());
                continue;
            }
            if let Some((c, inner)) = self.scaled_sum(t) {
                for u in inner.iter().rev() {
                    let v = self.scale(c, *u);
                    stack.push(v);
                }
                continue;
            }
            match self.split_coefficient(t) {
                (c, None) => {
                    let s = constant.add(c);
                    constant = self.checked(s);
                }
                (c, Some(rest)) => {
                    let prev = like.get(&rest).copied().unwrap_or(Rational::ZERO);
                    let s = prev.add(c);
                    let s = self.checked(s);
                    like.insert(rest, s);
                }
            }
        }
        like.retain(|_, c| !c.is_zero());
        let flip = like.values().next().is_some_and(|c| c.is_negative());
        if flip {
            constant = constant.neg();
            for c in like.values_mut() {
                *c = c.neg();
            }
        }
        let mut out: Vec<Id> = Vec::with_capacity(like.len() + 1);
        for (rest, c) in like {
            if c.is_zero() {
                continue;
            }
            let term = if c.is_one() { rest } else { self.scale(c, rest) };
            out.push(term);
        }
        out.sort();
        if !constant.is_zero() {
            let k = self.num(constant);
            out.insert(0, k);
        }
        let sum = match out.len() {
            0 => self.zero(),
            1 => out[0],
            _ => self.intern(Node::Add(out.into_boxed_slice())),
        };
        if !flip {
            return sum;
        }
        match self.node(sum) {
            // A single term: the product constructor folds the sign into it.
            Node::Add(_) => {
                let m = self.int(-1);
                self.intern(Node::Mul(vec![m, sum].into_boxed_slice()))
            }
            _ => self.neg(sum),
        }
    }

    /// `c · (a + b + …)` as `(c, [a, b, …])`.
    fn scaled_sum(&self, t: Id) -> Option<(Rational, Box<[Id]>)> {
        let Node::Mul(fs) = self.node(t) else { return None };
        if fs.len() != 2 {
            return None;
        }
        match (self.node(fs[0]), self.node(fs[1])) {
            (Node::Num(c), Node::Add(inner)) => Some((*c, inner.clone())),
            _ => None,
        }
    }
}
