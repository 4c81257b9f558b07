//! Canonical elementary functions.

use super::{Arena, Func, Id, Node};

impl Arena {
    /// `f(a)`, canonical:
    /// - `sin 0 = 0`, `cos 0 = 1`, `exp 0 = 1`, `ln 1 = 0`;
    /// - `sin(−a) = −sin a`, `cos(−a) = cos a`, `sign(−a) = −sign a`,
    ///   `|−a| = |a|` (a negative coefficient is pulled out, so each pair is one node);
    /// - `|c·a| = |c|·|a|`, `||a|| = |a|`, `|c| `, `sign c` folded for numbers;
    /// - `exp(ln a) = a`.
    pub fn func(&mut self, f: Func, a: Id) -> Id {
        if let Some(c) = self.as_num(a) {
            match f {
                Func::Sin | Func::Sign if c.is_zero() => return self.zero(),
                Func::Cos | Func::Exp if c.is_zero() => return self.one(),
                Func::Ln if c.is_one() => return self.zero(),
                Func::Abs => return self.num(c.abs()),
                Func::Sign => {
                    let s = if c.is_negative() { -1 } else { 1 };
                    return self.int(s);
                }
                _ => {}
            }
        }
        let (c, rest) = self.split_coefficient(a);
        match f {
            // A number is its coefficient times 1: `sin(−2) = −sin 2`.
            Func::Sin | Func::Sign if c.is_negative() => {
                let rest = rest.unwrap_or_else(|| self.one());
                let pos = self.scale(c.neg(), rest);
                let v = self.func(f, pos);
                return self.neg(v);
            }
            Func::Cos if c.is_negative() => {
                let rest = rest.unwrap_or_else(|| self.one());
                let pos = self.scale(c.neg(), rest);
                return self.func(f, pos);
            }
            Func::Abs => {
                if !c.is_one() {
                    let inner = self.func(Func::Abs, rest.expect("nonconstant"));
                    return self.scale(c.abs(), inner);
                }
                if let Node::Func(Func::Abs, _) = self.node(a) {
                    return a;
                }
            }
            Func::Exp => {
                if let Node::Func(Func::Ln, inner) = self.node(a) {
                    return *inner;
                }
            }
            _ => {}
        }
        self.intern(Node::Func(f, a))
    }

    pub fn sin(&mut self, a: Id) -> Id {
        self.func(Func::Sin, a)
    }

    pub fn cos(&mut self, a: Id) -> Id {
        self.func(Func::Cos, a)
    }
}
