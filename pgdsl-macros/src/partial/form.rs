//! The normal form of a state-dependent value: `Σ c_k · m_k`, one fixed
//! coefficient `c_k` per monomial `m_k`.
//!
//! A monomial is a product of powers of *atoms*: states, values the law
//! computes (`classify::materialized`), functions of them. Its coefficient
//! is a fixed expression of the arena, built with the canonical
//! constructors, so that equal coefficients are one node. The rules:
//! - `Σ_i (Σ_k c_ik m_k) = Σ_k (Σ_i c_ik) m_k` (like monomials combined;
//!   a coefficient that cancels to 0 drops its term);
//! - `P · Σ_k c_k m_k = Σ_k (P c_k) m_k` for a fixed `P`, when the sum is not
//!   needed as a value of its own (it is distributed);
//! - `P · Π_j a_j^e_j` is the monomial `Π_j a_j^e_j` with coefficient `P`
//!   (fixed factors, reciprocals of fixed divisors included, gather into one).

use std::collections::{BTreeMap, HashSet};

use super::classify::Fixed;
use crate::sym::{Arena, Id, Node, Rational};

/// `Π atom^exponent`, sorted by atom; empty for the constant term.
pub type Monomial = Vec<(Id, Rational)>;

/// `Σ coefficient · monomial`, in monomial order (the constant term first).
#[derive(Clone, Default)]
pub struct Form(pub BTreeMap<Monomial, Id>);

impl Form {
    fn single(monomial: Monomial, coefficient: Id) -> Self {
        Form(BTreeMap::from([(monomial, coefficient)]))
    }

    /// `self += scale · other`.
    fn add_scaled(&mut self, arena: &mut Arena, other: &Form, scale: Option<Id>) {
        for (m, &c) in &other.0 {
            let c = match scale {
                Some(p) => arena.mul2(p, c),
                None => c,
            };
            let sum = match self.0.get(m) {
                Some(&prev) => arena.add2(prev, c),
                None => c,
            };
            self.0.insert(m.clone(), sum);
        }
    }

    /// Drops the terms whose coefficient cancelled.
    fn without_zeros(mut self, arena: &Arena) -> Self {
        self.0.retain(|_, c| !arena.is_zero(*c));
        self
    }
}

/// The forms of one law's values, memoised.
pub struct Forms {
    /// The nodes the law needs as values (`classify::materialized`).
    values: HashSet<Id>,
    memo: std::collections::HashMap<Id, Form>,
}

impl Forms {
    pub fn new(values: HashSet<Id>) -> Self {
        Forms {
            values,
            memo: Default::default(),
        }
    }

    /// The normal form of the state-dependent node `id`.
    pub fn of(&mut self, arena: &mut Arena, fixed: &mut Fixed, id: Id) -> Form {
        if let Some(f) = self.memo.get(&id) {
            return f.clone();
        }
        let form = match arena.node(id).clone() {
            Node::Add(terms) => {
                let mut sum = Form::default();
                for &t in terms.iter() {
                    if fixed.is_fixed(arena, t) {
                        sum.add_scaled(arena, &Form::single(Vec::new(), t), None);
                    } else {
                        let f = self.of(arena, fixed, t);
                        sum.add_scaled(arena, &f, None);
                    }
                }
                sum.without_zeros(arena)
            }
            Node::Mul(factors) => {
                let (fixed_part, state): (Vec<Id>, Vec<Id>) =
                    factors.iter().partition(|&&f| fixed.is_fixed(arena, f));
                let p = arena.mul(fixed_part);
                match state.as_slice() {
                    // `P · (Σ …)`, the sum not needed as a value: distributed
                    // where that costs no multiplication.
                    [s] if matches!(arena.node(*s), Node::Add(_)) && !self.values.contains(s) => {
                        let inner = self.of(arena, fixed, *s);
                        if distributing_pays(arena, p, &inner) {
                            let mut out = Form::default();
                            out.add_scaled(arena, &inner, Some(p));
                            out.without_zeros(arena)
                        } else {
                            self.values.insert(*s);
                            Form::single(vec![(*s, Rational::ONE)], p)
                        }
                    }
                    _ => Form::single(monomial(arena, &state), p),
                }
            }
            Node::Pow(b, e) => {
                let one = arena.one();
                Form::single(vec![(b, e)], one)
            }
            _ => {
                let one = arena.one();
                Form::single(vec![(id, Rational::ONE)], one)
            }
        };
        self.memo.insert(id, form.clone());
        form
    }
}

/// Whether `P · Σ c_k m_k` may become `Σ (P c_k) m_k`: a sign always (it
/// becomes subtractions); otherwise when at most one term has the coefficient
/// ±1, the only terms that gain a multiplication, against the one `P ·`
/// saved. The gain comes in the sums above, where distributed terms meet
/// like monomials (a linear law becomes one dot product).
fn distributing_pays(arena: &mut Arena, p: Id, inner: &Form) -> bool {
    if arena.as_num(p).is_some_and(|r| r.abs().is_one()) {
        return true;
    }
    let unit = inner
        .0
        .iter()
        .filter(|(m, c)| !m.is_empty() && arena.as_num(**c).is_some_and(|r| r.abs().is_one()))
        .count();
    unit <= 1
}

/// The monomial of a product's state factors: `a^e` for a power, `a¹` else
/// (canonical products hold each base once).
fn monomial(arena: &Arena, factors: &[Id]) -> Monomial {
    let mut m: Monomial = factors
        .iter()
        .map(|&f| match arena.node(f) {
            Node::Pow(b, e) => (*b, *e),
            _ => (f, Rational::ONE),
        })
        .collect();
    m.sort();
    m
}
