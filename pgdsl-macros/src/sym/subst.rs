//! Substitution of symbols by expressions.

use std::collections::HashMap;

use super::{Arena, Id, Node, Sym};

impl Arena {
    /// `id` with every symbol in `map` replaced, rebuilt through the
    /// canonicalising constructors (so `f(0)` simplifies as it should).
    pub fn subst(&mut self, id: Id, map: &HashMap<Sym, Id>) -> Id {
        let mut memo = HashMap::new();
        self.subst_memo(id, map, &mut memo)
    }

    fn subst_memo(&mut self, id: Id, map: &HashMap<Sym, Id>, memo: &mut HashMap<Id, Id>) -> Id {
        if let Some(&r) = memo.get(&id) {
            return r;
        }
        if !map.keys().any(|&s| self.depends_on(id, s)) {
            return id;
        }
        let r = match self.node(id).clone() {
            Node::Sym(s) => map.get(&s).copied().unwrap_or(id),
            Node::Num(_) | Node::Pi => id,
            Node::Add(ts) => {
                let ts = ts.iter().map(|&t| self.subst_memo(t, map, memo)).collect();
                self.add(ts)
            }
            Node::Mul(fs) => {
                let fs = fs.iter().map(|&f| self.subst_memo(f, map, memo)).collect();
                self.mul(fs)
            }
            Node::Pow(b, e) => {
                let b = self.subst_memo(b, map, memo);
                self.pow(b, e)
            }
            Node::Func(f, a) => {
                let a = self.subst_memo(a, map, memo);
                self.func(f, a)
            }
            Node::Select {
                cmp,
                lhs,
                rhs,
                then,
                otherwise,
            } => {
                let l = self.subst_memo(lhs, map, memo);
                let r = self.subst_memo(rhs, map, memo);
                let t = self.subst_memo(then, map, memo);
                let o = self.subst_memo(otherwise, map, memo);
                self.select(cmp, l, r, t, o)
            }
            Node::Poly(x, cs) => {
                let x = self.subst_memo(x, map, memo);
                self.poly(x, &cs)
            }
            Node::Call(c, a) => {
                let a = self.subst_memo(a, map, memo);
                self.call(c, a)
            }
        };
        memo.insert(id, r);
        r
    }
}
