//! Symbolic differentiation, one rule per operator.

use super::{Arena, Callee, Func, Id, Node, Rational, Sym};

impl Arena {
    /// `∂ id / ∂ v`, memoised on `(id, v)`.
    pub fn diff(&mut self, id: Id, v: Sym) -> Id {
        if !self.depends_on(id, v) {
            return self.zero();
        }
        if let Some(&d) = self.diff_memo.get(&(id, v)) {
            return d;
        }
        let d = match self.node(id).clone() {
            // d v / d v = 1 (a symbol that depends on v is v).
            Node::Sym(_) => self.one(),
            // Numbers and π do not depend on anything (handled above).
            Node::Num(_) | Node::Pi => self.zero(),
            // d(Σ tᵢ) = Σ tᵢ'
            Node::Add(ts) => {
                let ds: Vec<Id> = ts.iter().map(|&t| self.diff(t, v)).collect();
                self.add(ds)
            }
            // d(Π fᵢ) = Σᵢ fᵢ' Π_{j≠i} fⱼ   (product rule)
            Node::Mul(fs) => {
                let mut terms = Vec::new();
                for i in 0..fs.len() {
                    if !self.depends_on(fs[i], v) {
                        continue;
                    }
                    let di = self.diff(fs[i], v);
                    let mut parts = fs.to_vec();
                    parts[i] = di;
                    terms.push(self.mul(parts));
                }
                self.add(terms)
            }
            // d(uᵉ) = e uᵉ⁻¹ u'   (covers 1/u, √u and integer powers)
            Node::Pow(u, e) => {
                let du = self.diff(u, v);
                let em1 = e.sub(Rational::ONE);
                let em1 = self.checked(em1);
                let p = self.pow(u, em1);
                let k = self.num(e);
                self.mul(vec![k, p, du])
            }
            Node::Func(f, u) => {
                let du = self.diff(u, v);
                let outer = match f {
                    // d sin u = cos u · u'
                    Func::Sin => self.cos(u),
                    // d cos u = −sin u · u'
                    Func::Cos => {
                        let s = self.sin(u);
                        self.neg(s)
                    }
                    // d exp u = exp u · u'
                    Func::Exp => id,
                    // d ln u = u' / u
                    Func::Ln => self.pow(u, Rational::MINUS_ONE),
                    // d|u| = sign(u) · u'   (a.e.; sign 0 = 0)
                    Func::Abs => self.func(Func::Sign, u),
                    // d sign u = 0   (a.e.)
                    Func::Sign => self.zero(),
                };
                self.mul(vec![outer, du])
            }
            // d(if c {a} else {b}) = if c {a'} else {b'}   (a.e.: the switching
            // surface has measure zero; continuity there is the model's business)
            Node::Select {
                cmp,
                lhs,
                rhs,
                then,
                otherwise,
            } => {
                let dt = self.diff(then, v);
                let de = self.diff(otherwise, v);
                self.select(cmp, lhs, rhs, dt, de)
            }
            // d(Σ cₖ xᵏ) = (Σ k cₖ xᵏ⁻¹) · x'
            Node::Poly(x, cs) => {
                let dx = self.diff(x, v);
                let mut dc = Vec::with_capacity(cs.len().saturating_sub(1));
                for (k, c) in cs.iter().enumerate().skip(1) {
                    let p = c.mul(Rational::int(k as i128));
                    dc.push(self.checked(p));
                }
                let p = self.poly(x, &dc);
                self.mul(vec![p, dx])
            }
            // d φ⁽ᵏ⁾(u) = φ⁽ᵏ⁺¹⁾(u) · u'
            Node::Call(Callee::Phi(k), u) => {
                let du = self.diff(u, v);
                let next = self.call(Callee::Phi(k + 1), u);
                self.mul(vec![next, du])
            }
        };
        self.diff_memo.insert((id, v), d);
        d
    }
}
