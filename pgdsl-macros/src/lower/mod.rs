//! Stage 3: the checked declaration → the symbolic IR.
//!
//! Expressions are lowered into the arena, then every equation is split into
//! the parts the recursion needs — `z' = A z + B[ξ₁ + Δ₀ + k₀ d]`,
//! `ξ_m' = f_m + b_m ξ_{m+1} + Δ_m + h_m d` (docs/theory.md §1) — by
//! differentiation, which proves the form instead of pattern-matching it:
//! an expression is linear in `v` when `∂/∂v` is free of the states and `f(0) = 0`.

mod origin;
mod spans;
mod split;

use std::collections::HashMap;

use syn::Ident;

use crate::ast::{BinOp, Expr, Operand};
use crate::check::Model;
use crate::errors::Errors;
use crate::sym::{Arena, Func, Id, Rational, Sym};
use split::Splitter;

/// Symbols of the model's own names.
pub struct Syms {
    pub params: Vec<Sym>,
    /// `z₁…z_κ, ξ₁…ξ_r`.
    pub states: Vec<Sym>,
    pub input: Sym,
    pub disturbance: Option<Sym>,
    pub interconnections: Vec<Sym>,
}

/// The model as symbolic expressions, split into the parts of docs/theory.md §1.
pub struct Ir {
    pub arena: Arena,
    pub syms: Syms,
    pub kappa: usize,
    pub r: usize,
    /// Right-hand sides, state order.
    pub rhs: Vec<Id>,
    /// Known part `F_k` of each right-hand side (Δ = 0, d = 0).
    pub drift: Vec<Id>,
    /// Disturbance coefficients `∂rhs_k/∂d`.
    pub dist: Vec<Id>,
    /// Interconnection coefficients `∂rhs_k/∂Δ_s`, `[k][s]`.
    pub coupling: Vec<Vec<Id>>,
    /// `A` (κ×κ) and `B` (κ) of the z-block.
    pub a: Vec<Vec<Id>>,
    pub b: Vec<Id>,
    /// `k₀` with `∂z'/∂d = B k₀`.
    pub k0: Id,
    /// For each interconnection: `g_s` with `∂z'/∂Δ_s = B g_s` (0 if it enters the chain).
    pub z_coupling: Vec<Id>,
    /// Level of each interconnection: 0 for the z-block, `m` for `ξ_m'`.
    pub level: Vec<usize>,
    /// `f_m` and `b_m`, m = 1..r.
    pub f: Vec<Id>,
    pub gain: Vec<Id>,
    /// Output row `C` (κ).
    pub output: Vec<Id>,
}

pub fn lower(model: &Model) -> syn::Result<Ir> {
    let mut arena = Arena::new();
    let kappa = model.kappa();
    let r = model.r();
    let mut by_name: HashMap<String, Sym> = HashMap::new();
    let mut mk = |arena: &mut Arena, id: &Ident| {
        let s = arena.symbol(&id.to_string());
        by_name.insert(id.to_string(), s);
        s
    };
    let params: Vec<Sym> = model.params.iter().map(|p| mk(&mut arena, &p.name)).collect();
    let states: Vec<Sym> = model
        .z
        .iter()
        .chain(&model.chain)
        .map(|s| mk(&mut arena, s))
        .collect();
    let input = mk(&mut arena, &model.input);
    let disturbance = model.disturbance.as_ref().map(|d| mk(&mut arena, d));
    let interconnections: Vec<Sym> = model.interconnections.iter().map(|s| mk(&mut arena, s)).collect();
    let syms = Syms {
        params,
        states,
        input,
        disturbance,
        interconnections,
    };

    let mut errs = Errors::new();
    let mut rhs = Vec::new();
    for eq in &model.equations {
        match lower_expr(&mut arena, &by_name, &eq.rhs) {
            Ok(id) => rhs.push(id),
            Err(e) => {
                errs.push_err(e);
                rhs.push(arena.zero());
            }
        }
        if arena.overflowed() {
            // Sticky: every later expression would report it again.
            return Err(errs.finish().unwrap_err());
        }
    }
    let output_expr = lower_expr(&mut arena, &by_name, &model.output.expr);
    if let Err(e) = &output_expr {
        errs.push_err(e.clone());
    }
    errs.finish()?;
    let output_expr = output_expr.expect("checked above");

    let mut sp = Splitter {
        arena,
        model,
        syms: &syms,
        errs: Errors::new(),
    };
    let parts = sp.split(rhs, output_expr);
    sp.errs.finish()?;
    // After the form: an input under a root is first of all not linear.
    let mut errs = Errors::new();
    origin::check(model, &mut errs);
    errs.finish()?;
    Ok(Ir {
        arena: sp.arena,
        syms,
        kappa,
        r,
        rhs: parts.rhs,
        drift: parts.drift,
        dist: parts.dist,
        coupling: parts.coupling,
        a: parts.a,
        b: parts.b,
        k0: parts.k0,
        z_coupling: parts.z_coupling,
        level: parts.level,
        f: parts.f,
        gain: parts.gain,
        output: parts.output,
    })
}

fn lower_expr(arena: &mut Arena, names: &HashMap<String, Sym>, e: &Expr) -> syn::Result<Id> {
    let id = lower_node(arena, names, e)?;
    // Constant folding that overflows yields 0: stop at the innermost culprit
    // before it turns into a spurious zero gain or division by zero.
    if arena.overflowed() {
        return Err(syn::Error::new(
            e.span(),
            "this constant is too large or too small to be kept exact (128-bit rationals)",
        ));
    }
    Ok(id)
}

/// Chains of more operands than this are lowered by one call of the
/// n-ary constructor; shorter ones one operator at a time.
const FOLDED_OPERANDS: usize = 64;

/// A sum or product, its operands lowered by `operand`. A short chain is
/// folded from the left as it is lowered, `((a ∘ b) ∘ c) ∘ …`, exactly as
/// the binary tree the grammar describes: the canonical result is the same
/// either way, but the intermediate nodes fix the arena's ids and with them
/// the order of the emitted code, which the snapshots pin. A long chain (a
/// flat sum of 5,000 terms) is one call, linear in its length where the
/// fold would be quadratic in time and space.
fn chain<'e>(
    arena: &mut Arena,
    operands: impl ExactSizeIterator<Item = &'e Operand>,
    first: Id,
    mut operand: impl FnMut(&mut Arena, &'e Operand) -> syn::Result<Id>,
    nary: fn(&mut Arena, Vec<Id>) -> Id,
) -> syn::Result<Id> {
    if operands.len() < FOLDED_OPERANDS {
        let mut acc = first;
        for o in operands {
            let x = operand(arena, o)?;
            acc = nary(arena, vec![acc, x]);
        }
        return Ok(acc);
    }
    let mut all = vec![first];
    for o in operands {
        all.push(operand(arena, o)?);
    }
    Ok(nary(arena, all))
}

fn lower_node(arena: &mut Arena, names: &HashMap<String, Sym>, e: &Expr) -> syn::Result<Id> {
    Ok(match e {
        Expr::Num(_, r) => arena.num(*r),
        Expr::Ident(i) => match names.get(&i.to_string()) {
            Some(&s) => arena.var(s),
            None if i == "pi" => arena.pi(),
            None => return Err(syn::Error::new(i.span(), format!("undeclared symbol `{i}`"))),
        },
        Expr::Neg(_, a) => {
            let a = lower_expr(arena, names, a)?;
            arena.neg(a)
        }
        Expr::Sum(first, rest) => {
            let first = lower_expr(arena, names, first)?;
            let term = |arena: &mut Arena, o: &Operand| {
                let t = lower_expr(arena, names, &o.expr)?;
                Ok(if o.op == BinOp::Sub { arena.neg(t) } else { t })
            };
            chain(arena, rest.iter(), first, term, Arena::add)?
        }
        Expr::Product(first, rest) => {
            let first = lower_expr(arena, names, first)?;
            let factor = |arena: &mut Arena, o: &Operand| {
                let f = lower_expr(arena, names, &o.expr)?;
                if o.op == BinOp::Mul {
                    return Ok(f);
                }
                if arena.is_zero(f) {
                    return Err(syn::Error::new(o.span, "division by zero"));
                }
                Ok(arena.pow(f, Rational::MINUS_ONE))
            };
            chain(arena, rest.iter(), first, factor, Arena::mul)?
        }
        Expr::Pow(span, base, exp) => {
            let b = lower_expr(arena, names, base)?;
            let x = lower_expr(arena, names, exp)?;
            let Some(e) = arena.as_num(x) else {
                return Err(syn::Error::new(
                    exp.span(),
                    "the exponent must be a number known at compile time, e.g. `x^2` or `x^(1/2)`",
                ));
            };
            if arena.is_zero(b) && e.is_negative() {
                return Err(syn::Error::new(*span, "zero to a negative power"));
            }
            arena.pow(b, e)
        }
        Expr::Abs(_, a) => {
            let a = lower_expr(arena, names, a)?;
            arena.func(Func::Abs, a)
        }
        Expr::Call(f, args) => {
            let name = f.to_string();
            let func = match name.as_str() {
                "sin" => Some(Func::Sin),
                "cos" => Some(Func::Cos),
                "exp" => Some(Func::Exp),
                "ln" => Some(Func::Ln),
                "abs" => Some(Func::Abs),
                "sqrt" => None,
                _ => {
                    return Err(syn::Error::new(
                        f.span(),
                        format!("unknown function `{name}` (expected one of sin, cos, sqrt, exp, ln, abs)"),
                    ));
                }
            };
            if args.len() != 1 {
                return Err(syn::Error::new(
                    f.span(),
                    format!("`{name}` takes one argument, found {}", args.len()),
                ));
            }
            let a = lower_expr(arena, names, &args[0])?;
            match func {
                Some(func) => arena.func(func, a),
                None => arena.sqrt(a),
            }
        }
    })
}
