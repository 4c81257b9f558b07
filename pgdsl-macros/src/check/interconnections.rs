//! Interconnections: each enters exactly one level, and has exactly one
//! bound, whose terms depend on z states only.

use syn::Ident;

use super::Role;
use super::equations::Scope;
use super::suggest::{nearest, undeclared};
use crate::ast::*;
use crate::errors::Errors;

/// Each interconnection appears in the equations, at one level only.
pub(super) fn check_uses(
    scope: &Scope,
    interconnections: &[Ident],
    equations: &[Equation],
    errs: &mut Errors,
) {
    let kappa = scope.kappa();
    for s in interconnections {
        let uses: Vec<usize> = equations
            .iter()
            .enumerate()
            .filter(|(_, e)| e.rhs.find(&s.to_string()).is_some())
            .map(|(k, _)| k)
            .collect();
        let z_uses = uses.iter().filter(|&&k| k < kappa).count();
        let chain_uses = uses.len() - z_uses;
        if uses.is_empty() {
            errs.push(
                s.span(),
                format!("interconnection `{s}` does not appear in any equation"),
            );
        } else if chain_uses > 1 || (chain_uses == 1 && z_uses > 0) {
            // Point at the use on the second level it enters.
            let second = &equations[if z_uses > 0 { uses[z_uses] } else { uses[1] }];
            let first = &equations[uses[0]].state;
            errs.push(
                second.rhs.find(&s.to_string()).unwrap_or(s.span()),
                format!(
                    "interconnection `{s}` appears at more than one level (it already enters `d/dt {first}`); declare one interconnection per level"
                ),
            );
        }
    }
}

/// Each bound to the slot of its interconnection; a bound for anything else,
/// a second bound and an interconnection without bound are errors.
pub(super) fn assign_bounds(
    scope: &Scope,
    interconnections: &[Ident],
    bounds: Vec<Bound>,
    errs: &mut Errors,
) -> Vec<Option<Bound>> {
    let mut slots: Vec<Option<Bound>> = interconnections.iter().map(|_| None).collect();
    let mut rejected = false;
    for b in bounds {
        match scope.roles.get(&b.symbol.to_string()) {
            Some(Role::Interconnection(i)) if slots[*i].is_some() => {
                errs.push(b.symbol.span(), format!("second bound for `{}`", b.symbol));
            }
            Some(Role::Interconnection(i)) => {
                let i = *i;
                check_terms(scope, &b, errs);
                slots[i] = Some(b);
            }
            Some(other) => {
                errs.push(
                    b.symbol.span(),
                    format!(
                        "`{}` is {}; bounds `|Δ| <= …` are declared for interconnections",
                        b.symbol,
                        other.noun()
                    ),
                );
                rejected = true;
            }
            None => {
                errs.push(
                    b.symbol.span(),
                    not_an_interconnection(&b.symbol, interconnections),
                );
                rejected = true;
            }
        }
    }
    // As for equations: a rejected bound is most likely the missing one.
    if !rejected {
        for (s, b) in interconnections.iter().zip(&slots) {
            if b.is_none() {
                errs.push(
                    s.span(),
                    format!("no bound `|{s}| <= sum_j(…)` for interconnection `{s}`"),
                );
            }
        }
    }
    slots
}

fn not_an_interconnection(sym: &Ident, interconnections: &[Ident]) -> String {
    match nearest(&sym.to_string(), interconnections) {
        Some(s) => format!("`{sym}` is not a declared interconnection (did you mean `{s}`?)"),
        None => format!("`{sym}` is not a declared interconnection (add `interconnection {sym};`)"),
    }
}

/// A bound's terms depend on z states only.
fn check_terms(scope: &Scope, b: &Bound, errs: &mut Errors) {
    for t in &b.terms {
        match scope.roles.get(&t.state.to_string()) {
            Some(Role::Z(_)) => {}
            Some(Role::Chain(_)) => errs.push(
                t.state.span(),
                format!(
                    "interconnection bounds may only depend on z states; `{}` is a chain state",
                    t.state
                ),
            ),
            Some(other) => errs.push(
                t.state.span(),
                format!(
                    "interconnection bounds depend on z states; `{}` is {}",
                    t.state,
                    other.noun()
                ),
            ),
            None => errs.push(t.state.span(), undeclared(&t.state.to_string(), scope.roles)),
        }
    }
}
