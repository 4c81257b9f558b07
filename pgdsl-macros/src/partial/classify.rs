//! Which nodes are fixed, and which state-dependent nodes a law needs as values.

use std::collections::{BTreeSet, HashMap, HashSet};

use crate::sym::{Arena, Id, Node, Sym};

/// Whether a node is *fixed*: built from numbers, π, parameters, design values
/// and expansion-time constants only, so that its value is known once the
/// controller is built. Calls of the weighting helpers are never fixed (their
/// argument is `V0`).
pub struct Fixed<'a> {
    varying: &'a BTreeSet<Sym>,
    memo: HashMap<Id, bool>,
}

impl<'a> Fixed<'a> {
    pub fn new(varying: &'a BTreeSet<Sym>) -> Self {
        Fixed {
            varying,
            memo: HashMap::new(),
        }
    }

    pub fn is_fixed(&mut self, arena: &Arena, id: Id) -> bool {
        if let Some(&f) = self.memo.get(&id) {
            return f;
        }
        let f = match arena.node(id) {
            Node::Num(_) | Node::Pi => true,
            Node::Sym(s) => !self.varying.contains(s),
            Node::Call(..) => false,
            node => node.children().into_iter().all(|c| self.is_fixed(arena, c)),
        };
        self.memo.insert(id, f);
        f
    }
}

/// The state-dependent nodes reachable from `roots` that must be computed as
/// values: the roots; the base of every power; every state factor of a
/// product with two or more of them; the arguments of functions, calls and
/// series; the operands of a piecewise `if`. What is left are sums that only
/// ever appear scaled by fixed factors inside other sums: their terms are
/// distributed into their users.
pub fn materialized(arena: &Arena, fixed: &mut Fixed, roots: &[Id]) -> HashSet<Id> {
    let mut values: HashSet<Id> = HashSet::new();
    let mut seen: HashSet<Id> = HashSet::new();
    let mut stack: Vec<Id> = Vec::new();
    for &r in roots {
        if !fixed.is_fixed(arena, r) {
            values.insert(r);
            stack.push(r);
        }
    }
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        let varying: Vec<Id> = arena
            .node(id)
            .children()
            .into_iter()
            .filter(|&c| !fixed.is_fixed(arena, c))
            .collect();
        match arena.node(id) {
            Node::Add(_) | Node::Sym(_) | Node::Num(_) | Node::Pi => {}
            Node::Mul(_) => {
                let linear = varying.len() == 1 && !matches!(arena.node(varying[0]), Node::Pow(..));
                if !linear {
                    for &f in &varying {
                        values.insert(base(arena, f));
                    }
                }
            }
            Node::Pow(..) | Node::Func(..) | Node::Call(..) | Node::Poly(..) | Node::Select { .. } => {
                values.extend(varying.iter().copied());
            }
        }
        stack.extend(varying);
    }
    values
}

/// The base of a power, the node itself otherwise.
pub fn base(arena: &Arena, id: Id) -> Id {
    match arena.node(id) {
        Node::Pow(b, _) => *b,
        _ => id,
    }
}
