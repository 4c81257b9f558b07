//! Stage 7b: printing expressions as Rust, with the bindings of `cse`.
//!
//! Precedence-aware: parentheses only where Rust needs them; products with
//! negative exponents print as fractions (`d * omega / (2.0 * h)`), negative
//! terms as subtractions, polynomials by Horner's rule.

use std::collections::{BTreeSet, HashMap, HashSet};

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use super::cse;
use super::names::Names;
use crate::sym::{Arena, Callee, Cmp, Func, Id, Node, Rational, Sym};

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum Prec {
    Sum,
    Product,
    Unary,
    Atom,
}

/// Every symbol reachable from `roots`, branches included.
pub fn reachable_syms(arena: &Arena, roots: &[Id]) -> BTreeSet<Sym> {
    let mut seen = HashSet::new();
    let mut out = BTreeSet::new();
    let mut stack = roots.to_vec();
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        if let Node::Sym(s) = arena.node(id) {
            out.insert(*s);
        }
        stack.extend(arena.node(id).children());
    }
    out
}

pub struct Printer<'a> {
    arena: &'a Arena,
    locals: &'a HashMap<Sym, Ident>,
    rank: &'a HashMap<Sym, u8>,
    named: &'a HashMap<Id, String>,
    names: Names,
    bound: HashMap<Id, Ident>,
    ops: usize,
    /// Appended to the names of the φ helpers called: `_readable` in a
    /// readable law, which calls the readable helpers.
    calls: &'static str,
}

/// A printed function body: `let` statements, then the root expressions.
pub struct Body {
    pub stmts: Vec<TokenStream>,
    pub roots: Vec<TokenStream>,
    pub ops: usize,
}

impl<'a> Printer<'a> {
    pub fn new(
        arena: &'a Arena,
        locals: &'a HashMap<Sym, Ident>,
        rank: &'a HashMap<Sym, u8>,
        named: &'a HashMap<Id, String>,
        names: Names,
        calls: &'static str,
    ) -> Self {
        Printer {
            arena,
            locals,
            rank,
            named,
            names,
            bound: HashMap::new(),
            ops: 0,
            calls,
        }
    }

    pub fn body(mut self, roots: &[Id]) -> Body {
        let (stmts, roots) = self.scope(roots);
        Body {
            stmts,
            roots,
            ops: self.ops,
        }
    }

    fn scope(&mut self, roots: &[Id]) -> (Vec<TokenStream>, Vec<TokenStream>) {
        let outer: HashSet<Id> = self.bound.keys().copied().collect();
        let binds = cse::plan(self.arena, roots, &outer, self.named);
        let mut stmts = Vec::new();
        for &id in &binds {
            let name = match self.named.get(&id) {
                Some(n) => self.names.fresh(n),
                None => self.names.temp(),
            };
            self.ops += cse::ops(self.arena.node(id));
            let (rhs, _) = self.node_expr(id);
            stmts.push(quote! { let #name = #rhs; });
            self.bound.insert(id, name);
        }
        let exprs = roots.iter().map(|&r| self.expr_at(r, Prec::Sum)).collect();
        for id in binds {
            self.bound.remove(&id);
        }
        (stmts, exprs)
    }

    fn expr_at(&mut self, id: Id, min: Prec) -> TokenStream {
        let (ts, prec) = self.expr(id);
        if prec < min {
            quote! { (#ts) }
        } else {
            ts
        }
    }

    fn expr(&mut self, id: Id) -> (TokenStream, Prec) {
        if let Some(name) = self.bound.get(&id) {
            return (quote! { #name }, Prec::Atom);
        }
        self.ops += cse::ops(self.arena.node(id));
        self.node_expr(id)
    }

    fn node_expr(&mut self, id: Id) -> (TokenStream, Prec) {
        match self.arena.node(id).clone() {
            Node::Num(r) => number(r),
            Node::Pi => (quote! { ::core::f64::consts::PI }, Prec::Atom),
            Node::Sym(s) => {
                let name = self
                    .locals
                    .get(&s)
                    .unwrap_or_else(|| panic!("no local for symbol `{}`", self.arena.sym_name(s)));
                (quote! { #name }, Prec::Atom)
            }
            Node::Add(ts) => self.sum(&ts, false),
            Node::Mul(fs) => {
                let (c, rest) = self.split(&fs);
                // `−(a + b)` prints as `−a − b`: a negated sum is a sum.
                if c == Rational::MINUS_ONE
                    && rest.len() == 1
                    && !self.bound.contains_key(&rest[0])
                    && let Node::Add(ts) = self.arena.node(rest[0]).clone()
                {
                    self.ops += cse::ops(self.arena.node(rest[0]));
                    return self.sum(&ts, true);
                }
                self.product(c, &rest)
            }
            Node::Pow(..) => {
                // `product` counts the power; `expr` already did.
                self.ops -= 1;
                self.product(Rational::ONE, &[id])
            }
            Node::Func(f, a) => {
                let method = match f {
                    Func::Sin => "sin",
                    Func::Cos => "cos",
                    Func::Exp => "exp",
                    Func::Ln => "ln",
                    Func::Abs => "abs",
                    Func::Sign => {
                        let a = self.expr_at(a, Prec::Sum);
                        return (quote! { ::pgdsl::__private::sign(#a) }, Prec::Atom);
                    }
                };
                (self.method(a, method, None), Prec::Atom)
            }
            Node::Select {
                cmp,
                lhs,
                rhs,
                then,
                otherwise,
            } => {
                let l = self.expr_at(lhs, Prec::Sum);
                let r = self.expr_at(rhs, Prec::Sum);
                let op = match cmp {
                    Cmp::Lt => quote! { < },
                    Cmp::Le => quote! { <= },
                };
                let t = self.block(then);
                let e = self.block(otherwise);
                (quote! { if #l #op #r #t else #e }, Prec::Atom)
            }
            Node::Poly(x, cs) => {
                // A series: the coefficients as an array, evaluated by Horner's rule.
                let xt = self.expr_at(x, Prec::Sum);
                let coeffs = cs.iter().map(|c| number(*c).0);
                (
                    quote! { ::pgdsl::__private::horner(#xt, &[#(#coeffs),*]) },
                    Prec::Atom,
                )
            }
            Node::Call(Callee::Phi(k), a) => {
                let method = if k == 0 {
                    format_ident!("phi{}", self.calls)
                } else {
                    format_ident!("phi_d{}{}", k, self.calls)
                };
                let a = self.expr_at(a, Prec::Sum);
                (quote! { self.#method(#a) }, Prec::Atom)
            }
        }
    }

    fn block(&mut self, root: Id) -> TokenStream {
        let (stmts, exprs) = self.scope(&[root]);
        let e = &exprs[0];
        quote! { { #(#stmts)* #e } }
    }

    /// A product's rational coefficient and remaining factors.
    fn split(&self, fs: &[Id]) -> (Rational, Vec<Id>) {
        match self.arena.node(fs[0]) {
            Node::Num(c) => (*c, fs[1..].to_vec()),
            _ => (Rational::ONE, fs.to_vec()),
        }
    }

    /// A term of a sum as (coefficient, factors), without interning anything.
    fn term_parts(&self, t: Id) -> (Rational, Vec<Id>) {
        if self.bound.contains_key(&t) {
            return (Rational::ONE, vec![t]);
        }
        match self.arena.node(t) {
            Node::Num(c) => (*c, Vec::new()),
            Node::Mul(fs) => {
                let fs = fs.clone();
                self.split(&fs)
            }
            _ => (Rational::ONE, vec![t]),
        }
    }

    /// `Σ ts` (or `−Σ ts` when `negate`).
    fn sum(&mut self, ts: &[Id], negate: bool) -> (TokenStream, Prec) {
        let parts: Vec<(Rational, Vec<Id>)> = ts
            .iter()
            .map(|&t| {
                let (c, fs) = self.term_parts(t);
                (if negate { c.neg() } else { c }, fs)
            })
            .collect();
        // Lead with a positive term: `b - a` reads better than `-a + b`.
        let mut order: Vec<usize> = (0..ts.len()).collect();
        if let Some(p) = parts.iter().position(|(c, _)| !c.is_negative()) {
            order.remove(p);
            order.insert(0, p);
        }
        let mut out = TokenStream::new();
        for (n, &i) in order.iter().enumerate() {
            let (c, fs) = &parts[i];
            let is_mul = matches!(self.arena.node(ts[i]), Node::Mul(_)) && !self.bound.contains_key(&ts[i]);
            if is_mul {
                // The product node is printed here, not through `expr`; a
                // coefficient ±1 is the sign of the term, not a multiplication.
                self.ops += cse::ops(self.arena.node(ts[i]));
                if let Node::Mul(fs) = self.arena.node(ts[i])
                    && c.abs().is_one()
                    && matches!(self.arena.node(fs[0]), Node::Num(_))
                {
                    self.ops -= 1;
                }
            }
            let (neg, tokens) = if is_mul || fs.is_empty() {
                let (t, _) = self.product(c.abs(), fs);
                (c.is_negative(), t)
            } else {
                (c.is_negative(), self.expr_at(ts[i], Prec::Product))
            };
            match (n, neg) {
                (0, false) => out.extend(tokens),
                (0, true) => out.extend(quote! { -#tokens }),
                (_, false) => out.extend(quote! { + #tokens }),
                (_, true) => out.extend(quote! { - #tokens }),
            }
        }
        (out, Prec::Sum)
    }

    /// `coef · Π factors`, with negative powers as a denominator.
    fn product(&mut self, coef: Rational, factors: &[Id]) -> (TokenStream, Prec) {
        let neg = coef.is_negative();
        let c = coef.abs();
        let mut num: Vec<TokenStream> = Vec::new();
        let mut den: Vec<TokenStream> = Vec::new();
        if c.den() > 1_000_000 {
            num.push(float(c.to_f64()));
        } else {
            if c.num() != 1 {
                num.push(float(c.num() as f64));
            }
            if c.den() != 1 {
                den.push(float(c.den() as f64));
            }
        }
        // Print parameters, then design values, then states: `damping * omega`
        // reads like the paper. (A display order only; the node is unchanged.)
        let mut factors = factors.to_vec();
        factors.sort_by_key(|&f| (self.factor_rank(f), f));
        for &f in &factors {
            if self.bound.contains_key(&f) {
                num.push(self.expr_at(f, Prec::Unary));
                continue;
            }
            match self.arena.node(f).clone() {
                Node::Pow(b, e) => {
                    self.ops += 1;
                    if e.is_negative() {
                        den.push(self.power(b, e.neg()));
                    } else {
                        num.push(self.power(b, e));
                    }
                }
                _ => num.push(self.expr_at(f, Prec::Unary)),
            }
        }
        let single = num.len() <= 1 && den.is_empty();
        if num.is_empty() {
            num.push(float(1.0));
        }
        let mut ts = join(&num, quote! { * });
        if !den.is_empty() {
            let d = if den.len() == 1 {
                den.remove(0)
            } else {
                let d = join(&den, quote! { * });
                quote! { (#d) }
            };
            ts = quote! { #ts / #d };
        }
        match (neg, single) {
            (true, true) => (quote! { -#ts }, Prec::Unary),
            (true, false) => (quote! { -#ts }, Prec::Product),
            (false, true) => (ts, Prec::Unary),
            (false, false) => (ts, Prec::Product),
        }
    }

    fn factor_rank(&self, f: Id) -> u8 {
        if self.bound.contains_key(&f) {
            return 3;
        }
        let base = match self.arena.node(f) {
            Node::Pow(b, _) => *b,
            _ => f,
        };
        match self.arena.node(base) {
            Node::Pi => 0,
            Node::Sym(s) => self.rank.get(s).copied().unwrap_or(3),
            _ => 4,
        }
    }

    /// `b^e` for `e > 0`.
    fn power(&mut self, b: Id, e: Rational) -> TokenStream {
        if e.is_one() {
            return self.expr_at(b, Prec::Unary);
        }
        if e.is_integer() {
            let n = Literal::i32_unsuffixed(e.num() as i32);
            return self.method(b, "powi", Some(quote! { #n }));
        }
        if e.den() == 2 {
            let root = self.method(b, "sqrt", None);
            if e.num() == 1 {
                return root;
            }
            let n = Literal::i32_unsuffixed(e.num() as i32);
            return quote! { #root.powi(#n) };
        }
        let p = float(e.to_f64());
        self.method(b, "powf", Some(p))
    }

    /// `recv.method(arg)`; a number receiver needs its type: `f64::sqrt(2.0)`.
    fn method(&mut self, recv: Id, method: &str, arg: Option<TokenStream>) -> TokenStream {
        let m = format_ident!("{}", method);
        if let Node::Num(r) = self.arena.node(recv) {
            let r = number(*r).0;
            return match arg {
                Some(a) => quote! { f64::#m(#r, #a) },
                None => quote! { f64::#m(#r) },
            };
        }
        let r = self.expr_at(recv, Prec::Atom);
        match arg {
            Some(a) => quote! { #r.#m(#a) },
            None => quote! { #r.#m() },
        }
    }
}

fn join(parts: &[TokenStream], sep: TokenStream) -> TokenStream {
    let mut out = TokenStream::new();
    for (i, p) in parts.iter().enumerate() {
        if i > 0 {
            out.extend(sep.clone());
        }
        out.extend(p.clone());
    }
    out
}

/// A float literal that round-trips; scientific notation for very small or
/// large magnitudes (`5.638100876196114e-7`, not `0.0000005638…`).
pub(super) fn float(v: f64) -> TokenStream {
    let a = v.abs();
    let lit = if a != 0.0 && !(1e-4..1e16).contains(&a) {
        format!("{a:e}").parse::<Literal>().expect("a float literal")
    } else {
        Literal::f64_unsuffixed(a)
    };
    if v < 0.0 {
        quote! { -#lit }
    } else {
        quote! { #lit }
    }
}

/// A rational constant: `2.0`, `0.25`, or `(1.0 / 3.0)` when the decimal
/// would not be exact.
fn number(r: Rational) -> (TokenStream, Prec) {
    let v = r.to_f64();
    let prec = if r.is_negative() { Prec::Unary } else { Prec::Atom };
    if r.is_integer() || terminates(r) {
        return (float(v), prec);
    }
    let n = float(r.num() as f64);
    let d = float(r.den() as f64);
    if r.den() > 1_000_000 {
        return (float(v), prec);
    }
    (quote! { #n / #d }, Prec::Product)
}

/// Whether `r`'s decimal expansion is short and exact (denominator `2^a 5^b`, ≤ 6 digits).
fn terminates(r: Rational) -> bool {
    let mut d = r.den();
    for p in [2, 5] {
        while d % p == 0 {
            d /= p;
        }
    }
    d == 1 && r.den() <= 100_000
}
