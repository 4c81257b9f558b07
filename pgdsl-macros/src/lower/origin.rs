//! Smoothness at the equilibrium. The class of docs/theory.md §1 needs
//! every drift to vanish at the origin of the states, `f_m(0) = 0`, and to be
//! smooth there: the recursion differentiates it r times and the controller
//! evaluates it at the equilibrium. Refused, with a span on the operator:
//! - a division by an expression that vanishes at the origin (`omega / delta`),
//! - a negative power of one (`omega^(-1)`),
//! - a fractional power of one (`p_e^(1/3)`, `p_e^2.5`, `sqrt(omega)`),
//! - a logarithm of one (`ln(omega)`),
//! - a chain drift with a constant term (`f_m(0) ≠ 0`; the z-block's is
//!   refused by `split`).
//!
//! "Vanishes at the origin" is decided symbolically: states, input,
//! disturbance and interconnections set to 0, parameters kept as symbols,
//! the result simplified to the number 0. A model whose state never reaches
//! the singular point (an absolute speed, a power offset by a positive
//! set-point) says why on the equation, `#[origin_safe("…")]`, and the
//! check is skipped for it. The checks run on a scratch arena, so the
//! arena of the expansion (and with it the order of the emitted code) is
//! untouched.

use std::collections::HashMap;

use proc_macro2::Span;

use super::lower_expr;
use super::spans::constant_term;
use crate::ast::{BinOp, Equation, Expr};
use crate::check::{Model, Role};
use crate::errors::Errors;
use crate::sym::{Arena, Id, Sym};

/// The attribute that opts an equation out of the checks, with its reason.
pub const ORIGIN_SAFE: &str = "origin_safe";

/// What is undefined or not smooth at the origin.
#[derive(Clone, Copy)]
enum Singular {
    Division,
    NegativePower,
    FractionalPower,
    Logarithm,
}

impl Singular {
    fn what(self) -> &'static str {
        match self {
            Singular::Division => "division by an expression that is zero at the equilibrium",
            Singular::NegativePower => "negative power of an expression that is zero at the equilibrium",
            Singular::FractionalPower => {
                "fractional power of an expression that is zero at the equilibrium (not smooth there)"
            }
            Singular::Logarithm => "logarithm of an expression that is zero at the equilibrium",
        }
    }
}

/// The scratch arena, every non-parameter name mapped to the number 0.
struct AtOrigin {
    arena: Arena,
    names: HashMap<String, Sym>,
    zeros: HashMap<Sym, Id>,
}

impl AtOrigin {
    fn new(model: &Model) -> Self {
        let mut arena = Arena::new();
        let mut names = HashMap::new();
        let mut zeros = HashMap::new();
        let zero = arena.zero();
        for (name, role) in &model.roles {
            let s = arena.symbol(name);
            names.insert(name.clone(), s);
            if !matches!(role, Role::Param(_) | Role::Coefficient(_)) {
                zeros.insert(s, zero);
            }
        }
        AtOrigin { arena, names, zeros }
    }

    /// `e` at the origin, or `None` where it does not lower (its own error
    /// comes from the main lowering).
    fn value(&mut self, e: &Expr) -> Option<Id> {
        let id = lower_expr(&mut self.arena, &self.names, e).ok()?;
        Some(self.arena.subst(id, &self.zeros))
    }

    fn vanishes(&mut self, e: &Expr) -> bool {
        self.value(e).is_some_and(|v| self.arena.is_zero(v))
    }

    /// The constant exponent of `x^e`.
    fn exponent(&mut self, e: &Expr) -> Option<crate::sym::Rational> {
        let id = lower_expr(&mut self.arena, &self.names, e).ok()?;
        self.arena.as_num(id)
    }
}

pub(super) fn check(model: &Model, errs: &mut Errors) {
    let mut origin = AtOrigin::new(model);
    for (k, eq) in model.equations.iter().enumerate() {
        if opted_out(eq, errs) {
            continue;
        }
        let mut found = Errors::new();
        singularities(&eq.rhs, &mut origin, &mut found);
        // A singular drift has no value at the origin to check.
        if found.is_empty() && k >= model.kappa() {
            check_drift_vanishes(model, eq, &mut origin, &mut found);
        }
        if let Err(e) = found.finish() {
            errs.push_err(e);
        }
    }
}

/// Whether the equation carries `#[origin_safe("why")]`. The reason is for
/// the reader of the model; an attribute without one is an error, and the
/// checks then run.
fn opted_out(eq: &Equation, errs: &mut Errors) -> bool {
    let Some(attr) = eq.attrs.iter().find(|a| a.path().is_ident(ORIGIN_SAFE)) else {
        return false;
    };
    match attr.parse_args::<syn::LitStr>() {
        Ok(reason) if !reason.value().trim().is_empty() => true,
        _ => {
            errs.push_err(syn::Error::new_spanned(
                attr,
                "say why the equation is safe at the equilibrium: `#[origin_safe(\"omega is the absolute speed, never 0\")]`",
            ));
            false
        }
    }
}

/// Every singular operation of `e`, walked along the syntax tree (its depth
/// is bounded by the parser).
fn singularities(e: &Expr, origin: &mut AtOrigin, errs: &mut Errors) {
    let mut report = |span: Span, kind: Singular| {
        errs.push(
            span,
            format!(
                "{}: the law would be undefined at the origin; if the state never reaches it, \
                 say why with `#[origin_safe(\"…\")]` on the equation",
                kind.what()
            ),
        )
    };
    match e {
        Expr::Num(..) | Expr::Ident(_) => {}
        Expr::Neg(_, a) | Expr::Abs(_, a) => singularities(a, origin, errs),
        Expr::Sum(first, rest) | Expr::Product(first, rest) => {
            if let Expr::Product(..) = e {
                for o in rest.iter().filter(|o| o.op == BinOp::Div) {
                    if origin.vanishes(&o.expr) {
                        report(o.span, Singular::Division);
                    }
                }
            }
            for operand in Expr::operands(first, rest) {
                singularities(operand, origin, errs);
            }
        }
        Expr::Pow(span, base, exp) => {
            if let Some(x) = origin.exponent(exp) {
                let kind = if x.is_negative() {
                    Some(Singular::NegativePower)
                } else if !x.is_integer() {
                    Some(Singular::FractionalPower)
                } else {
                    None
                };
                if let Some(kind) = kind
                    && origin.vanishes(base)
                {
                    report(*span, kind);
                }
            }
            singularities(base, origin, errs);
        }
        Expr::Call(f, args) => {
            let kind = match f.to_string().as_str() {
                "ln" => Some(Singular::Logarithm),
                "sqrt" => Some(Singular::FractionalPower),
                _ => None,
            };
            if let (Some(kind), [arg]) = (kind, args.as_slice())
                && origin.vanishes(arg)
            {
                report(f.span(), kind);
            }
            for a in args {
                singularities(a, origin, errs);
            }
        }
    }
}

/// `f_m(0) = 0`: the chain equation vanishes at the origin.
fn check_drift_vanishes(model: &Model, eq: &Equation, origin: &mut AtOrigin, errs: &mut Errors) {
    if origin.vanishes(&eq.rhs) || origin.value(&eq.rhs).is_none() {
        return;
    }
    let span = constant_term(&eq.rhs, model).map_or(eq.state.span(), Expr::span);
    errs.push(
        span,
        format!(
            "`d/dt {}` has a constant term: the chain must vanish at the origin (ξ_m' = f_m + b_m ξ_{{m+1}} + … with f_m(0) = 0)",
            eq.state
        ),
    );
}
