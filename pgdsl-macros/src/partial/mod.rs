//! Stage 5: partial evaluation. Parameters and design values are fixed once
//! a controller is built, the state changes on every call: each law is split
//! into the parameter-only coefficients, which the generated `new` evaluates
//! once, and a state part that reads them.
//!
//! 1. Classify every node: *fixed* when it depends on parameters, design
//!    values and expansion-time constants only (`classify`).
//! 2. Decide which state-dependent nodes must exist as values: the roots, the
//!    bases of powers and of products of two or more state factors, function
//!    arguments, the operands of a piecewise `if`. A sum used only linearly
//!    (scaled by fixed factors, inside other sums) is not one: it is
//!    distributed into its users (`classify::materialized`).
//! 3. Write each value as `Σ c_k · m_k`, a monomial `m_k` of values and states
//!    per term and one fixed coefficient `c_k` per monomial: fixed factors
//!    gather into the coefficient, like monomials add their coefficients, a
//!    coefficient that cancels to zero drops its term (`form`).
//! 4. Hoist every coefficient that costs an operation (anything but a
//!    number or a lone symbol) into a coefficient symbol, named after what
//!    it is (`hoist`); a fixed divisor thereby becomes a stored reciprocal.
//! 5. Rebuild the state part over the coefficient symbols (`rebuild`).
//!
//! A law linear in the state comes out as a dot product. The rebuilt nodes
//! are not canonical (a scaled sum stays a factor), so they are built raw,
//! like the sharing stage's, and nothing differentiates them afterwards.

mod classify;
mod form;
mod hoist;
mod rebuild;

#[cfg(test)]
mod tests;

use std::collections::{BTreeSet, HashMap};

use crate::sym::{Arena, Id, Sym};

pub use hoist::Coefficient;

/// One law to split: the function's name, its expressions, the names of
/// its roots and of the nodes the recursion named.
pub struct Law<'a> {
    pub function: &'a str,
    pub roots: &'a [Id],
    pub root_names: Vec<String>,
    pub named: &'a HashMap<Id, String>,
}

/// The state part of one law: its new roots, and the map from old to new
/// nodes of the values it computes (the names given to old nodes carry over).
pub struct StatePart {
    pub roots: Vec<Id>,
    pub renamed: HashMap<Id, Id>,
}

/// The laws split: the state part of each, and the coefficients they read.
pub struct Split {
    pub laws: Vec<StatePart>,
    pub coefficients: Vec<Coefficient>,
}

/// Splits `laws`; `varying` are the symbols that change from call to call
/// (states, inputs, interconnections, disturbance, the helpers' arguments).
pub fn evaluate(arena: &mut Arena, varying: &BTreeSet<Sym>, laws: &[Law]) -> Split {
    let mut fixed = classify::Fixed::new(varying);
    let mut coefficients = hoist::Hoister::default();
    let parts = laws
        .iter()
        .map(|law| {
            let values = classify::materialized(arena, &mut fixed, law.roots);
            let mut rebuild = rebuild::Rebuild::new(law, values);
            let mut tools = rebuild::Tools {
                arena: &mut *arena,
                fixed: &mut fixed,
                hoister: &mut coefficients,
            };
            let roots = law
                .roots
                .iter()
                .zip(&law.root_names)
                .map(|(&r, name)| rebuild.root(&mut tools, r, name))
                .collect();
            StatePart {
                roots,
                renamed: rebuild.renamed(),
            }
        })
        .collect();
    Split {
        laws: parts,
        coefficients: coefficients.into_coefficients(),
    }
}
