//! Every declared name unique across all roles, none a built-in; bound
//! coefficient families introduced by their first use in a bound.

use std::collections::BTreeMap;

use syn::Ident;

use super::declarations::Declarations;
use super::{CONSTANTS, FUNCTIONS, Role};
use crate::errors::Errors;

pub(super) struct Names {
    pub roles: BTreeMap<String, Role>,
    /// Bound coefficient families, in order of first appearance.
    pub coefficients: Vec<Ident>,
}

pub(super) fn resolve(decls: &Declarations, errs: &mut Errors) -> Names {
    let mut roles: BTreeMap<String, Role> = BTreeMap::new();
    for (i, p) in decls.params.iter().enumerate() {
        declare(&mut roles, &p.name, Role::Param(i), errs);
    }
    for (i, s) in decls.z.iter().enumerate() {
        declare(&mut roles, s, Role::Z(i), errs);
    }
    for (i, s) in decls.chain.iter().enumerate() {
        declare(&mut roles, s, Role::Chain(i), errs);
    }
    declare(&mut roles, &decls.input, Role::Input, errs);
    if let Some(d) = &decls.disturbance {
        declare(&mut roles, d, Role::Disturbance, errs);
    }
    for (i, s) in decls.interconnections.iter().enumerate() {
        declare(&mut roles, s, Role::Interconnection(i), errs);
    }
    let coefficients = coefficient_families(decls, &mut roles, errs);
    Names { roles, coefficients }
}

/// Gives `id` its role, unless the name is built in or taken.
fn declare(roles: &mut BTreeMap<String, Role>, id: &Ident, role: Role, errs: &mut Errors) {
    let key = id.to_string();
    if CONSTANTS.contains(&key.as_str()) || FUNCTIONS.contains(&key.as_str()) {
        errs.push(id.span(), format!("`{key}` is a built-in name; choose another"));
        return;
    }
    if let Some(prev) = roles.get(&key) {
        let what = match (prev, role) {
            (Role::Z(_) | Role::Chain(_), Role::Z(_) | Role::Chain(_)) => {
                format!("duplicate state `{key}`")
            }
            _ => format!("`{key}` is already declared as {}", prev.noun()),
        };
        errs.push(id.span(), what);
        return;
    }
    roles.insert(key, role);
}

/// The coefficient families of the bounds, each a name of its own.
fn coefficient_families(
    decls: &Declarations,
    roles: &mut BTreeMap<String, Role>,
    errs: &mut Errors,
) -> Vec<Ident> {
    let mut coefficients: Vec<Ident> = Vec::new();
    for t in decls.bounds.iter().flat_map(|b| &b.terms) {
        if coefficients.contains(&t.coefficient) {
            continue;
        }
        match roles.get(&t.coefficient.to_string()) {
            Some(prev) => errs.push(
                t.coefficient.span(),
                format!(
                    "`{}` is already declared as {}; a bound coefficient needs its own name",
                    t.coefficient,
                    prev.noun()
                ),
            ),
            None => {
                roles.insert(t.coefficient.to_string(), Role::Coefficient(coefficients.len()));
                coefficients.push(t.coefficient.clone());
            }
        }
    }
    coefficients
}
