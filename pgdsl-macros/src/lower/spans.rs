//! Spans for the algebraic errors of `split`: the part of the user's
//! expression that breaks the form, found on the syntax tree.

use proc_macro2::Span;

use crate::ast::{BinOp, Expr, Operand};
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
        Expr::Sum(first, rest) => Expr::operands(first, rest).find_map(|t| nonlinear_use(t, name, model)),
        Expr::Neg(_, a) => nonlinear_use(a, name, model),
        Expr::Product(first, rest) => match scaled_factor(first, rest, model) {
            Some(f) => nonlinear_use(f, name, model),
            None => e.find(name),
        },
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
        Expr::Sum(first, rest) => Expr::operands(first, rest).find_map(|t| constant_term(t, model)),
        Expr::Neg(_, a) => constant_term(a, model),
        Expr::Product(first, rest) => scaled_factor(first, rest, model).and_then(|f| constant_term(f, model)),
        _ => None,
    }
}

/// The one factor of a product that is not constant, if every other factor
/// is and it is not a divisor: `omega` in `k * omega / t`, none in
/// `k / omega` or `omega * p_m`.
fn scaled_factor<'e>(first: &'e Expr, rest: &'e [Operand], model: &Model) -> Option<&'e Expr> {
    let factors = std::iter::once((BinOp::Mul, first)).chain(rest.iter().map(|o| (o.op, &o.expr)));
    let mut varying = factors.filter(|(_, f)| !is_constant(f, model));
    let (op, factor) = varying.next()?;
    (varying.next().is_none() && op == BinOp::Mul).then_some(factor)
}
