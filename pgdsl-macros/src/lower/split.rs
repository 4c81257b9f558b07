//! Splitting the lowered equations into the parts of docs/theory.md §1,
//! one part per method, each proving its form by differentiation:
//! the exogenous coefficients (`∂/∂d`, `∂/∂Δ_s`), the z-block `A`, `B`, the
//! matched `k₀` and `g_s`, the chain's `f_m`, `b_m`, and the output row `C`.

use std::collections::{BTreeSet, HashMap};

use proc_macro2::Span;

use super::Syms;
use super::spans::{constant_term, nonlinear_use};
use crate::ast::Expr;
use crate::check::Model;
use crate::errors::Errors;
use crate::sym::{Arena, Id, Sym};

pub(super) struct Parts {
    pub rhs: Vec<Id>,
    pub drift: Vec<Id>,
    pub dist: Vec<Id>,
    pub coupling: Vec<Vec<Id>>,
    pub a: Vec<Vec<Id>>,
    pub b: Vec<Id>,
    pub k0: Id,
    pub z_coupling: Vec<Id>,
    pub level: Vec<usize>,
    pub f: Vec<Id>,
    pub gain: Vec<Id>,
    pub output: Vec<Id>,
}

/// The exogenous split of each right-hand side: `rhs = drift + dist·d + Σ coupling_s Δ_s`.
struct Exogenous {
    drift: Vec<Id>,
    dist: Vec<Id>,
    coupling: Vec<Vec<Id>>,
}

pub(super) struct Splitter<'a> {
    pub arena: Arena,
    pub model: &'a Model,
    pub syms: &'a Syms,
    pub errs: Errors,
}

impl Splitter<'_> {
    pub fn split(&mut self, rhs: Vec<Id>, output: Id) -> Parts {
        let exo = self.exogenous(&rhs);
        let non_additive = self.check_additive(&exo);
        let (a, b) = self.z_block(&exo.drift);
        let k0 = match &self.model.disturbance {
            Some(d) if !non_additive.contains(&d.to_string()) => {
                let column = exo.dist[..self.model.kappa()].to_vec();
                self.matched(&b, column, &d.to_string())
            }
            _ => self.arena.zero(),
        };
        let (z_coupling, level) = self.interconnection_levels(&exo, &b, &non_additive);
        let (f, gain) = self.chain(&exo.drift);
        let output = self.output_row(output);
        Parts {
            rhs,
            drift: exo.drift,
            dist: exo.dist,
            coupling: exo.coupling,
            a,
            b,
            k0,
            z_coupling,
            level,
            f,
            gain,
            output,
        }
    }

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

    /// The disturbance and the interconnections, in declaration order.
    fn exogenous_syms(&self) -> Vec<Sym> {
        let mut exogenous: Vec<Sym> = self.syms.interconnections.clone();
        exogenous.extend(self.syms.disturbance);
        exogenous
    }

    /// `drift = rhs|_{d = 0, Δ = 0}`, `dist = ∂rhs/∂d`, `coupling_s = ∂rhs/∂Δ_s`.
    fn exogenous(&mut self, rhs: &[Id]) -> Exogenous {
        let exo_zero = self.zero_map(&self.exogenous_syms());
        let drift = rhs.iter().map(|&e| self.arena.subst(e, &exo_zero)).collect();
        let dist = rhs
            .iter()
            .map(|&e| match self.syms.disturbance {
                Some(d) => self.arena.diff(e, d),
                None => self.arena.zero(),
            })
            .collect();
        let coupling = rhs
            .iter()
            .map(|&e| {
                self.syms
                    .interconnections
                    .iter()
                    .map(|&s| self.arena.diff(e, s))
                    .collect()
            })
            .collect();
        Exogenous {
            drift,
            dist,
            coupling,
        }
    }

    /// Exogenous inputs enter affinely, with coefficients free of them and of
    /// ξ_{m+1}/u. One error per symbol: the names returned are not checked
    /// again against B.
    fn check_additive(&mut self, exo: &Exogenous) -> BTreeSet<String> {
        let mut non_additive: BTreeSet<String> = BTreeSet::new();
        let dname = self.model.disturbance.as_ref().map(|d| d.to_string());
        for k in 0..self.model.kappa() + self.model.r() {
            let mut forbidden = self.exogenous_syms();
            forbidden.extend(self.next_of(k));
            if let Some(dn) = &dname {
                self.check_coefficient(k, exo.dist[k], dn, &forbidden, &mut non_additive);
            }
            for (s, &c) in exo.coupling[k].iter().enumerate() {
                let name = self.model.interconnections[s].to_string();
                self.check_coefficient(k, c, &name, &forbidden, &mut non_additive);
            }
        }
        non_additive
    }

    /// The symbol that state `k`'s equation drives: none for the z-block,
    /// ξ_{m+1} or the input for the chain.
    fn next_of(&self, k: usize) -> Option<Sym> {
        let n = self.model.kappa() + self.model.r();
        if k < self.model.kappa() {
            None
        } else if k + 1 < n {
            Some(self.syms.states[k + 1])
        } else {
            Some(self.syms.input)
        }
    }

    /// The coefficient of `what` in equation `k` is free of `forbidden`.
    fn check_coefficient(
        &mut self,
        k: usize,
        coef: Id,
        what: &str,
        forbidden: &[Sym],
        non_additive: &mut BTreeSet<String>,
    ) {
        let Some(&f) = forbidden.iter().find(|&&f| self.arena.depends_on(coef, f)) else {
            return;
        };
        let span = self.span_of(k, what);
        let other = self.arena.sym_name(f).to_owned();
        let eq_state = &self.model.equations[k].state;
        self.errs.push(
            span,
            format!("`{what}` must enter `d/dt {eq_state}` additively, with a coefficient that does not depend on `{other}`"),
        );
        non_additive.insert(what.to_owned());
    }

    /// The z-block: `z' = A z + B ξ₁` (+ the exogenous terms), vanishing at
    /// the origin, with `B ≠ 0`.
    fn z_block(&mut self, drift: &[Id]) -> (Vec<Vec<Id>>, Vec<Id>) {
        let kappa = self.model.kappa();
        let mut a = vec![vec![self.arena.zero(); kappa]; kappa];
        let mut b = vec![self.arena.zero(); kappa];
        let linear_in: Vec<Sym> = self.syms.states[..=kappa].to_vec();
        for i in 0..kappa {
            for (j, &v) in linear_in.iter().enumerate() {
                let c = self.arena.diff(drift[i], v);
                if !self.params_only(c) {
                    self.nonlinear_z_error(i, v, c);
                    // One error per equation: in `omega * p_m` both coefficients fail.
                    break;
                } else if j < kappa {
                    a[i][j] = c;
                } else {
                    b[i] = c;
                }
            }
            let at_zero = self.zero_map(&linear_in);
            let f0 = self.arena.subst(drift[i], &at_zero);
            if !self.arena.is_zero(f0) && self.errs.is_empty() {
                let eq = &self.model.equations[i];
                let span = constant_term(&eq.rhs, self.model).map_or(eq.state.span(), Expr::span);
                self.errs.push(
                    span,
                    format!("`d/dt {}` has a constant term: the z-block must vanish at the origin (z' = A z + B ξ₁ + …)", eq.state),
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
        (a, b)
    }

    /// `d/dt z_i` is not linear in `v`: its coefficient `c` depends on a state.
    fn nonlinear_z_error(&mut self, i: usize, v: Sym, c: Id) {
        let vname = self.arena.sym_name(v).to_owned();
        let eq = &self.model.equations[i];
        let span = nonlinear_use(&eq.rhs, &vname, self.model).unwrap_or(self.span_of(i, &vname));
        let culprit = self.first_non_param(c).unwrap_or_default();
        let eq = &self.model.equations[i];
        self.errs.push(
            span,
            format!("`d/dt {}` must be linear in the z states and `{}` (z' = A z + B ξ₁ + …): the coefficient of `{vname}` depends on `{culprit}`", eq.state, self.model.chain[0]),
        );
    }

    /// `g` with `column = B g`, g a parameter expression: the disturbance or
    /// an interconnection entering the z-block is matched (∥ B).
    fn matched(&mut self, b: &[Id], column: Vec<Id>, what: &str) -> Id {
        let Some(p) = b.iter().position(|&x| !self.arena.is_zero(x)) else {
            return self.arena.zero();
        };
        if column.iter().all(|&c| self.arena.is_zero(c)) {
            return self.arena.zero();
        }
        let g = self.arena.div(column[p], b[p]);
        for i in 0..self.model.kappa() {
            let gb = self.arena.mul2(g, b[i]);
            let diff = self.arena.sub(column[i], gb);
            if !self.arena.is_zero(diff) || !self.params_only(column[i]) {
                let span = self.span_of(i, what);
                self.errs.push(
                    span,
                    format!("`{what}` must enter the z-block through B, with a parameter gain (z' = A z + B [ξ₁ + Δ₀ + k₀ d]), as `{}` does", self.model.chain[0]),
                );
                break;
            }
        }
        g
    }

    /// For each interconnection: its z-level gain `g_s` and its level
    /// (0 for the z-block, m for `ξ_m'`).
    fn interconnection_levels(
        &mut self,
        exo: &Exogenous,
        b: &[Id],
        non_additive: &BTreeSet<String>,
    ) -> (Vec<Id>, Vec<usize>) {
        let kappa = self.model.kappa();
        let n = kappa + self.model.r();
        let mut z_coupling = Vec::new();
        let mut level = Vec::new();
        for s in 0..self.syms.interconnections.len() {
            let column: Vec<Id> = exo.coupling[..kappa].iter().map(|row| row[s]).collect();
            let name = self.model.interconnections[s].to_string();
            if non_additive.contains(&name) {
                z_coupling.push(self.arena.zero());
            } else {
                z_coupling.push(self.matched(b, column, &name));
            }
            let lvl = (0..n).find(|&k| !self.arena.is_zero(exo.coupling[k][s]));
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
        (z_coupling, level)
    }

    /// The chain: `ξ_m' = f_m + b_m ξ_{m+1} + …`, `b_m` a nonzero parameter expression.
    fn chain(&mut self, drift: &[Id]) -> (Vec<Id>, Vec<Id>) {
        let kappa = self.model.kappa();
        let mut f = Vec::new();
        let mut gain = Vec::new();
        for m in 0..self.model.r() {
            let k = kappa + m;
            let next_sym = self.next_of(k).expect("a chain state drives the next");
            let bm = self.arena.diff(drift[k], next_sym);
            self.check_chain_gain(m, bm);
            let zero = self.arena.zero();
            let map: HashMap<Sym, Id> = [(next_sym, zero)].into_iter().collect();
            f.push(self.arena.subst(drift[k], &map));
            gain.push(bm);
        }
        (f, gain)
    }

    /// `b_m` is nonzero (no gap in the chain) and a parameter expression.
    fn check_chain_gain(&mut self, m: usize, bm: Id) {
        let next_name = match self.model.chain.get(m + 1) {
            Some(next) => next.to_string(),
            None => self.model.input.to_string(),
        };
        let eq = &self.model.equations[self.model.kappa() + m];
        let own = &eq.state;
        let occurs = eq.rhs.find(&next_name);
        if self.arena.is_zero(bm) {
            match occurs {
                None => self.errs.push(
                    own.span(),
                    format!("`d/dt {own}` must contain `{next_name}` (ξ_m' = f_m + b_m ξ_{{m+1}} + …): the chain has a gap"),
                ),
                Some(span) => self.errs.push(
                    span,
                    format!("the gain of `{next_name}` in `d/dt {own}` is zero: the chain has a gap"),
                ),
            }
        } else if !self.params_only(bm) {
            let culprit = self.first_non_param(bm).unwrap_or_default();
            let eq = &self.model.equations[self.model.kappa() + m];
            self.errs.push(
                nonlinear_use(&eq.rhs, &next_name, self.model)
                    .or(occurs)
                    .unwrap_or(eq.state.span()),
                format!("`{next_name}` must enter `d/dt {}` linearly, as b·{next_name} with b a parameter expression: here b depends on `{culprit}`", eq.state),
            );
        }
    }

    /// The output: `y = C z`, C a nonzero parameter row, no offset.
    fn output_row(&mut self, output: Id) -> Vec<Id> {
        let kappa = self.model.kappa();
        let expr = &self.model.output.expr;
        let out_span = expr.span();
        let mut c = Vec::new();
        for i in 0..kappa {
            let ci = self.arena.diff(output, self.syms.states[i]);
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
        let zero_z = self.zero_map(&self.syms.states[..kappa]);
        let y0 = self.arena.subst(output, &zero_z);
        if !self.arena.is_zero(y0) {
            let expr = &self.model.output.expr;
            let span = constant_term(expr, self.model).map_or(out_span, Expr::span);
            self.errs
                .push(span, "the output must vanish at the origin (y = C z)");
        }
        c
    }
}
