//! Stage 2: name resolution and structural checks on the syntax tree.
//!
//! Everything that can be said about the user's declaration without
//! algebra is said here, with a span on the offending token: duplicate or
//! undeclared names, missing or repeated equations, a chain state used
//! before its level, bounds on non-z states. The algebraic checks (linearity,
//! nonzero gains) follow in `lower`.

use std::collections::BTreeMap;

use proc_macro2::Span;
use syn::{Attribute, Ident, Visibility};

use crate::ast::*;
use crate::errors::Errors;

/// What a name in the declaration stands for.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Role {
    Param(usize),
    /// State `z_{i+1}` of the z-block.
    Z(usize),
    /// Chain state `ξ_{m+1}`.
    Chain(usize),
    Input,
    Disturbance,
    /// Interconnection term `Δ_s`.
    Interconnection(usize),
    /// A bound coefficient family, indexed by subsystem.
    Coefficient(usize),
}

impl Role {
    /// What the name is, with its article: "`v_f` is the input".
    fn noun(self) -> &'static str {
        match self {
            Role::Param(_) => "a parameter",
            Role::Z(_) => "a z state",
            Role::Chain(_) => "a chain state",
            Role::Input => "the input",
            Role::Disturbance => "the disturbance",
            Role::Interconnection(_) => "an interconnection",
            Role::Coefficient(_) => "a bound coefficient",
        }
    }
}

/// A checked declaration: every list in state order, every name resolved.
pub struct Model {
    pub attrs: Vec<Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    pub params: Vec<Param>,
    pub z: Vec<Ident>,
    pub chain: Vec<Ident>,
    pub input: Ident,
    pub disturbance: Option<Ident>,
    pub interconnections: Vec<Ident>,
    /// Bound coefficient families, in order of first appearance.
    pub coefficients: Vec<Ident>,
    /// One equation per state: z-block first, then the chain.
    pub equations: Vec<Equation>,
    /// One bound per interconnection, in declaration order.
    pub bounds: Vec<Bound>,
    pub output: Output,
    pub weighting: WeightingKind,
    pub roles: BTreeMap<String, Role>,
}

impl Model {
    pub fn kappa(&self) -> usize {
        self.z.len()
    }

    pub fn r(&self) -> usize {
        self.chain.len()
    }
}

/// Largest z-block the runtime Riccati solver supports.
pub const MAX_KAPPA: usize = 6;

/// The built-in names of expressions.
pub const CONSTANTS: &[&str] = &["pi"];
pub const FUNCTIONS: &[&str] = &["sin", "cos", "sqrt", "exp", "ln", "abs"];

pub fn check(sys: System) -> syn::Result<Model> {
    let mut errs = Errors::new();
    let System {
        attrs,
        vis,
        name,
        items,
    } = sys;

    let mut params: Option<Vec<Param>> = None;
    let mut z: Option<(Span, Vec<Ident>)> = None;
    let mut chain: Option<(Span, Vec<Ident>)> = None;
    let mut input: Option<Ident> = None;
    let mut disturbance: Option<Ident> = None;
    let mut interconnections: Option<Vec<Ident>> = None;
    let mut equations: Vec<Equation> = Vec::new();
    let mut bounds: Vec<Bound> = Vec::new();
    let mut output: Option<Output> = None;
    let mut weighting: Option<(Span, WeightingKind)> = None;

    fn once<T>(slot: &mut Option<T>, value: T, span: Span, what: &str, errs: &mut Errors) {
        if slot.is_some() {
            errs.push(span, format!("duplicate `{what}` declaration"));
        } else {
            *slot = Some(value);
        }
    }

    for item in items {
        match item {
            Item::Params(s, ps) => once(&mut params, ps, s, "params", &mut errs),
            Item::Z(s, v) => once(&mut z, (s, v), s, "z", &mut errs),
            Item::Chain(s, v) => once(&mut chain, (s, v), s, "chain", &mut errs),
            Item::Input(s, i) => once(&mut input, i, s, "input", &mut errs),
            Item::Disturbance(s, i) => once(&mut disturbance, i, s, "disturbance", &mut errs),
            Item::Interconnection(s, v) => once(&mut interconnections, v, s, "interconnection", &mut errs),
            Item::Equation(e) => equations.push(e),
            Item::Bound(b) => bounds.push(b),
            Item::Output(o) => {
                let s = o.span;
                once(&mut output, o, s, "output", &mut errs)
            }
            Item::Weighting(s, k) => once(&mut weighting, (s, k), s, "weighting", &mut errs),
        }
    }

    let name_span = name.span();
    let z = match z {
        Some((span, z)) => {
            if z.is_empty() {
                errs.push(span, "empty z-block: declare at least one state");
            }
            if z.len() > MAX_KAPPA {
                errs.push(
                    span,
                    format!(
                        "the z-block has {} states; at most {MAX_KAPPA} are supported",
                        z.len()
                    ),
                );
            }
            z
        }
        None => {
            errs.push(
                name_span,
                "missing z-block: declare its states, e.g. `z = [delta, omega];`",
            );
            Vec::new()
        }
    };
    let chain = match chain {
        Some((span, chain)) => {
            if chain.is_empty() {
                errs.push(
                    span,
                    "empty chain: declare at least one chain state, e.g. `chain = [xi1];`",
                );
            }
            chain
        }
        None => {
            errs.push(
                name_span,
                "missing chain: declare its states, e.g. `chain = [xi1, xi2];`",
            );
            Vec::new()
        }
    };
    let Some(input) = input else {
        errs.push(
            name_span,
            "missing `input u;` declaration (the control that drives the last chain state)",
        );
        return Err(errs.finish().unwrap_err());
    };
    let Some(output) = output else {
        errs.push(
            name_span,
            "missing `output y = …;` declaration (a linear function of the z states)",
        );
        return Err(errs.finish().unwrap_err());
    };
    let params = params.unwrap_or_default();
    let interconnections = interconnections.unwrap_or_default();

    // Names: unique across all roles.
    let mut roles: BTreeMap<String, Role> = BTreeMap::new();
    let mut declare = |id: &Ident, role: Role, errs: &mut Errors| {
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
    };
    for (i, p) in params.iter().enumerate() {
        declare(&p.name, Role::Param(i), &mut errs);
    }
    for (i, s) in z.iter().enumerate() {
        declare(s, Role::Z(i), &mut errs);
    }
    for (i, s) in chain.iter().enumerate() {
        declare(s, Role::Chain(i), &mut errs);
    }
    declare(&input, Role::Input, &mut errs);
    if let Some(d) = &disturbance {
        declare(d, Role::Disturbance, &mut errs);
    }
    for (i, s) in interconnections.iter().enumerate() {
        declare(s, Role::Interconnection(i), &mut errs);
    }
    // Coefficient families come from the bounds.
    let mut coefficients: Vec<Ident> = Vec::new();
    for b in &bounds {
        for t in &b.terms {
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
    }
    errs.finish()?;
    let mut errs = Errors::new();

    let kappa = z.len();
    let r = chain.len();
    let state_index = |id: &Ident| match roles.get(&id.to_string()) {
        Some(Role::Z(i)) => Some(*i),
        Some(Role::Chain(m)) => Some(kappa + m),
        _ => None,
    };

    // Equations: exactly one per state.
    let mut slots: Vec<Option<Equation>> = (0..kappa + r).map(|_| None).collect();
    let mut rejected = false;
    for eq in equations {
        match state_index(&eq.state) {
            None => {
                let what = match roles.get(&eq.state.to_string()) {
                    Some(role) => format!(
                        "`{}` is {}, not a state: only states have equations `d/dt x = …`",
                        eq.state,
                        role.noun()
                    ),
                    None => match nearest(&eq.state.to_string(), z.iter().chain(&chain)) {
                        Some(s) => format!("`{}` is not a declared state (did you mean `{s}`?)", eq.state),
                        None => format!("`{}` is not a declared state", eq.state),
                    },
                };
                errs.push(eq.state.span(), what);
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
    for (k, slot) in slots.iter().enumerate() {
        if slot.is_none() && !rejected {
            let s = if k < kappa { &z[k] } else { &chain[k - kappa] };
            errs.push(s.span(), format!("no equation `d/dt {s} = …` for state `{s}`"));
        }
    }
    // The checks below read the equations: stop here if one is missing.
    errs.finish()?;
    let mut errs = Errors::new();

    // Symbols in equations: declared, and lower-triangular.
    for (k, eq) in slots.iter().enumerate() {
        let Some(eq) = eq else { continue };
        for id in eq.rhs.idents() {
            let key = id.to_string();
            let Some(role) = roles.get(&key).copied() else {
                if !CONSTANTS.contains(&key.as_str()) {
                    errs.push(id.span(), undeclared(&key, &roles));
                }
                continue;
            };
            let allowed_chain = if k < kappa { 0 } else { k - kappa + 1 };
            match role {
                Role::Chain(m) if m > allowed_chain => {
                    let scope = if k < kappa {
                        format!("the z-block may use z and the first chain state `{}`", chain[0])
                    } else {
                        let own = &chain[k - kappa];
                        match chain.get(k - kappa + 1) {
                            Some(next) => format!(
                                "`d/dt {own}` may use z, the chain up to `{own}`, and `{next}` linearly"
                            ),
                            None => format!("`d/dt {own}` may use z, the chain and the input `{input}`"),
                        }
                    };
                    errs.push(
                        id.span(),
                        format!("`{key}` is a later state of the chain: {scope} (lower-triangular form)"),
                    );
                }
                Role::Input if k != kappa + r - 1 => {
                    errs.push(
                        id.span(),
                        format!(
                            "the input `{key}` may only drive the last chain state `{}`",
                            chain[r - 1]
                        ),
                    );
                }
                Role::Coefficient(_) => errs.push(
                    id.span(),
                    format!(
                        "`{key}` is a bound coefficient; it may only appear in a bound `|Δ| <= sum_j(…)`"
                    ),
                ),
                _ => {}
            }
        }
    }

    // A declared disturbance must enter somewhere (else declare none).
    if let Some(d) = &disturbance {
        let used = slots
            .iter()
            .flatten()
            .any(|e| e.rhs.find(&d.to_string()).is_some());
        if !used {
            errs.push(
                d.span(),
                format!("the disturbance `{d}` does not appear in any equation; remove the declaration if the model has none"),
            );
        }
    }

    // Interconnections: each in exactly one equation, each with one bound.
    for s in &interconnections {
        let uses: Vec<usize> = slots
            .iter()
            .enumerate()
            .filter(|(_, e)| e.as_ref().is_some_and(|e| e.rhs.find(&s.to_string()).is_some()))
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
            let second = if z_uses > 0 { uses[z_uses] } else { uses[1] };
            let eq = slots[second].as_ref().expect("a use is in an equation");
            let first = &slots[uses[0]].as_ref().expect("a use is in an equation").state;
            errs.push(
                eq.rhs.find(&s.to_string()).unwrap_or(s.span()),
                format!(
                    "interconnection `{s}` appears at more than one level (it already enters `d/dt {first}`); declare one interconnection per level"
                ),
            );
        }
    }
    let mut bound_slots: Vec<Option<Bound>> = interconnections.iter().map(|_| None).collect();
    let mut rejected = false;
    for b in bounds {
        match roles.get(&b.symbol.to_string()) {
            Some(Role::Interconnection(i)) => {
                let i = *i;
                if bound_slots[i].is_some() {
                    errs.push(b.symbol.span(), format!("second bound for `{}`", b.symbol));
                    continue;
                }
                for t in &b.terms {
                    match roles.get(&t.state.to_string()) {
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
                        None => errs.push(t.state.span(), undeclared(&t.state.to_string(), &roles)),
                    }
                }
                bound_slots[i] = Some(b);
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
                let sym = &b.symbol;
                let what = match nearest(&sym.to_string(), &interconnections) {
                    Some(s) => format!("`{sym}` is not a declared interconnection (did you mean `{s}`?)"),
                    None => {
                        format!("`{sym}` is not a declared interconnection (add `interconnection {sym};`)")
                    }
                };
                errs.push(sym.span(), what);
                rejected = true;
            }
        }
    }
    // As for equations: a rejected bound is most likely the missing one.
    for (s, b) in interconnections.iter().zip(&bound_slots) {
        if b.is_none() && !rejected {
            errs.push(
                s.span(),
                format!("no bound `|{s}| <= sum_j(…)` for interconnection `{s}`"),
            );
        }
    }

    // Output: z states and parameters only.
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
            None => errs.push(id.span(), undeclared(&key, &roles)),
        }
    }

    // Weighting: sin-type only if every bound term is sin-type.
    let first_linear = bound_slots
        .iter()
        .flatten()
        .flat_map(|b| &b.terms)
        .find(|t| t.kind == TermKind::Linear);
    let weighting = match (weighting, first_linear) {
        (Some((span, WeightingKind::Sin)), Some(t)) => {
            errs.push(
                t.state.span(),
                "a `sin` weighting needs sin-type bound terms only; this term is linear",
            );
            let _ = span;
            WeightingKind::Linear
        }
        (Some((_, k)), _) => k,
        (None, Some(_)) => WeightingKind::Linear,
        (None, None) if bound_slots.iter().flatten().next().is_some() => WeightingKind::Sin,
        // No interconnection at all: nothing to dominate, φ linear with φ' = l.
        (None, None) => WeightingKind::Linear,
    };

    errs.finish()?;
    Ok(Model {
        attrs,
        vis,
        name,
        params,
        z,
        chain,
        input,
        disturbance,
        interconnections,
        coefficients,
        equations: slots.into_iter().map(|e| e.expect("checked above")).collect(),
        bounds: bound_slots
            .into_iter()
            .map(|b| b.expect("checked above"))
            .collect(),
        output,
        weighting,
        roles,
    })
}

/// "undeclared symbol `gama`", with a suggestion when a declared name is close.
fn undeclared(name: &str, roles: &BTreeMap<String, Role>) -> String {
    match nearest(name, roles.keys()) {
        Some(k) => format!("undeclared symbol `{name}` (did you mean `{k}`?)"),
        None => format!("undeclared symbol `{name}`"),
    }
}

/// The candidate closest to `name`, if it is a plausible typo of it
/// (at most two edits, and fewer edits than the candidate has letters).
pub fn nearest<T: ToString>(name: &str, candidates: impl IntoIterator<Item = T>) -> Option<String> {
    candidates
        .into_iter()
        .map(|k| k.to_string())
        .map(|k| (edit_distance(name, &k), k))
        .filter(|(d, k)| *d <= 2 && *d < k.chars().count())
        .min()
        .map(|(_, k)| k)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}
