//! Common subexpressions: which nodes of a function get a `let` binding.
//!
//! Hash-consing already made every repeated subexpression one node; what is
//! left is counting its uses. A node is bound when it is used more than once,
//! when it is a piecewise `if` (a statement, not an operand), or when the
//! synthesis gave it a name (`s`, `xi_star_1`, …) that helps a reader.
//! Arena order is children-first, so ascending ids are a valid binding order.

use std::collections::{BTreeSet, HashMap, HashSet};

use crate::sym::{Arena, Id, Node};

pub fn is_leaf(node: &Node) -> bool {
    matches!(node, Node::Num(_) | Node::Pi | Node::Sym(_))
}

/// Children visited in the scope of `node`: a `Select`'s branches are
/// scopes of their own, evaluated only when taken.
pub fn scope_children(node: &Node) -> Vec<Id> {
    match node {
        Node::Select { lhs, rhs, .. } => vec![*lhs, *rhs],
        other => other.children(),
    }
}

/// The nodes to bind in a scope with these roots, in binding order.
pub fn plan(arena: &Arena, roots: &[Id], outer: &HashSet<Id>, named: &HashMap<Id, String>) -> Vec<Id> {
    let mut uses: HashMap<Id, usize> = HashMap::new();
    let mut stack: Vec<Id> = roots.to_vec();
    while let Some(id) = stack.pop() {
        let count = uses.entry(id).or_insert(0);
        *count += 1;
        if *count > 1 || outer.contains(&id) {
            continue;
        }
        stack.extend(scope_children(arena.node(id)));
    }
    let mut bind: BTreeSet<Id> = BTreeSet::new();
    for (&id, &n) in &uses {
        if outer.contains(&id) {
            continue;
        }
        let node = arena.node(id);
        if is_leaf(node) {
            continue;
        }
        if cheap(arena, node) {
            continue;
        }
        let root = roots.contains(&id);
        if n >= 2 || matches!(node, Node::Select { .. }) || (named.contains_key(&id) && !root) {
            bind.insert(id);
        }
    }
    bind.into_iter().collect()
}

/// `1/h` or `x²` of a leaf reads better inline (`… / (2.0 * h)`) than as a temporary.
fn cheap(arena: &Arena, node: &Node) -> bool {
    match node {
        Node::Pow(b, e) => is_leaf(arena.node(*b)) && e.is_integer() && e.num().abs() <= 2,
        _ => false,
    }
}

/// Arithmetic operations of a node itself (its children counted separately).
pub fn ops(node: &Node) -> usize {
    node.ops()
}
