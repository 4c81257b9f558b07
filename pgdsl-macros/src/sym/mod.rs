//! The symbolic engine: a hash-consed expression arena.
//!
//! Expressions live in one flat arena of [`Node`]s addressed by [`Id`]; a
//! node's children always have smaller ids than the node itself, and a memo
//! map makes every structurally distinct expression exist exactly once
//! (the design of egg's `RecExpr`). Consequences the rest of the macro relies on:
//! - structural equality is id equality, so a common subexpression is simply
//!   an id with several parents (see `emit::cse`);
//! - arena order is a valid order for `let` bindings;
//! - derivatives are memoised on `(expr, var)`, which matters because the
//!   backstepping recursion differentiates the same virtual controls again
//!   and again.
//!
//! The smart constructors (one operator family per file) canonicalise:
//! n-ary sums and products are flattened and sorted, constants folded, like
//! terms and like powers combined. Each rule's doc comment states its identity.

mod add;
mod diff;
#[cfg(test)]
mod display;
mod eval;
mod func;
mod mul;
pub mod number;
mod poly;
mod pow;
mod select;
mod subst;
mod vars;

use std::collections::HashMap;

#[cfg(test)]
pub use eval::Env;
pub use number::Rational;

/// Index of a node in the [`Arena`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Id(u32);

impl Id {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A symbol: a state, parameter, design constant... The arena only knows its
/// name; what it stands for is the business of the stage that created it.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Sym(u32);

impl Sym {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Elementary functions of one argument.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Func {
    Sin,
    Cos,
    Exp,
    Ln,
    Abs,
    /// `sign(0) = 0`, the a.e. derivative of `abs`.
    Sign,
}

/// Comparison guarding a [`Node::Select`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Cmp {
    #[allow(dead_code)] // the engine's piecewise support; the weighting uses `Le`
    Lt,
    Le,
}

/// Functions known only by name and derivative chain.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Callee {
    /// φ^(k), the k-th derivative of the K∞ weighting function φ of the
    /// subsystem (k = 0 is φ itself); d/dV0 φ^(k) = φ^(k+1).
    Phi(u8),
}

#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    Num(Rational),
    /// π, kept symbolic so that `π²/4` stays exact.
    Pi,
    Sym(Sym),
    /// Σ terms: at least two, none an `Add`, at most one `Num` (first), sorted.
    Add(Box<[Id]>),
    /// Π factors: at least two, none a `Mul`, at most one `Num` (first), sorted.
    Mul(Box<[Id]>),
    /// `base^exp` with a rational exponent ∉ {0, 1}.
    Pow(Id, Rational),
    Func(Func, Id),
    /// `if lhs (cmp) rhs { then } else { otherwise }`: piecewise functions.
    Select {
        cmp: Cmp,
        lhs: Id,
        rhs: Id,
        then: Id,
        otherwise: Id,
    },
    /// `Σ_k coeffs[k] · x^k`, evaluated by Horner's rule; used for series.
    Poly(Id, Box<[Rational]>),
    Call(Callee, Id),
}

impl Node {
    /// Arithmetic operations of the node itself (its children counted
    /// separately): what printing it costs.
    pub fn ops(&self) -> usize {
        match self {
            Node::Num(_) | Node::Pi | Node::Sym(_) => 0,
            Node::Add(xs) | Node::Mul(xs) => xs.len() - 1,
            Node::Pow(..) | Node::Func(..) | Node::Call(..) | Node::Select { .. } => 1,
            Node::Poly(_, cs) => 2 * (cs.len() - 1),
        }
    }

    /// Children in a fixed order.
    pub fn children(&self) -> Vec<Id> {
        match self {
            Node::Num(_) | Node::Pi | Node::Sym(_) => Vec::new(),
            Node::Add(xs) | Node::Mul(xs) => xs.to_vec(),
            Node::Pow(b, _) | Node::Func(_, b) | Node::Poly(b, _) | Node::Call(_, b) => vec![*b],
            Node::Select {
                lhs,
                rhs,
                then,
                otherwise,
                ..
            } => vec![*lhs, *rhs, *then, *otherwise],
        }
    }
}

/// The expression arena.
#[derive(Default)]
pub struct Arena {
    nodes: Vec<Node>,
    memo: HashMap<Node, Id>,
    names: Vec<String>,
    diff_memo: HashMap<(Id, Sym), Id>,
    vars_memo: Vec<Option<vars::VarSet>>,
    overflow: bool,
}

impl Arena {
    pub fn new() -> Self {
        Self::default()
    }

    /// Interns `node`: returns the existing id of an equal node, or a new one.
    /// Constructors call this only with canonical nodes.
    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.memo.get(&node) {
            return id;
        }
        let id = Id(u32::try_from(self.nodes.len()).expect("expression arena exceeds u32 ids"));
        self.nodes.push(node.clone());
        self.memo.insert(node, id);
        id
    }

    /// Interns `node` as it is, without canonicalising: only for the sharing
    /// stage, which builds nested sums on purpose after all algebra is done.
    pub fn raw(&mut self, node: Node) -> Id {
        self.intern(node)
    }

    /// Operations of the distinct nodes reachable from `roots`: what code
    /// for them costs when every repeated node is computed once, before the
    /// sharing stage extracts pairs. One pass over the DAG; the expansion
    /// budget watches it while the recursion runs.
    pub fn distinct_ops(&self, roots: &[Id]) -> usize {
        let mut seen = std::collections::HashSet::new();
        let mut stack: Vec<Id> = roots.to_vec();
        let mut total = 0;
        while let Some(id) = stack.pop() {
            if seen.insert(id) {
                total += self.node(id).ops();
                stack.extend(self.node(id).children());
            }
        }
        total
    }

    pub fn node(&self, id: Id) -> &Node {
        &self.nodes[id.index()]
    }

    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether exact arithmetic overflowed somewhere (the result is then unusable).
    pub fn overflowed(&self) -> bool {
        self.overflow
    }

    fn checked(&mut self, r: Result<Rational, number::Overflow>) -> Rational {
        r.unwrap_or_else(|_| {
            self.overflow = true;
            Rational::ZERO
        })
    }

    /// A fresh symbol named `name` (names are for display only; two symbols
    /// may share a name).
    pub fn symbol(&mut self, name: &str) -> Sym {
        let s = Sym(u32::try_from(self.names.len()).expect("too many symbols"));
        self.names.push(name.to_owned());
        s
    }

    pub fn sym_name(&self, s: Sym) -> &str {
        &self.names[s.index()]
    }

    pub fn var(&mut self, s: Sym) -> Id {
        self.intern(Node::Sym(s))
    }

    pub fn num(&mut self, r: Rational) -> Id {
        self.intern(Node::Num(r))
    }

    pub fn int(&mut self, n: i128) -> Id {
        self.num(Rational::int(n))
    }

    pub fn zero(&mut self) -> Id {
        self.int(0)
    }

    pub fn one(&mut self) -> Id {
        self.int(1)
    }

    pub fn pi(&mut self) -> Id {
        self.intern(Node::Pi)
    }

    pub fn call(&mut self, callee: Callee, arg: Id) -> Id {
        self.intern(Node::Call(callee, arg))
    }

    /// The constant value of `id`, if it is a number.
    pub fn as_num(&self, id: Id) -> Option<Rational> {
        match self.node(id) {
            Node::Num(r) => Some(*r),
            _ => None,
        }
    }

    pub fn is_zero(&self, id: Id) -> bool {
        self.as_num(id).is_some_and(Rational::is_zero)
    }

    pub fn neg(&mut self, a: Id) -> Id {
        let m = self.int(-1);
        self.mul(vec![m, a])
    }

    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        let nb = self.neg(b);
        self.add(vec![a, nb])
    }

    pub fn add2(&mut self, a: Id, b: Id) -> Id {
        self.add(vec![a, b])
    }

    pub fn mul2(&mut self, a: Id, b: Id) -> Id {
        self.mul(vec![a, b])
    }

    pub fn div(&mut self, a: Id, b: Id) -> Id {
        let inv = self.pow(b, Rational::MINUS_ONE);
        self.mul(vec![a, inv])
    }

    pub fn scale(&mut self, c: Rational, a: Id) -> Id {
        let c = self.num(c);
        self.mul(vec![c, a])
    }

    pub fn powi(&mut self, a: Id, e: i128) -> Id {
        self.pow(a, Rational::int(e))
    }

    pub fn sqrt(&mut self, a: Id) -> Id {
        self.pow(a, Rational::HALF)
    }
}

#[cfg(test)]
mod tests;
