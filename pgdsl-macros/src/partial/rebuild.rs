//! The state part of one law: its values rebuilt from their normal forms,
//! over the coefficient symbols.

use std::collections::{HashMap, HashSet};

use super::Law;
use super::classify::Fixed;
use super::form::{Form, Forms};
use super::hoist::{Hoister, Site, SiteKind, Use};
use crate::sym::{Arena, Id, Node, Rational};

/// The arena, the classification and the coefficients found so far.
pub struct Tools<'a, 'v> {
    pub arena: &'a mut Arena,
    pub fixed: &'a mut Fixed<'v>,
    pub hoister: &'a mut Hoister,
}

pub struct Rebuild<'l> {
    law: &'l Law<'l>,
    forms: Forms,
    /// Old value → its rebuilt node.
    memo: HashMap<Id, Id>,
}

impl<'l> Rebuild<'l> {
    pub fn new(law: &'l Law<'l>, values: HashSet<Id>) -> Self {
        Rebuild {
            law,
            forms: Forms::new(values),
            memo: HashMap::new(),
        }
    }

    /// The map from old values to their rebuilt nodes.
    pub fn renamed(self) -> HashMap<Id, Id> {
        self.memo
    }

    /// A root of the law, named `name`: a fixed root is one coefficient.
    pub fn root(&mut self, t: &mut Tools, id: Id, name: &str) -> Id {
        if t.fixed.is_fixed(t.arena, id) {
            let site = self.site(name, SiteKind::Whole);
            let u = t.hoister.use_of(t.arena, id, &site);
            return used(t.arena, u, Vec::new());
        }
        self.value(t, id, Some(name))
    }

    /// A state-dependent value, rebuilt once.
    fn value(&mut self, t: &mut Tools, id: Id, owner: Option<&str>) -> Id {
        if let Some(&n) = self.memo.get(&id) {
            return n;
        }
        let new = match t.arena.node(id).clone() {
            Node::Sym(_) => id,
            Node::Func(f, a) => {
                let a = self.operand(t, a);
                t.arena.raw(Node::Func(f, a))
            }
            Node::Call(c, a) => {
                let a = self.operand(t, a);
                t.arena.raw(Node::Call(c, a))
            }
            Node::Poly(x, cs) => {
                let x = self.operand(t, x);
                t.arena.raw(Node::Poly(x, cs))
            }
            Node::Select {
                cmp,
                lhs,
                rhs,
                then,
                otherwise,
            } => {
                let lhs = self.operand(t, lhs);
                let rhs = self.operand(t, rhs);
                let then = self.operand(t, then);
                let otherwise = self.operand(t, otherwise);
                t.arena.raw(Node::Select {
                    cmp,
                    lhs,
                    rhs,
                    then,
                    otherwise,
                })
            }
            Node::Add(_) | Node::Mul(_) | Node::Pow(..) => {
                let form = self.forms.of(t.arena, t.fixed, id);
                let owner = self
                    .law
                    .named
                    .get(&id)
                    .map(String::as_str)
                    .or(owner)
                    .unwrap_or(self.law.function)
                    .to_owned();
                self.print(t, &form, &owner)
            }
            Node::Num(_) | Node::Pi => unreachable!("numbers are fixed"),
        };
        self.memo.insert(id, new);
        new
    }

    /// An operand of a function or a piecewise `if`: a value, or a coefficient.
    fn operand(&mut self, t: &mut Tools, id: Id) -> Id {
        if t.fixed.is_fixed(t.arena, id) {
            let site = self.site(self.law.function, SiteKind::Operand);
            let u = t.hoister.use_of(t.arena, id, &site);
            return used(t.arena, u, Vec::new());
        }
        self.value(t, id, None)
    }

    /// `Σ c_k · m_k` with each coefficient as the state part reads it.
    fn print(&mut self, t: &mut Tools, form: &Form, owner: &str) -> Id {
        let mut terms = Vec::new();
        for (m, &c) in &form.0 {
            let names = m.iter().map(|&(a, e)| self.atom_name(t.arena, a, e)).collect();
            let site = self.site(owner, SiteKind::Term(names));
            let u = t.hoister.use_of(t.arena, c, &site);
            let factors = m
                .iter()
                .map(|&(a, e)| {
                    let b = self.value(t, a, None);
                    if e.is_one() {
                        b
                    } else {
                        t.arena.raw(Node::Pow(b, e))
                    }
                })
                .collect();
            terms.push(used(t.arena, u, factors));
        }
        match terms.len() {
            0 => t.arena.zero(),
            1 => terms[0],
            _ => t.arena.raw(Node::Add(terms.into_boxed_slice())),
        }
    }

    fn site<'s>(&'s self, owner: &'s str, kind: SiteKind) -> Site<'s> {
        Site {
            function: self.law.function,
            owner,
            kind,
        }
    }

    /// `delta`, `omega_sq`, `inv_pz_2`: a monomial factor in a coefficient's name.
    fn atom_name(&self, arena: &Arena, atom: Id, e: Rational) -> String {
        let base = match arena.node(atom) {
            Node::Sym(s) => arena.sym_name(*s).to_owned(),
            _ => self
                .law
                .named
                .get(&atom)
                .cloned()
                .unwrap_or_else(|| "t".to_owned()),
        };
        if e.is_one() {
            return base;
        }
        if e == Rational::MINUS_ONE {
            return format!("inv_{base}");
        }
        if e == Rational::int(2) {
            return format!("{base}_sq");
        }
        if e == Rational::HALF {
            return format!("sqrt_{base}");
        }
        if e.is_integer() && !e.is_negative() {
            return format!("{base}_pow{}", e.num());
        }
        if e.is_integer() {
            return format!("inv_{base}_pow{}", -e.num());
        }
        format!("{base}_pow")
    }
}

/// `u · Π factors` as a raw node: the coefficient first, the factors in id
/// order (so that equal terms are one node).
fn used(arena: &mut Arena, u: Use, mut factors: Vec<Id>) -> Id {
    let r = match u {
        Use::Number(r) => r,
        Use::Scaled(r, x) => {
            factors.push(x);
            r
        }
    };
    factors.sort();
    if factors.is_empty() {
        return arena.num(r);
    }
    if r.is_one() && factors.len() == 1 {
        return factors[0];
    }
    if !r.is_one() {
        let k = arena.num(r);
        factors.insert(0, k);
    }
    arena.raw(Node::Mul(factors.into_boxed_slice()))
}
