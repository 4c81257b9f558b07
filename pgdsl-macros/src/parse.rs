//! Stage 1: tokens → [`ast::System`].
//!
//! The expression grammar is our own (not `syn::Expr`): `|x|` is an absolute
//! value here, not a closure, and only the operators the symbolic engine
//! knows are accepted.
//!
//! ```text
//! system   := attr* vis "system" Ident "{" item* "}"
//!             (attr `#[paper(excitation)]` / `#[paper(steam_valve)]`: cite the paper, `check::Cite`)
//! item     := "params" "{" (attr* Ident (cmp "-"? number)?),* "}"   (cmp: > >= < <= !=)
//!           | "z" "=" "[" Ident,* "]" ";"        | "chain" "=" "[" Ident,* "]" ";"
//!           | "input" Ident ";"                   | "disturbance" Ident ";"
//!           | "interconnection" Ident,* ";"
//!           | attr* "d" "/" "dt" Ident "=" expr ";"   (attr `#[origin_safe("why")]`: `lower::origin`)
//!           | "|" Ident "|" "<=" "sum_j" "(" term ("+" term)* ")" ";"
//!           | "output" (Ident "=")? expr ";"     | "weighting" ("linear" | "sin") ";"
//!           | "budget" "=" integer ";"
//! term     := Ident "[" "j" "]" "*" "|" ("sin" "(" Ident "[" "j" "]" ")" | Ident "[" "j" "]") "|"
//! expr     := product (("+" | "-") product)*
//! product  := unary (("*" | "/") unary)*
//! unary    := "-" unary | power
//! power    := atom ("^" unary)?
//! atom     := number | Ident | Ident "(" expr,* ")" | "(" expr ")" | "|" expr "|"
//! ```
//!
//! Sums and products parse flat (one node, any number of operands); the
//! nesting of `(…)`, `|…|`, calls, unary `-` and `^` is bounded by
//! [`MAX_DEPTH`] and reported as a spanned error past it.

use proc_macro2::{Span, TokenStream, TokenTree};
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::{Attribute, Ident, Lit, Token, Visibility, braced, bracketed, parenthesized};

use crate::ast::*;
use crate::kw;
use crate::sym::Rational;

/// The declaration, parsed. The token trees' nesting is measured first,
/// iteratively: syn's token buffer recurses once per group level, so a
/// stream of 20,000 nested parentheses must be refused before it reaches
/// syn. The `{ … }` of the system is level 1, so a group deeper than
/// `MAX_DEPTH + 1` opens an expression level past [`MAX_DEPTH`].
pub fn parse_system(input: TokenStream) -> syn::Result<System> {
    check_group_depth(&input, MAX_DEPTH + 1)?;
    syn::parse2(input)
}

fn check_group_depth(input: &TokenStream, max: usize) -> syn::Result<()> {
    let mut stack = vec![input.clone().into_iter()];
    while let Some(tokens) = stack.last_mut() {
        match tokens.next() {
            Some(TokenTree::Group(g)) => {
                if stack.len() > max {
                    return Err(too_deep(g.span_open()));
                }
                stack.push(g.stream().into_iter());
            }
            Some(_) => {}
            None => {
                stack.pop();
            }
        }
    }
    Ok(())
}

fn too_deep(span: Span) -> syn::Error {
    syn::Error::new(
        span,
        format!(
            "expression nested more than {MAX_DEPTH} levels deep (parentheses, `|…|`, calls, unary `-` and `^` \
             each open a level): split it into simpler terms"
        ),
    )
}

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
        } else if la.peek(kw::budget) {
            input.parse::<kw::budget>()?;
            input.parse::<Token![=]>()?;
            let lit: syn::LitInt = input.parse()?;
            let ops = lit
                .base10_parse::<usize>()
                .ok()
                .filter(|&n| n > 0)
                .ok_or_else(|| {
                    syn::Error::new(
                        lit.span(),
                        "the budget is a positive whole number of operations, e.g. `budget = 1_000_000;`",
                    )
                })?;
            input.parse::<Token![;]>()?;
            Ok(Item::Budget(lit.span(), ops))
        } else {
            Err(unknown_item(input))
        }
    }
}

const ITEMS: &str = "`params`, `z`, `chain`, `input`, `disturbance`, `interconnection`, \
                     `d/dt x = …`, `|Δ| <= sum_j(…)`, `output`, `weighting` or `budget`";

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
        "budget",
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
            constraint: parse_constraint(input)?,
        })
    }
}

/// `> 0`, `>= -1.5`, … after a parameter's name, or nothing.
fn parse_constraint(input: ParseStream) -> syn::Result<Option<Constraint>> {
    let op = if input.peek(Token![>=]) {
        input.parse::<Token![>=]>()?;
        ">="
    } else if input.peek(Token![<=]) {
        input.parse::<Token![<=]>()?;
        "<="
    } else if input.peek(Token![!=]) {
        input.parse::<Token![!=]>()?;
        "!="
    } else if input.peek(Token![>]) {
        input.parse::<Token![>]>()?;
        ">"
    } else if input.peek(Token![<]) {
        input.parse::<Token![<]>()?;
        "<"
    } else {
        return Ok(None);
    };
    let negative = input.peek(Token![-]);
    if negative {
        input.parse::<Token![-]>()?;
    }
    if !input.peek(Lit) {
        // Name what stands where the number should be: another parameter, an expression, …
        let found = input
            .cursor()
            .token_tree()
            .map_or_else(|| "nothing".to_string(), |(tt, _)| format!("`{tt}`"));
        return Err(input.error(format!(
            "a parameter constraint compares with a number, e.g. `h > 0`: found {found} after `{op}`"
        )));
    }
    let (_, bound) = parse_number(&input.parse()?)?;
    let bound = if negative { bound.neg() } else { bound };
    Ok(Some(Constraint { op, bound }))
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

/// How deeply an expression may nest: each `(…)`, `|…|`, function call,
/// unary `-` and exponent opens a level. Every later stage recurses along
/// the nesting (never along the operands of a sum or product, which are
/// flat), so this bound is what keeps the macro within the compiler's
/// stack; 256 levels is far beyond any model and far below the stack.
pub const MAX_DEPTH: usize = 256;

/// One level deeper than `depth`, or the error at the token that opens
/// the level too many.
fn deeper(input: ParseStream, depth: usize) -> syn::Result<usize> {
    if depth >= MAX_DEPTH {
        return Err(too_deep(input.span()));
    }
    Ok(depth + 1)
}

pub fn parse_expr(input: ParseStream) -> syn::Result<Expr> {
    parse_sum(input, 0)
}

/// Consumes the next operator of one precedence level, if there is one.
type Operator = fn(ParseStream) -> syn::Result<Option<(Span, BinOp)>>;

/// `operand (op operand)*` with the operators of one precedence level,
/// collected flat: a loop, not a recursion per operand.
fn parse_operands(
    input: ParseStream,
    depth: usize,
    operand: fn(ParseStream, usize) -> syn::Result<Expr>,
    operator: Operator,
    node: fn(Box<Expr>, Vec<Operand>) -> Expr,
) -> syn::Result<Expr> {
    let first = operand(input, depth)?;
    let mut rest = Vec::new();
    while let Some((span, op)) = operator(input)? {
        let expr = operand(input, depth)?;
        rest.push(Operand { span, op, expr });
    }
    Ok(if rest.is_empty() {
        first
    } else {
        node(Box::new(first), rest)
    })
}

fn parse_sum(input: ParseStream, depth: usize) -> syn::Result<Expr> {
    parse_operands(input, depth, parse_product, additive, Expr::Sum)
}

fn parse_product(input: ParseStream, depth: usize) -> syn::Result<Expr> {
    parse_operands(input, depth, parse_unary, multiplicative, Expr::Product)
}

/// `+` or `-`, consumed.
fn additive(input: ParseStream) -> syn::Result<Option<(Span, BinOp)>> {
    let span = input.span();
    if input.peek(Token![+]) {
        input.parse::<Token![+]>()?;
        Ok(Some((span, BinOp::Add)))
    } else if input.peek(Token![-]) {
        input.parse::<Token![-]>()?;
        Ok(Some((span, BinOp::Sub)))
    } else {
        Ok(None)
    }
}

/// `*` or `/`, consumed.
fn multiplicative(input: ParseStream) -> syn::Result<Option<(Span, BinOp)>> {
    let span = input.span();
    if input.peek(Token![*]) {
        input.parse::<Token![*]>()?;
        Ok(Some((span, BinOp::Mul)))
    } else if input.peek(Token![/]) {
        input.parse::<Token![/]>()?;
        Ok(Some((span, BinOp::Div)))
    } else {
        Ok(None)
    }
}

fn parse_unary(input: ParseStream, depth: usize) -> syn::Result<Expr> {
    if input.peek(Token![-]) {
        let inner = deeper(input, depth)?;
        let m: Token![-] = input.parse()?;
        let e = parse_unary(input, inner)?;
        return Ok(Expr::Neg(m.span, Box::new(e)));
    }
    parse_power(input, depth)
}

fn parse_power(input: ParseStream, depth: usize) -> syn::Result<Expr> {
    let base = parse_atom(input, depth)?;
    if input.peek(Token![^]) {
        let inner = deeper(input, depth)?;
        let c: Token![^] = input.parse()?;
        let exp = parse_unary(input, inner)?;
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

fn parse_atom(input: ParseStream, depth: usize) -> syn::Result<Expr> {
    if input.peek(Lit) {
        let lit: Lit = input.parse()?;
        let (span, r) = parse_number(&lit)?;
        return Ok(Expr::Num(span, r));
    }
    if input.peek(syn::token::Paren) {
        let depth = deeper(input, depth)?;
        let inner;
        parenthesized!(inner in input);
        let e = parse_sum(&inner, depth)?;
        if !inner.is_empty() {
            return Err(inner.error("expected an operator or `)`"));
        }
        return Ok(e);
    }
    if input.peek(Token![|]) {
        let depth = deeper(input, depth)?;
        let bar: Token![|] = input.parse()?;
        let e = parse_sum(input, depth)?;
        input
            .parse::<Token![|]>()
            .map_err(|e| syn::Error::new(e.span(), "expected `|` closing the absolute value"))?;
        return Ok(Expr::Abs(bar.span, Box::new(e)));
    }
    if input.peek(Ident) {
        let name: Ident = input.parse()?;
        if input.peek(syn::token::Paren) {
            let depth = deeper(input, depth)?;
            let inner;
            parenthesized!(inner in input);
            let mut args = Vec::new();
            while !inner.is_empty() {
                args.push(parse_sum(&inner, depth)?);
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
