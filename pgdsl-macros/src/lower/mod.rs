//! Stage 3: the checked declaration → the symbolic IR.
//!
//! Expressions are lowered into the arena, then every equation is split into
//! the parts the recursion needs — `z' = A z + B[ξ₁ + Δ₀ + k₀ d]`,
//! `ξ_m' = f_m + b_m ξ_{m+1} + Δ_m + h_m d` (docs/theory.md §1) — by
//! differentiation, which proves the form instead of pattern-matching it:
//! an expression is linear in `v` when `∂/∂v` is free of the states and `f(0) = 0`.

use std::collections::{BTreeSet, HashMap};

use proc_macro2::Span;
use syn::Ident;

use crate::ast::{BinOp, Expr};
use crate::check::{Model, Role};
use crate::errors::Errors;
use crate::sym::{Arena, Func, Id, Sym};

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
    let ir = sp.split(rhs, output_expr);
    sp.errs.finish()?;
    let (arena, parts) = ir;
    Ok(Ir {
        arena,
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
        Expr::Binary(span, op, a, b) => {
            let a = lower_expr(arena, names, a)?;
            let b = lower_expr(arena, names, b)?;
            match op {
                BinOp::Add => arena.add2(a, b),
                BinOp::Sub => arena.sub(a, b),
                BinOp::Mul => arena.mul2(a, b),
                BinOp::Div => {
                    if arena.is_zero(b) {
                        return Err(syn::Error::new(*span, "division by zero"));
                    }
                    arena.div(a, b)
                }
            }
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

struct Parts {
    rhs: Vec<Id>,
    drift: Vec<Id>,
    dist: Vec<Id>,
    coupling: Vec<Vec<Id>>,
    a: Vec<Vec<Id>>,
    b: Vec<Id>,
    k0: Id,
    z_coupling: Vec<Id>,
    level: Vec<usize>,
    f: Vec<Id>,
    gain: Vec<Id>,
    output: Vec<Id>,
}

struct Splitter<'a> {
    arena: Arena,
    model: &'a Model,
    syms: &'a Syms,
    errs: Errors,
}

impl Splitter<'_> {
    fn params_only(&mut self, id: Id) -> bool {
        let allowed: BTreeSet<Sym> = self.syms.params.iter().copied().collect();
        self.arena.free_syms(id).into_iter().all(|s| allowed.contains(&s))
    }

    /// The first non-parameter symbol of `id`, by name.
    fn first_non_param(&mut self, id: Id) -> Option<String> {
        let allowed: BTreeSet<Sym> = self.syms.params.iter().copied().collect();
        self.arena
            .free_syms(id)
            .into_iter()
            .find(|s| !allowed.contains(s))
            .map(|s| self.arena.sym_name(s).to_owned())
    }

    fn zero_map(&mut self, syms: &[Sym]) -> HashMap<Sym, Id> {
        let z = self.arena.zero();
        syms.iter().map(|&s| (s, z)).collect()
    }

    fn span_of(&self, k: usize, name: &str) -> Span {
        let eq = &self.model.equations[k];
        eq.rhs.find(name).unwrap_or(eq.state.span())
    }

    fn split(&mut self, rhs: Vec<Id>, output: Id) -> (Arena, Parts) {
        let kappa = self.model.kappa();
        let r = self.model.r();
        let n = kappa + r;
        let syms = self.syms;
        let mut exogenous: Vec<Sym> = syms.interconnections.clone();
        exogenous.extend(syms.disturbance);
        let exo_zero = self.zero_map(&exogenous);

        let drift: Vec<Id> = rhs.iter().map(|&e| self.arena.subst(e, &exo_zero)).collect();
        let dist: Vec<Id> = rhs
            .iter()
            .map(|&e| match syms.disturbance {
                Some(d) => self.arena.diff(e, d),
                None => self.arena.zero(),
            })
            .collect();
        let coupling: Vec<Vec<Id>> = rhs
            .iter()
            .map(|&e| {
                syms.interconnections
                    .iter()
                    .map(|&s| self.arena.diff(e, s))
                    .collect()
            })
            .collect();
        let dname = self.model.disturbance.as_ref().map(|d| d.to_string());

        // Exogenous inputs enter affinely, with coefficients free of them and of ξ_{m+1}/u.
        // One error per symbol: a non-affine one is not checked again against B below.
        let mut non_additive: BTreeSet<String> = BTreeSet::new();
        for k in 0..n {
            let next = if k < kappa {
                None
            } else if k + 1 < n {
                Some(syms.states[k + 1])
            } else {
                Some(syms.input)
            };
            let mut forbidden = exogenous.clone();
            forbidden.extend(next);
            let eq_state = self.model.equations[k].state.to_string();
            let check = |sp: &mut Self, coef: Id, what: &str, non_additive: &mut BTreeSet<String>| {
                for &f in &forbidden {
                    if sp.arena.depends_on(coef, f) {
                        let span = sp.span_of(k, what);
                        let other = sp.arena.sym_name(f).to_owned();
                        sp.errs.push(
                            span,
                            format!("`{what}` must enter `d/dt {eq_state}` additively, with a coefficient that does not depend on `{other}`"),
                        );
                        non_additive.insert(what.to_owned());
                        return;
                    }
                }
            };
            if let Some(dn) = &dname {
                check(self, dist[k], dn, &mut non_additive);
            }
            for (s, c) in coupling[k].clone().iter().enumerate() {
                let name = self.model.interconnections[s].to_string();
                check(self, *c, &name, &mut non_additive);
            }
        }

        // The z-block: z' = A z + B ξ₁ (+ B k₀ d + B g_s Δ_s).
        let mut a = vec![vec![self.arena.zero(); kappa]; kappa];
        let mut b = vec![self.arena.zero(); kappa];
        let linear_in: Vec<Sym> = syms.states[..=kappa].to_vec();
        for i in 0..kappa {
            let f = drift[i];
            let eq_state = self.model.equations[i].state.to_string();
            for (j, &v) in linear_in.iter().enumerate() {
                let c = self.arena.diff(f, v);
                if !self.params_only(c) {
                    let vname = self.arena.sym_name(v).to_owned();
                    let rhs = &self.model.equations[i].rhs;
                    let span = nonlinear_use(rhs, &vname, self.model).unwrap_or(self.span_of(i, &vname));
                    let culprit = self.first_non_param(c).unwrap_or_default();
                    self.errs.push(
                        span,
                        format!("`d/dt {eq_state}` must be linear in the z states and `{}` (z' = A z + B ξ₁ + …): the coefficient of `{vname}` depends on `{culprit}`", self.model.chain[0]),
                    );
                    // One error per equation: in `omega * p_m` both coefficients fail.
                    break;
                } else if j < kappa {
                    a[i][j] = c;
                } else {
                    b[i] = c;
                }
            }
            let at_zero = self.zero_map(&linear_in);
            let f0 = self.arena.subst(f, &at_zero);
            if !self.arena.is_zero(f0) && self.errs.is_empty() {
                let eq = &self.model.equations[i];
                let span = constant_term(&eq.rhs, self.model).map_or(eq.state.span(), Expr::span);
                self.errs.push(
                    span,
                    format!("`d/dt {eq_state}` has a constant term: the z-block must vanish at the origin (z' = A z + B ξ₁ + …)"),
                );
            }
        }
        if self.errs.is_empty() && b.iter().all(|&x| self.arena.is_zero(x)) {
            let s = &self.model.chain[0];
            self.errs.push(
                s.span(),
                format!("the first chain state `{s}` must drive the z-block (z' = A z + B ξ₁ + …): no z equation contains it"),
            );
        }

        // k₀ and g_s: the z-level disturbance and interconnections must be matched (∥ B).
        let pivot = b.iter().position(|&x| !self.arena.is_zero(x));
        let matched = |sp: &mut Self, column: Vec<Id>, what: &str| -> Id {
            let Some(p) = pivot else {
                return sp.arena.zero();
            };
            if column.iter().all(|&c| sp.arena.is_zero(c)) {
                return sp.arena.zero();
            }
            let g = sp.arena.div(column[p], b[p]);
            for i in 0..kappa {
                let gb = sp.arena.mul2(g, b[i]);
                let diff = sp.arena.sub(column[i], gb);
                if !sp.arena.is_zero(diff) || !sp.params_only(column[i]) {
                    let span = sp.span_of(i, what);
                    sp.errs.push(
                        span,
                        format!("`{what}` must enter the z-block through B, with a parameter gain (z' = A z + B [ξ₁ + Δ₀ + k₀ d]), as `{}` does", sp.model.chain[0]),
                    );
                    break;
                }
            }
            g
        };
        let k0 = match &dname {
            Some(dn) if !non_additive.contains(dn) => matched(self, dist[..kappa].to_vec(), dn),
            _ => self.arena.zero(),
        };
        let mut z_coupling = Vec::new();
        let mut level = Vec::new();
        for s in 0..syms.interconnections.len() {
            let column: Vec<Id> = coupling[..kappa].iter().map(|row| row[s]).collect();
            let name = self.model.interconnections[s].to_string();
            if non_additive.contains(&name) {
                z_coupling.push(self.arena.zero());
            } else {
                z_coupling.push(matched(self, column.clone(), &name));
            }
            let lvl = (0..n).find(|&k| !self.arena.is_zero(coupling[k][s]));
            level.push(match lvl {
                Some(k) if k >= kappa => k - kappa + 1,
                _ => 0,
            });
            if lvl.is_none() {
                let span = self.model.interconnections[s].span();
                self.errs.push(
                    span,
                    format!("interconnection `{name}` cancels out of every equation"),
                );
            }
        }

        // The chain: ξ_m' = f_m + b_m ξ_{m+1} + …
        let mut f = Vec::new();
        let mut gain = Vec::new();
        for m in 0..r {
            let k = kappa + m;
            let (next_sym, next_name) = if m + 1 < r {
                (syms.states[k + 1], self.model.chain[m + 1].to_string())
            } else {
                (syms.input, self.model.input.to_string())
            };
            let eq = &self.model.equations[k];
            let own = eq.state.to_string();
            let bm = self.arena.diff(drift[k], next_sym);
            let occurs = eq.rhs.find(&next_name);
            if self.arena.is_zero(bm) {
                match occurs {
                    None => self.errs.push(
                        eq.state.span(),
                        format!("`d/dt {own}` must contain `{next_name}` (ξ_m' = f_m + b_m ξ_{{m+1}} + …): the chain has a gap"),
                    ),
                    Some(span) => self.errs.push(
                        span,
                        format!("the gain of `{next_name}` in `d/dt {own}` is zero: the chain has a gap"),
                    ),
                }
            } else if !self.params_only(bm) {
                let culprit = self.first_non_param(bm).unwrap_or_default();
                self.errs.push(
                    nonlinear_use(&eq.rhs, &next_name, self.model)
                        .or(occurs)
                        .unwrap_or(eq.state.span()),
                    format!("`{next_name}` must enter `d/dt {own}` linearly, as b·{next_name} with b a parameter expression: here b depends on `{culprit}`"),
                );
            }
            let zero = self.arena.zero();
            let map: HashMap<Sym, Id> = [(next_sym, zero)].into_iter().collect();
            f.push(self.arena.subst(drift[k], &map));
            gain.push(bm);
        }

        // The output: y = C z.
        let mut c = Vec::new();
        let out_span = self.model.output.expr.span();
        for i in 0..kappa {
            let ci = self.arena.diff(output, syms.states[i]);
            if !self.params_only(ci) {
                let name = self.model.z[i].to_string();
                let expr = &self.model.output.expr;
                let span = nonlinear_use(expr, &name, self.model)
                    .or(expr.find(&name))
                    .unwrap_or(out_span);
                self.errs
                    .push(span, "the output must be linear in the z states (y = C z)");
                break;
            }
            c.push(ci);
        }
        if self.errs.is_empty() && c.iter().all(|&ci| self.arena.is_zero(ci)) {
            self.errs.push(
                out_span,
                "the output must depend on the z states (y = C z with C ≠ 0)",
            );
        }
        let zero_z = self.zero_map(&syms.states[..kappa]);
        let y0 = self.arena.subst(output, &zero_z);
        if !self.arena.is_zero(y0) {
            let span = constant_term(&self.model.output.expr, self.model).map_or(out_span, Expr::span);
            self.errs
                .push(span, "the output must vanish at the origin (y = C z)");
        }

        let arena = std::mem::take(&mut self.arena);
        (
            arena,
            Parts {
                rhs,
                drift,
                dist,
                coupling,
                a,
                b,
                k0,
                z_coupling,
                level,
                f,
                gain,
                output: c,
            },
        )
    }
}

/// Parameters, numbers and `pi` only.
fn is_constant(e: &Expr, model: &Model) -> bool {
    e.idents()
        .iter()
        .all(|i| *i == "pi" || matches!(model.roles.get(&i.to_string()), Some(Role::Param(_))))
}

/// For a spanned error only: the first occurrence of `name` in `e` where `e`
/// is not linear in it — `omega` in `k * omega * p_m`, not in `-omega / t`.
fn nonlinear_use(e: &Expr, name: &str, model: &Model) -> Option<Span> {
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
fn constant_term<'e>(e: &'e Expr, model: &Model) -> Option<&'e Expr> {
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
