//! Piecewise functions.

use super::{Arena, Cmp, Id, Node};

impl Arena {
    /// `if lhs (cmp) rhs { then } else { otherwise }`, canonical:
    /// - `if c { a } else { a } = a`;
    /// - a comparison of two numbers is decided at once.
    pub fn select(&mut self, cmp: Cmp, lhs: Id, rhs: Id, then: Id, otherwise: Id) -> Id {
        if then == otherwise {
            return then;
        }
        if let (Some(l), Some(r)) = (self.as_num(lhs), self.as_num(rhs)) {
            let holds = match cmp {
                Cmp::Lt => l < r,
                Cmp::Le => l <= r,
            };
            return if holds { then } else { otherwise };
        }
        self.intern(Node::Select {
            cmp,
            lhs,
            rhs,
            then,
            otherwise,
        })
    }
}
