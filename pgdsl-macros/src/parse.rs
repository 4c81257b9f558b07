//! Stage 1: tokens → [`ast::System`].
//!
//! The expression grammar is our own (not `syn::Expr`): `|x|` is an absolute
//! value here, not a closure, and only the operators the symbolic engine
//! knows are accepted.
//!
//! ```text
//! system   := attr* vis "system" Ident "{" item* "}"
//!             (attr `#[paper(excitation)]` / `#[paper(steam_valve)]`: cite the paper, `check::Cite`)
//! item     := "params" "{" (attr* Ident),* "}"
//!           | "z" "=" "[" Ident,* "]" ";"        | "chain" "=" "[" Ident,* "]" ";"
//!           | "input" Ident ";"                   | "disturbance" Ident ";"
//!           | "interconnection" Ident,* ";"
//!           | attr* "d" "/" "dt" Ident "=" expr ";"
//!           | "|" Ident "|" "<=" "sum_j" "(" term ("+" term)* ")" ";"
//!           | "output" (Ident "=")? expr ";"     | "weighting" ("linear" | "sin") ";"
//! term     := Ident "[" "j" "]" "*" "|" ("sin" "(" Ident "[" "j" "]" ")" | Ident "[" "j" "]") "|"
//! expr     := product (("+" | "-") product)*
//! product  := unary (("*" | "/") unary)*
//! unary    := "-" unary | power
//! power    := atom ("^" unary)?
//! atom     := number | Ident | Ident "(" expr,* ")" | "(" expr ")" | "|" expr "|"
//! ```

use proc_macro2::Span;
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::{Attribute, Ident, Lit, Token, Visibility, braced, bracketed, parenthesized};

use crate::ast::*;
use crate::kw;
use crate::sym::Rational;

impl Parse for System {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        let vis: Visibility = input.parse()?;
        input.parse::<kw::system>()?;
        let name: Ident = input.parse()?;
        let body;
        braced!(body in input);
        let mut items = Vec::new();
        while !body.is_empty() {
            items.push(body.parse()?);
        }
        if !input.is_empty() {
            return Err(input.error("expected one `system` per `backstepping!` invocation"));
        }
        Ok(System {
            attrs,
            vis,
            name,
            items,
        })
    }
}

fn ident_list(input: ParseStream) -> syn::Result<Vec<Ident>> {
    let inner;
    bracketed!(inner in input);
    let list = Punctuated::<Ident, Token![,]>::parse_terminated(&inner)?;
    Ok(list.into_iter().collect())
}

impl Parse for Item {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        let la = input.lookahead1();
        if la.peek(kw::d) && input.peek2(Token![/]) {
            input.parse::<kw::d>()?;
            input.parse::<Token![/]>()?;
            input.parse::<kw::dt>()?;
            let state: Ident = input.parse()?;
            input.parse::<Token![=]>()?;
            let rhs = parse_expr(input)?;
            input.parse::<Token![;]>()?;
            return Ok(Item::Equation(Equation { attrs, state, rhs }));
        }
        if la.peek(kw::output) {
            let k: kw::output = input.parse()?;
            let name = if input.peek(Ident) && input.peek2(Token![=]) {
                let n: Ident = input.parse()?;
                input.parse::<Token![=]>()?;
                Some(n)
            } else {
                None
            };
            let expr = parse_expr(input)?;
            input.parse::<Token![;]>()?;
            return Ok(Item::Output(Output {
                attrs,
                span: k.span,
                name,
                expr,
            }));
        }
        if !attrs.is_empty() {
            return Err(syn::Error::new_spanned(
                &attrs[0],
                "attributes are allowed on the system, its parameters, its equations and its output only",
            ));
        }
        if la.peek(kw::params) {
            let k: kw::params = input.parse()?;
            let inner;
            braced!(inner in input);
            let list = Punctuated::<Param, Token![,]>::parse_terminated(&inner)?;
            Ok(Item::Params(k.span, list.into_iter().collect()))
        } else if la.peek(kw::z) {
            let k: kw::z = input.parse()?;
            input.parse::<Token![=]>()?;
            let list = ident_list(input)?;
            input.parse::<Token![;]>()?;
            Ok(Item::Z(k.span, list))
        } else if la.peek(kw::chain) {
            let k: kw::chain = input.parse()?;
            input.parse::<Token![=]>()?;
            let list = ident_list(input)?;
            input.parse::<Token![;]>()?;
            Ok(Item::Chain(k.span, list))
        } else if la.peek(kw::input) {
            let k: kw::input = input.parse()?;
            let name = input.parse()?;
            input.parse::<Token![;]>()?;
            Ok(Item::Input(k.span, name))
        } else if la.peek(kw::disturbance) {
            let k: kw::disturbance = input.parse()?;
            let name = input.parse()?;
            input.parse::<Token![;]>()?;
            Ok(Item::Disturbance(k.span, name))
        } else if la.peek(kw::interconnection) {
            let k: kw::interconnection = input.parse()?;
            let list = Punctuated::<Ident, Token![,]>::parse_separated_nonempty(input)?;
            input.parse::<Token![;]>()?;
            Ok(Item::Interconnection(k.span, list.into_iter().collect()))
        } else if la.peek(Token![|]) {
            parse_bound(input).map(Item::Bound)
        } else if la.peek(kw::weighting) {
            let k: kw::weighting = input.parse()?;
            let kind = if input.peek(kw::linear) {
                input.parse::<kw::linear>()?;
                WeightingKind::Linear
            } else if input.peek(kw::sin) {
                input.parse::<kw::sin>()?;
                WeightingKind::Sin
            } else {
                return Err(input.error("expected `linear` or `sin` after `weighting`"));
            };
            input.parse::<Token![;]>()?;
            Ok(Item::Weighting(k.span, kind))
        } else {
            Err(unknown_item(input))
        }
    }
}

const ITEMS: &str = "`params`, `z`, `chain`, `input`, `disturbance`, `interconnection`, \
                     `d/dt x = …`, `|Δ| <= sum_j(…)`, `output` or `weighting`";

/// "unknown declaration `disturbence` (did you mean `disturbance`?)".
fn unknown_item(input: ParseStream) -> syn::Error {
    const KEYWORDS: &[&str] = &[
        "params",
        "z",
        "chain",
        "input",
        "disturbance",
        "interconnection",
        "output",
        "weighting",
    ];
    if let Some((word, _)) = input.cursor().ident() {
        let name = word.to_string();
        if let Some(k) = crate::check::nearest(&name, KEYWORDS) {
            return syn::Error::new(
                word.span(),
                format!("unknown declaration `{name}` (did you mean `{k}`?)"),
            );
        }
    }
    input.error(format!("expected a declaration: {ITEMS}"))
}

impl Parse for Param {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        Ok(Param {
            attrs: input.call(Attribute::parse_outer)?,
            name: input.parse()?,
        })
    }
}

/// `|gamma| <= sum_j(coef[j] * |sin(delta[j])| + …);`
fn parse_bound(input: ParseStream) -> syn::Result<Bound> {
    input.parse::<Token![|]>()?;
    let symbol: Ident = input.parse()?;
    input.parse::<Token![|]>()?;
    input.parse::<Token![<=]>()?;
    input.parse::<kw::sum_j>()?;
    let inner;
    parenthesized!(inner in input);
    let mut terms = vec![parse_bound_term(&inner)?];
    while !inner.is_empty() {
        inner
            .parse::<Token![+]>()
            .map_err(|e| syn::Error::new(e.span(), "expected `+` or `)` after a bound term"))?;
        terms.push(parse_bound_term(&inner)?);
    }
    input.parse::<Token![;]>()?;
    Ok(Bound { symbol, terms })
}

const TERM_SHAPE: &str =
    "a bound term reads `coef[j] * |sin(z[j])|` or `coef[j] * |z[j]|`, with `z` a state of the z-block";

/// One error at the unexpected token, saying what a term looks like.
fn shape(e: syn::Error) -> syn::Error {
    syn::Error::new(e.span(), format!("{e}: {TERM_SHAPE}"))
}

/// `name[j]`.
fn indexed_by_j(input: ParseStream) -> syn::Result<Ident> {
    let name: Ident = input.parse().map_err(shape)?;
    let index_j = |span| {
        syn::Error::new(
            span,
            format!("bounds sum over the subsystems `j`: write `{name}[j]`"),
        )
    };
    if !input.peek(syn::token::Bracket) {
        return Err(index_j(name.span()));
    }
    let idx;
    let brackets = bracketed!(idx in input);
    if idx.parse::<kw::j>().is_err() || !idx.is_empty() {
        return Err(index_j(brackets.span.join()));
    }
    Ok(name)
}

fn parse_bound_term(input: ParseStream) -> syn::Result<BoundTerm> {
    let coefficient = indexed_by_j(input)?;
    input.parse::<Token![*]>().map_err(shape)?;
    input.parse::<Token![|]>().map_err(shape)?;
    let (kind, state) = if input.peek(kw::sin) && input.peek2(syn::token::Paren) {
        input.parse::<kw::sin>()?;
        let arg;
        parenthesized!(arg in input);
        let s = indexed_by_j(&arg)?;
        if !arg.is_empty() {
            return Err(shape(arg.error("expected `)`")));
        }
        (TermKind::Sin, s)
    } else {
        (TermKind::Linear, indexed_by_j(input)?)
    };
    input.parse::<Token![|]>().map_err(shape)?;
    Ok(BoundTerm {
        coefficient,
        kind,
        state,
    })
}

pub fn parse_expr(input: ParseStream) -> syn::Result<Expr> {
    let mut lhs = parse_product(input)?;
    loop {
        let op = if input.peek(Token![+]) {
            BinOp::Add
        } else if input.peek(Token![-]) {
            BinOp::Sub
        } else {
            return Ok(lhs);
        };
        let span = input.span();
        if op == BinOp::Add {
            input.parse::<Token![+]>()?;
        } else {
            input.parse::<Token![-]>()?;
        }
        let rhs = parse_product(input)?;
        lhs = Expr::Binary(span, op, Box::new(lhs), Box::new(rhs));
    }
}

fn parse_product(input: ParseStream) -> syn::Result<Expr> {
    let mut lhs = parse_unary(input)?;
    loop {
        let op = if input.peek(Token![*]) {
            BinOp::Mul
        } else if input.peek(Token![/]) {
            BinOp::Div
        } else {
            return Ok(lhs);
        };
        let span = input.span();
        if op == BinOp::Mul {
            input.parse::<Token![*]>()?;
        } else {
            input.parse::<Token![/]>()?;
        }
        let rhs = parse_unary(input)?;
        lhs = Expr::Binary(span, op, Box::new(lhs), Box::new(rhs));
    }
}

fn parse_unary(input: ParseStream) -> syn::Result<Expr> {
    if input.peek(Token![-]) {
        let m: Token![-] = input.parse()?;
        let e = parse_unary(input)?;
        return Ok(Expr::Neg(m.span, Box::new(e)));
    }
    parse_power(input)
}

fn parse_power(input: ParseStream) -> syn::Result<Expr> {
    let base = parse_atom(input)?;
    if input.peek(Token![^]) {
        let c: Token![^] = input.parse()?;
        let exp = parse_unary(input)?;
        return Ok(Expr::Pow(c.span, Box::new(base), Box::new(exp)));
    }
    Ok(base)
}

fn parse_number(lit: &Lit) -> syn::Result<(Span, Rational)> {
    let (digits, suffix, span) = match lit {
        Lit::Int(i) => (i.base10_digits(), i.suffix(), i.span()),
        Lit::Float(f) => (f.base10_digits(), f.suffix(), f.span()),
        other => return Err(syn::Error::new_spanned(other, "expected a number")),
    };
    if !(suffix.is_empty() || suffix == "f64") {
        return Err(syn::Error::new(
            span,
            format!("numbers are real constants: remove the `{suffix}` suffix"),
        ));
    }
    let r = Rational::parse_decimal(digits).ok_or_else(|| {
        syn::Error::new(
            span,
            "this number is too large or too small to be kept exact (128-bit rationals)",
        )
    })?;
    Ok((span, r))
}

fn parse_atom(input: ParseStream) -> syn::Result<Expr> {
    if input.peek(Lit) {
        let lit: Lit = input.parse()?;
        let (span, r) = parse_number(&lit)?;
        return Ok(Expr::Num(span, r));
    }
    if input.peek(syn::token::Paren) {
        let inner;
        parenthesized!(inner in input);
        let e = parse_expr(&inner)?;
        if !inner.is_empty() {
            return Err(inner.error("expected an operator or `)`"));
        }
        return Ok(e);
    }
    if input.peek(Token![|]) {
        let bar: Token![|] = input.parse()?;
        let e = parse_expr(input)?;
        input
            .parse::<Token![|]>()
            .map_err(|e| syn::Error::new(e.span(), "expected `|` closing the absolute value"))?;
        return Ok(Expr::Abs(bar.span, Box::new(e)));
    }
    if input.peek(Ident) {
        let name: Ident = input.parse()?;
        if input.peek(syn::token::Paren) {
            let inner;
            parenthesized!(inner in input);
            let mut args = Vec::new();
            while !inner.is_empty() {
                args.push(parse_expr(&inner)?);
                if inner.is_empty() {
                    break;
                }
                inner.parse::<Token![,]>()?;
            }
            return Ok(Expr::Call(name, args));
        }
        return Ok(Expr::Ident(name));
    }
    Err(input.error("expected a number, a symbol, a function call, `(` or `|`"))
}
