//! The syntax tree of one `backstepping!` declaration. Every node keeps the
//! span of the user's tokens so that later stages can point at them.

use proc_macro2::Span;
use syn::{Attribute, Ident, Visibility};

use crate::sym::Rational;

pub struct System {
    pub attrs: Vec<Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    pub items: Vec<Item>,
}

pub enum Item {
    /// `params { h, damping, … }`
    Params(Span, Vec<Param>),
    /// `z = [delta, omega];`
    Z(Span, Vec<Ident>),
    /// `chain = [p_m, x_e];`
    Chain(Span, Vec<Ident>),
    /// `input v_f;`
    Input(Span, Ident),
    /// `disturbance d;`
    Disturbance(Span, Ident),
    /// `interconnection gamma, eta;`
    Interconnection(Span, Vec<Ident>),
    /// `d/dt x = expr;`
    Equation(Equation),
    /// `|gamma| <= sum_j(…);`
    Bound(Bound),
    /// `output y = expr;`
    Output(Output),
    /// `weighting linear;` or `weighting sin;`
    Weighting(Span, WeightingKind),
    /// `budget = 1_000_000;`: the most operations the expansion may emit.
    Budget(Span, usize),
}

pub struct Output {
    pub attrs: Vec<Attribute>,
    pub span: Span,
    pub name: Option<Ident>,
    pub expr: Expr,
}

#[derive(Clone)]
pub struct Param {
    pub attrs: Vec<Attribute>,
    pub name: Ident,
    /// `h > 0`: checked by the generated `plan`.
    pub constraint: Option<Constraint>,
}

/// `name op bound` on a parameter, e.g. `h > 0` or `damping >= 0`.
#[derive(Clone, Copy)]
pub struct Constraint {
    pub op: &'static str,
    pub bound: Rational,
}

pub struct Equation {
    pub attrs: Vec<Attribute>,
    pub state: Ident,
    pub rhs: Expr,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum WeightingKind {
    /// φ linear: φ' constant (some bound term is linear).
    Linear,
    /// φ' = l + K ϖ(η(V0)) (all bound terms are sin-type), eq. (90).
    Sin,
}

pub struct Bound {
    pub symbol: Ident,
    pub terms: Vec<BoundTerm>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum TermKind {
    /// `coef[j] * |sin(z[j])|`
    Sin,
    /// `coef[j] * |z[j]|`
    Linear,
}

pub struct BoundTerm {
    pub coefficient: Ident,
    pub kind: TermKind,
    pub state: Ident,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
}

/// An operand after the first of a sum or a product, with its operator.
pub struct Operand {
    /// The operator's span.
    pub span: Span,
    pub op: BinOp,
    pub expr: Expr,
}

/// An expression. Sums and products are n-ary — `a + b - c` is one `Sum`
/// of three operands, not a left-deep tree — so that no stage recurses
/// once per term: a flat sum of 5,000 terms is one level deep. Nesting
/// (parentheses, `|…|`, calls, unary `-`, exponents) is what recursion
/// follows, and the parser bounds it ([`crate::parse::MAX_DEPTH`]).
pub enum Expr {
    Num(Span, Rational),
    Ident(Ident),
    Neg(Span, Box<Expr>),
    /// `first ± operand ± …`: operators `Add` and `Sub` only.
    Sum(Box<Expr>, Vec<Operand>),
    /// `first * operand / …`: operators `Mul` and `Div` only.
    Product(Box<Expr>, Vec<Operand>),
    Pow(Span, Box<Expr>, Box<Expr>),
    Call(Ident, Vec<Expr>),
    Abs(Span, Box<Expr>),
}

impl Expr {
    /// Where an error about the whole expression points: its token, or for a
    /// sum or product its last operator (the root of the old binary tree).
    pub fn span(&self) -> Span {
        match self {
            Expr::Num(s, _) | Expr::Neg(s, _) | Expr::Pow(s, ..) | Expr::Abs(s, _) => *s,
            Expr::Sum(first, rest) | Expr::Product(first, rest) => {
                rest.last().map_or_else(|| first.span(), |o| o.span)
            }
            Expr::Ident(i) | Expr::Call(i, _) => i.span(),
        }
    }

    /// The operands of a sum or product, the first included.
    pub fn operands<'a>(first: &'a Expr, rest: &'a [Operand]) -> impl Iterator<Item = &'a Expr> + Clone {
        std::iter::once(first).chain(rest.iter().map(|o| &o.expr))
    }

    /// Every identifier in the expression, left to right (function names excluded).
    pub fn idents(&self) -> Vec<&Ident> {
        let mut out = Vec::new();
        self.collect_idents(&mut out);
        out
    }

    fn collect_idents<'a>(&'a self, out: &mut Vec<&'a Ident>) {
        match self {
            Expr::Num(..) => {}
            Expr::Ident(i) => out.push(i),
            Expr::Neg(_, e) | Expr::Abs(_, e) => e.collect_idents(out),
            Expr::Sum(first, rest) | Expr::Product(first, rest) => {
                Expr::operands(first, rest).for_each(|e| e.collect_idents(out))
            }
            Expr::Pow(_, a, b) => {
                a.collect_idents(out);
                b.collect_idents(out);
            }
            Expr::Call(_, args) => args.iter().for_each(|a| a.collect_idents(out)),
        }
    }

    /// The first occurrence of `name`, for error spans.
    pub fn find(&self, name: &str) -> Option<Span> {
        self.idents().into_iter().find(|i| *i == name).map(Ident::span)
    }
}
