//! Spans for the algebraic errors of `split`: the part of the user's
//! expression that breaks the form, found on the syntax tree.

use proc_macro2::Span;

use crate::ast::{BinOp, Expr};
use crate::check::{Model, Role};

/// Parameters, numbers and `pi` only.
fn is_constant(e: &Expr, model: &Model) -> bool {
    e.idents()
        .iter()
        .all(|i| *i == "pi" || matches!(model.roles.get(&i.to_string()), Some(Role::Param(_))))
}

/// For a spanned error only: the first occurrence of `name` in `e` where `e`
/// is not linear in it — `omega` in `k * omega * p_m`, not in `-omega / t`.
pub(super) fn nonlinear_use(e: &Expr, name: &str, model: &Model) -> Option<Span> {
    match e {
        Expr::Num(..) | Expr::Ident(_) => None,
        Expr::Binary(_, BinOp::Add | BinOp::Sub, a, b) => {
            nonlinear_use(a, name, model).or_else(|| nonlinear_use(b, name, model))
        }
        Expr::Neg(_, a) => nonlinear_use(a, name, model),
        Expr::Binary(_, BinOp::Mul, a, b) if is_constant(a, model) => nonlinear_use(b, name, model),
        Expr::Binary(_, BinOp::Mul | BinOp::Div, a, b) if is_constant(b, model) => {
            nonlinear_use(a, name, model)
        }
        nonlinear => nonlinear.find(name),
    }
}

/// For a spanned error only: the first part of `e` made of parameters and
/// numbers alone that is added to the rest — the likely offset, `omega_s` in
/// `omega - omega_s` or `p_m0` in `k * (p_m - p_m0)`.
pub(super) fn constant_term<'e>(e: &'e Expr, model: &Model) -> Option<&'e Expr> {
    let constant = |e: &Expr| is_constant(e, model);
    if constant(e) {
        return Some(e);
    }
    match e {
        Expr::Binary(_, BinOp::Add | BinOp::Sub, a, b) => {
            constant_term(a, model).or_else(|| constant_term(b, model))
        }
        Expr::Neg(_, a) => constant_term(a, model),
        Expr::Binary(_, BinOp::Mul, a, b) if constant(a) => constant_term(b, model),
        Expr::Binary(_, BinOp::Mul | BinOp::Div, a, b) if constant(b) => constant_term(a, model),
        _ => None,
    }
}
