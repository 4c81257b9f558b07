//! Canonical powers (covers division, square roots and integer powers).

use super::{Arena, Id, Node, Rational};

impl Arena {
    /// `base^e`, canonical:
    /// - `a⁰ = 1`, `a¹ = a`;
    /// - `cᵉ` folded for a rational `c` and integer `e` (and exact roots such as `4^½ = 2`);
    /// - `(aᵖ)ᵉ = aᵖᵉ` for integer `e` (valid wherever `aᵖ` is defined);
    /// - `(a · b)ᵉ = aᵉ · bᵉ` for integer `e`.
    ///
    /// `0` to a negative power stays symbolic; the lowering stage rejects a
    /// division by a constant zero with a spanned error before it gets here.
    pub fn pow(&mut self, base: Id, e: Rational) -> Id {
        if e.is_zero() {
            return self.one();
        }
        if e.is_one() {
            return base;
        }
        match self.node(base).clone() {
            Node::Num(c) => {
                if e.is_integer() {
                    if c.is_zero() && e.is_negative() {
                        return self.intern(Node::Pow(base, e));
                    }
                    let p = c.powi(e.num());
                    let p = self.checked(p);
                    return self.num(p);
                }
                if e.den() == 2
                    && let Some(root) = c.sqrt_exact()
                    && let Ok(p) = root.powi(e.num())
                {
                    return self.num(p);
                }
                self.intern(Node::Pow(base, e))
            }
            Node::Pow(inner, p) if e.is_integer() => {
                let pe = p.mul(e);
                let pe = self.checked(pe);
                self.pow(inner, pe)
            }
            Node::Mul(fs) if e.is_integer() => {
                let parts: Vec<Id> = fs.iter().map(|&f| self.pow(f, e)).collect();
                self.mul(parts)
            }
            _ => self.intern(Node::Pow(base, e)),
        }
    }
}
