//! Each kind of declaration at most once, the required ones present, and
//! the system's `#[paper(…)]` attribute.

use proc_macro2::Span;
use syn::{Attribute, Ident};

use super::{Budget, Cite, MAX_KAPPA};
use crate::ast::*;
use crate::errors::Errors;

/// The declarations of one system, sorted by kind (not yet resolved).
pub(super) struct Declarations {
    pub params: Vec<Param>,
    pub z: Vec<Ident>,
    pub chain: Vec<Ident>,
    pub input: Ident,
    pub disturbance: Option<Ident>,
    pub interconnections: Vec<Ident>,
    pub equations: Vec<Equation>,
    pub bounds: Vec<Bound>,
    pub output: Output,
    pub weighting: Option<(Span, WeightingKind)>,
    pub budget: Budget,
}

/// Sorts the items by kind; `None` when the input or the output is missing
/// (every later check needs both).
pub(super) fn collect(name: &Ident, items: Vec<Item>, errs: &mut Errors) -> Option<Declarations> {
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
    let mut budget: Option<(Span, usize)> = None;
    for item in items {
        match item {
            Item::Params(s, ps) => once(&mut params, ps, s, "params", errs),
            Item::Z(s, v) => once(&mut z, (s, v), s, "z", errs),
            Item::Chain(s, v) => once(&mut chain, (s, v), s, "chain", errs),
            Item::Input(s, i) => once(&mut input, i, s, "input", errs),
            Item::Disturbance(s, i) => once(&mut disturbance, i, s, "disturbance", errs),
            Item::Interconnection(s, v) => once(&mut interconnections, v, s, "interconnection", errs),
            Item::Equation(e) => equations.push(e),
            Item::Bound(b) => bounds.push(b),
            Item::Output(o) => {
                let s = o.span;
                once(&mut output, o, s, "output", errs)
            }
            Item::Weighting(s, k) => once(&mut weighting, (s, k), s, "weighting", errs),
            Item::Budget(s, n) => once(&mut budget, (s, n), s, "budget", errs),
        }
    }
    let z = z_block(name, z, errs);
    let chain = chain_states(name, chain, errs);
    let Some(input) = input else {
        errs.push(
            name.span(),
            "missing `input u;` declaration (the control that drives the last chain state)",
        );
        return None;
    };
    let Some(output) = output else {
        errs.push(
            name.span(),
            "missing `output y = …;` declaration (a linear function of the z states)",
        );
        return None;
    };
    Some(Declarations {
        params: params.unwrap_or_default(),
        z,
        chain,
        input,
        disturbance,
        interconnections: interconnections.unwrap_or_default(),
        equations,
        bounds,
        output,
        weighting,
        budget: Budget::new(name, budget),
    })
}

/// A declaration kind that may appear once.
fn once<T>(slot: &mut Option<T>, value: T, span: Span, what: &str, errs: &mut Errors) {
    if slot.is_some() {
        errs.push(span, format!("duplicate `{what}` declaration"));
    } else {
        *slot = Some(value);
    }
}

/// The z-block: present, nonempty, at most [`MAX_KAPPA`] states.
fn z_block(name: &Ident, z: Option<(Span, Vec<Ident>)>, errs: &mut Errors) -> Vec<Ident> {
    let Some((span, z)) = z else {
        errs.push(
            name.span(),
            "missing z-block: declare its states, e.g. `z = [delta, omega];`",
        );
        return Vec::new();
    };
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

/// The chain: present and nonempty.
fn chain_states(name: &Ident, chain: Option<(Span, Vec<Ident>)>, errs: &mut Errors) -> Vec<Ident> {
    let Some((span, chain)) = chain else {
        errs.push(
            name.span(),
            "missing chain: declare its states, e.g. `chain = [xi1, xi2];`",
        );
        return Vec::new();
    };
    if chain.is_empty() {
        errs.push(
            span,
            "empty chain: declare at least one chain state, e.g. `chain = [xi1];`",
        );
    }
    chain
}

/// `#[paper(excitation)]` or `#[paper(steam_valve)]`: the system is one of
/// the paper's loops, so its documentation cites the paper's equations.
/// Removed from the attributes passed on to the generated struct.
pub fn paper_attribute(attrs: Vec<Attribute>, errs: &mut Errors) -> (Vec<Attribute>, Cite) {
    let mut cite = Cite::Theory;
    let mut kept = Vec::new();
    for attr in attrs {
        if !attr.path().is_ident("paper") {
            kept.push(attr);
            continue;
        }
        match attr.parse_args::<Ident>() {
            Ok(k) if k == "excitation" => cite = Cite::Excitation,
            Ok(k) if k == "steam_valve" => cite = Cite::SteamValve,
            Ok(k) => errs.push(
                k.span(),
                format!("unknown paper model `{k}`: expected `excitation` or `steam_valve`"),
            ),
            Err(_) => errs.push_err(syn::Error::new_spanned(
                &attr,
                "expected `#[paper(excitation)]` or `#[paper(steam_valve)]`",
            )),
        }
    }
    (kept, cite)
}
