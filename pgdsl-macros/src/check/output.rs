//! The output (z states and parameters only) and the weighting (sin-type
//! only if every bound term is sin-type).

use std::collections::BTreeMap;

use proc_macro2::Span;

use super::suggest::undeclared;
use super::{CONSTANTS, Role};
use crate::ast::*;
use crate::errors::Errors;

/// The output reads z states and parameters only.
pub(super) fn check_output(output: &Output, roles: &BTreeMap<String, Role>, errs: &mut Errors) {
    for id in output.expr.idents() {
        let key = id.to_string();
        match roles.get(&key) {
            Some(Role::Z(_) | Role::Param(_)) => {}
            Some(other) => errs.push(
                id.span(),
                format!(
                    "the output is a linear function of the z states; `{key}` is {}",
                    other.noun()
                ),
            ),
            None if CONSTANTS.contains(&key.as_str()) => {}
            None => errs.push(id.span(), undeclared(&key, roles)),
        }
    }
}

/// The declared weighting, or the one the bounds call for: linear as soon
/// as one term is linear (docs/theory.md §2, step r+1).
pub(super) fn choose_weighting(
    declared: Option<(Span, WeightingKind)>,
    bounds: &[Option<Bound>],
    errs: &mut Errors,
) -> WeightingKind {
    let first_linear = bounds
        .iter()
        .flatten()
        .flat_map(|b| &b.terms)
        .find(|t| t.kind == TermKind::Linear);
    match (declared, first_linear) {
        (Some((_, WeightingKind::Sin)), Some(t)) => {
            errs.push(
                t.state.span(),
                "a `sin` weighting needs sin-type bound terms only; this term is linear",
            );
            WeightingKind::Linear
        }
        (Some((_, k)), _) => k,
        (None, Some(_)) => WeightingKind::Linear,
        (None, None) if bounds.iter().flatten().next().is_some() => WeightingKind::Sin,
        // No interconnection at all: nothing to dominate, φ linear with φ' = l.
        (None, None) => WeightingKind::Linear,
    }
}
