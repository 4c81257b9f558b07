//! One equation per state, and the symbols each may use: declared ones, in
//! lower-triangular order (`d/dt ξ_m` may use z, ξ₁…ξ_{m+1}; only the last
//! level the input).

use std::collections::BTreeMap;

use syn::Ident;

use super::declarations::Declarations;
use super::suggest::{nearest, undeclared};
use super::{CONSTANTS, Role};
use crate::ast::*;
use crate::errors::Errors;

/// What the equation checks read of the declarations.
pub(super) struct Scope<'a> {
    pub z: &'a [Ident],
    pub chain: &'a [Ident],
    pub input: &'a Ident,
    pub roles: &'a BTreeMap<String, Role>,
}

impl<'a> Scope<'a> {
    pub fn new(decls: &'a Declarations, roles: &'a BTreeMap<String, Role>) -> Self {
        Scope {
            z: &decls.z,
            chain: &decls.chain,
            input: &decls.input,
            roles,
        }
    }

    pub fn kappa(&self) -> usize {
        self.z.len()
    }

    pub fn r(&self) -> usize {
        self.chain.len()
    }

    /// Index of a state in `z₁…z_κ, ξ₁…ξ_r`.
    fn state_index(&self, id: &Ident) -> Option<usize> {
        match self.roles.get(&id.to_string()) {
            Some(Role::Z(i)) => Some(*i),
            Some(Role::Chain(m)) => Some(self.kappa() + m),
            _ => None,
        }
    }

    fn state(&self, k: usize) -> &Ident {
        if k < self.kappa() {
            &self.z[k]
        } else {
            &self.chain[k - self.kappa()]
        }
    }
}

/// Each equation to the slot of its state; a second equation, one for a
/// non-state and a state without equation are errors.
pub(super) fn assign(scope: &Scope, equations: Vec<Equation>, errs: &mut Errors) -> Vec<Option<Equation>> {
    let mut slots: Vec<Option<Equation>> = (0..scope.kappa() + scope.r()).map(|_| None).collect();
    let mut rejected = false;
    for eq in equations {
        match scope.state_index(&eq.state) {
            None => {
                errs.push(eq.state.span(), not_a_state(scope, &eq.state));
                rejected = true;
            }
            Some(k) if slots[k].is_some() => {
                errs.push(eq.state.span(), format!("second equation for `{}`", eq.state));
                rejected = true;
            }
            Some(k) => slots[k] = Some(eq),
        }
    }
    // A rejected equation is most likely the missing one (a typo, a copy not
    // renamed): report it alone rather than a second error for the same slip.
    if !rejected {
        for (k, slot) in slots.iter().enumerate() {
            if slot.is_none() {
                let s = scope.state(k);
                errs.push(s.span(), format!("no equation `d/dt {s} = …` for state `{s}`"));
            }
        }
    }
    slots
}

/// "`gamma` is an interconnection, not a state", or a suggestion.
fn not_a_state(scope: &Scope, state: &Ident) -> String {
    match scope.roles.get(&state.to_string()) {
        Some(role) => format!(
            "`{state}` is {}, not a state: only states have equations `d/dt x = …`",
            role.noun()
        ),
        None => match nearest(&state.to_string(), scope.z.iter().chain(scope.chain)) {
            Some(s) => format!("`{state}` is not a declared state (did you mean `{s}`?)"),
            None => format!("`{state}` is not a declared state"),
        },
    }
}

/// Symbols in equations: declared, and lower-triangular.
pub(super) fn check_symbols(scope: &Scope, equations: &[Equation], errs: &mut Errors) {
    for (k, eq) in equations.iter().enumerate() {
        for id in eq.rhs.idents() {
            let key = id.to_string();
            match scope.roles.get(&key).copied() {
                None if CONSTANTS.contains(&key.as_str()) => {}
                None => errs.push(id.span(), undeclared(&key, scope.roles)),
                Some(role) => check_role(scope, k, id, role, errs),
            }
        }
    }
}

/// A declared symbol `id` in the equation of state `k`.
fn check_role(scope: &Scope, k: usize, id: &Ident, role: Role, errs: &mut Errors) {
    let (kappa, r) = (scope.kappa(), scope.r());
    let allowed_chain = if k < kappa { 0 } else { k - kappa + 1 };
    match role {
        Role::Chain(m) if m > allowed_chain => errs.push(
            id.span(),
            format!(
                "`{id}` is a later state of the chain: {} (lower-triangular form)",
                level_scope(scope, k)
            ),
        ),
        Role::Input if k != kappa + r - 1 => errs.push(
            id.span(),
            format!(
                "the input `{id}` may only drive the last chain state `{}`",
                scope.chain[r - 1]
            ),
        ),
        Role::Coefficient(_) => errs.push(
            id.span(),
            format!("`{id}` is a bound coefficient; it may only appear in a bound `|Δ| <= sum_j(…)`"),
        ),
        _ => {}
    }
}

/// What the equation of state `k` may use, for the lower-triangular error.
fn level_scope(scope: &Scope, k: usize) -> String {
    let kappa = scope.kappa();
    if k < kappa {
        return format!(
            "the z-block may use z and the first chain state `{}`",
            scope.chain[0]
        );
    }
    let own = &scope.chain[k - kappa];
    match scope.chain.get(k - kappa + 1) {
        Some(next) => format!("`d/dt {own}` may use z, the chain up to `{own}`, and `{next}` linearly"),
        None => format!(
            "`d/dt {own}` may use z, the chain and the input `{}`",
            scope.input
        ),
    }
}

/// A declared disturbance must enter somewhere (else declare none).
pub(super) fn check_disturbance_used(disturbance: Option<&Ident>, equations: &[Equation], errs: &mut Errors) {
    let Some(d) = disturbance else { return };
    if !equations.iter().any(|e| e.rhs.find(&d.to_string()).is_some()) {
        errs.push(
            d.span(),
            format!("the disturbance `{d}` does not appear in any equation; remove the declaration if the model has none"),
        );
    }
}
