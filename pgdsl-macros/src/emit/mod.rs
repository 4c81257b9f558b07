//! Stage 7: the synthesis → Rust items.
//!
//! One model struct (parameters, design values, the weighting constants,
//! the laws' coefficients), a parameter struct, a bound-coefficient struct,
//! the struct of the laws' parameter-only coefficients (`crate::partial`),
//! the emitted control law and everything a user needs to check it, each
//! documented with the equation it implements. Every law comes twice: the
//! state part under its own name, reading the coefficients that `new`
//! evaluates once, and `<law>_readable`, as the recursion writes it. The
//! `pgdsl::Model` and `pgdsl::Subsystem` impls connect the model to the
//! runtime's domination step and verification harness.
//!
//! The items come from templates over a [`Shape`] (names, counts,
//! documentation) and [`Signature`]s; only the function bodies need the
//! algebra. The fallback of a rejected declaration fills the same
//! templates with `unreachable!()` bodies ([`fallback`]), so the two cannot
//! drift. Every emitted token carries the location of the DSL tokens it
//! comes from ([`at`]): a type error in generated code points at the line of
//! the declaration that produced it.

mod body;
mod cite;
mod cse;
mod function;
mod items;
mod names;
pub mod shape;
mod signatures;
mod structs;
mod traits;

use std::collections::HashMap;

use proc_macro2::{Group, Literal, Span, TokenStream, TokenTree};
use quote::format_ident;

use crate::lower::Ir;
use crate::partial::{self, Coefficient, Split};
use crate::sym::{Id, Sym};
use crate::synth::{PhiSyms, Synthesis};
pub use shape::Shape;
use signatures::{Kind, Signature, Variant};

/// Where an emitted function gets a symbol's value from.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Source {
    State(usize),
    Param(usize),
    Input,
    Disturbance,
    Interconnection(usize),
    /// `self.gains.<field>` (with indices for `c`, `p`, `q`).
    Gain(&'static str, Option<(usize, Option<usize>)>),
    /// A field of the model struct (weighting constants).
    Field(&'static str),
    /// The `interconnection` argument of `dissipation_bound`.
    InterconnectionArg,
    /// The `v0` argument of the φ helpers.
    V0Arg,
    /// A number computed at expansion time (`synth::Constant`, by index).
    Const(usize),
    /// A field of the coefficient struct (`partial::Coefficient`, by index).
    Coefficient(usize),
}

/// The text of `///` doc attributes, joined.
fn doc_text(attrs: &[syn::Attribute]) -> String {
    attrs
        .iter()
        .filter(|a| a.path().is_ident("doc"))
        .filter_map(|a| match &a.meta {
            syn::Meta::NameValue(nv) => match &nv.value {
                syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Str(s),
                    ..
                }) => Some(s.value().trim().to_owned()),
                _ => None,
            },
            _ => None,
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// `2`, not `2usize`: the generated code is read by people.
fn lit(n: usize) -> Literal {
    Literal::usize_unsuffixed(n)
}

/// Call-site hygiene at the location of a DSL token: names resolve as
/// everywhere in the expansion, diagnostics point at the DSL line.
pub fn at(span: Span) -> Span {
    Span::call_site().located_at(span)
}

/// Gives every token of `ts` the span `span`. `Span::call_site()` alone
/// covers the whole invocation, which misleads span-based lints (clippy's
/// `possible_missing_comma` sees a line break between every operand and its
/// operator), so every generated token gets a single-token location.
pub fn respan(ts: TokenStream, span: Span) -> TokenStream {
    ts.into_iter()
        .map(|tt| match tt {
            TokenTree::Group(g) => {
                let mut ng = Group::new(g.delimiter(), respan(g.stream(), span));
                ng.set_span(span);
                TokenTree::Group(ng)
            }
            mut other => {
                other.set_span(span);
                other
            }
        })
        .collect()
}

/// One function to emit: its signature, its expressions, and the names
/// the recursion gives to the nodes it computes on the way.
pub struct Function {
    sig: Signature,
    pub roots: Vec<Id>,
    named: HashMap<Id, String>,
}

impl Function {
    /// The operations of the function's distinct nodes (`Arena::distinct_ops`).
    pub fn estimated_ops(&self, arena: &crate::sym::Arena) -> usize {
        arena.distinct_ops(&self.roots)
    }

    /// Whether the function is the law as the recursion derives it (or not a
    /// law): what the expansion budget counts.
    pub fn is_derived(&self) -> bool {
        self.sig.variant != Variant::StatePart
    }

    /// The function after sharing (`crate::share`) or partial evaluation
    /// (`crate::partial`): its new roots, the names carried from the old
    /// nodes to the new.
    pub fn reroot(&mut self, roots: Vec<Id>, renamed: &HashMap<Id, Id>) {
        self.roots = roots;
        self.named = self
            .named
            .drain()
            .map(|(id, name)| (renamed.get(&id).copied().unwrap_or(id), name))
            .collect();
    }
}

/// The functions of the model, each with its expressions: a state part
/// starts as its readable law (`with_state_parts` splits it), the
/// coefficient evaluation without any.
pub fn functions(shape: &Shape, ir: &Ir, syn: &Synthesis) -> Vec<Function> {
    let states: Vec<String> = shape.states().map(|s| s.to_string()).collect();
    let inters: Vec<String> = shape.interconnections.iter().map(|s| s.to_string()).collect();
    let mut named = HashMap::new();
    for (id, name) in syn.names(&states, &inters) {
        named.entry(id).or_insert(name);
    }
    signatures::signatures(shape)
        .into_iter()
        .map(|sig| Function {
            roots: signatures::roots(sig.kind, ir, syn),
            sig,
            named: named.clone(),
        })
        .collect()
}

/// The symbols that change from call to call: states, input,
/// interconnections, disturbance, and the helpers' arguments. Everything
/// else is fixed once a controller is built.
pub fn varying(ir: &Ir, syn: &Synthesis) -> std::collections::BTreeSet<Sym> {
    sources(ir, syn)
        .into_iter()
        .filter(|(_, src)| {
            matches!(
                src,
                Source::State(_)
                    | Source::Input
                    | Source::Disturbance
                    | Source::Interconnection(_)
                    | Source::InterconnectionArg
                    | Source::V0Arg
            )
        })
        .map(|(s, _)| s)
        .collect()
}

/// Splits the state parts (`crate::partial`) and gives the coefficient
/// evaluation its expressions: the coefficients' values, named by their fields.
pub fn with_state_parts(
    shape: &Shape,
    arena: &mut crate::sym::Arena,
    varying: &std::collections::BTreeSet<Sym>,
    functions: &mut [Function],
) -> Split {
    let states: Vec<String> = shape.states().map(|s| s.to_string()).collect();
    let parts: Vec<usize> = (0..functions.len())
        .filter(|&i| functions[i].sig.variant == Variant::StatePart)
        .collect();
    let names: Vec<String> = parts.iter().map(|&i| functions[i].sig.name.to_string()).collect();
    let laws: Vec<partial::Law> = parts
        .iter()
        .zip(&names)
        .map(|(&i, name)| {
            let f = &functions[i];
            partial::Law {
                function: name,
                roots: &f.roots,
                root_names: root_names(shape, f, &states),
                named: &f.named,
            }
        })
        .collect();
    let split = partial::evaluate(arena, varying, &laws);
    for (&i, part) in parts.iter().zip(&split.laws) {
        functions[i].reroot(part.roots.clone(), &part.renamed);
    }
    for f in functions.iter_mut().filter(|f| f.sig.kind == Kind::Coefficients) {
        f.roots = split.coefficients.iter().map(|c| c.value).collect();
        f.named = split
            .coefficients
            .iter()
            .map(|c| (c.value, c.name.clone()))
            .collect();
    }
    split
}

/// What a law's roots are called in the names of their coefficients: the
/// recursion's name of the node, else one from the function (`v_f`,
/// `omega_dot`, `dw_ddelta`).
fn root_names(shape: &Shape, f: &Function, states: &[String]) -> Vec<String> {
    let default = |k: usize| -> String {
        match f.sig.kind {
            Kind::Control => shape.input.to_string(),
            Kind::Storage => "w".into(),
            Kind::StorageGradient => format!("dw_d{}", states[k]),
            Kind::Dissipation => "dissipation".into(),
            Kind::Dynamics => format!("{}_dot", states[k]),
            Kind::GradXiStar(m) => format!("dxi_star_{m}_d{}", states[k]),
            _ => f.sig.name.to_string(),
        }
    };
    f.roots
        .iter()
        .enumerate()
        .map(|(k, r)| f.named.get(r).cloned().unwrap_or_else(|| default(k)))
        .collect()
}

pub struct Emitted {
    pub items: TokenStream,
    /// Emitted arithmetic operations, per function.
    pub ops: Vec<(String, usize)>,
}

impl Emitted {
    /// Emitted arithmetic operations in all (the `OPS` of the expansion).
    pub fn total_ops(&self) -> usize {
        self.ops.iter().map(|(_, n)| n).sum()
    }
}

/// The items of the model: its functions printed, in the item templates.
pub fn emit(
    shape: &Shape,
    ir: &Ir,
    syn: &Synthesis,
    coefficients: &[Coefficient],
    functions: &[Function],
) -> Emitted {
    let mut sources = sources(ir, syn);
    for (i, c) in coefficients.iter().enumerate() {
        sources.insert(c.sym, Source::Coefficient(i));
    }
    let ctx = Ctx {
        shape,
        ir,
        syn,
        sources,
        user_names: user_names(shape),
        params_ty: format_ident!("{}Params", shape.name),
        coefficients,
    };
    let mut fns = Vec::new();
    let mut ops = Vec::new();
    for f in functions {
        let (ts, count) = ctx.function(f);
        fns.push(ts);
        ops.push((f.sig.name.to_string(), count));
    }
    let total = ops.iter().map(|(_, c)| c).sum();
    let fields: Vec<(String, String)> = coefficients
        .iter()
        .map(|c| (c.name.clone(), c.doc.clone()))
        .collect();
    Emitted {
        items: items::items(shape, &fns, total, &fields),
        ops,
    }
}

/// The fallback of a rejected declaration: every item of the expansion,
/// from the same templates, with `unreachable!()` function bodies.
pub fn fallback(shape: &Shape) -> TokenStream {
    let fns: Vec<TokenStream> = signatures::signatures(shape)
        .iter()
        .map(|sig| function::stub(shape, sig))
        .collect();
    items::items(shape, &fns, 0, &[])
}

/// What the function bodies read: the shape, the IR, the synthesis, and
/// where each symbol's value comes from.
struct Ctx<'a> {
    shape: &'a Shape,
    ir: &'a Ir,
    syn: &'a Synthesis,
    sources: HashMap<Sym, Source>,
    user_names: Vec<String>,
    params_ty: proc_macro2::Ident,
    coefficients: &'a [Coefficient],
}

/// Every symbol of the IR and the synthesis, by where its value comes from.
fn sources(ir: &Ir, syn: &Synthesis) -> HashMap<Sym, Source> {
    let mut sources = HashMap::new();
    for (i, &s) in ir.syms.states.iter().enumerate() {
        sources.insert(s, Source::State(i));
    }
    for (i, &s) in ir.syms.params.iter().enumerate() {
        sources.insert(s, Source::Param(i));
    }
    sources.insert(ir.syms.input, Source::Input);
    sources.insert(syn.design.d_arg, Source::Disturbance);
    for (i, &s) in ir.syms.interconnections.iter().enumerate() {
        sources.insert(s, Source::Interconnection(i));
    }
    let d = &syn.design;
    sources.insert(d.epsilon, Source::Gain("epsilon", None));
    sources.insert(d.tau, Source::Gain("tau", None));
    sources.insert(d.sum_rho, Source::Gain("sum_rho", None));
    for (m, &c) in d.c.iter().enumerate() {
        sources.insert(c, Source::Gain("c", Some((m, None))));
    }
    for i in 0..ir.kappa {
        for j in i..ir.kappa {
            sources.insert(d.p[i][j], Source::Gain("p", Some((i, Some(j)))));
            sources.insert(d.q[i][j], Source::Gain("q", Some((i, Some(j)))));
        }
    }
    match d.phi {
        PhiSyms::Linear { phi_p } => {
            sources.insert(phi_p, Source::Field("phi_p"));
        }
        PhiSyms::Sin { l, k, lambda_max } => {
            sources.insert(l, Source::Field("phi_l"));
            sources.insert(k, Source::Field("phi_k"));
            sources.insert(lambda_max, Source::Field("lambda_max"));
        }
    }
    sources.insert(d.interconnection_arg, Source::InterconnectionArg);
    sources.insert(d.v0_arg, Source::V0Arg);
    for (i, c) in syn.constants.iter().enumerate() {
        sources.insert(c.sym, Source::Const(i));
    }
    sources
}

/// The user's names, which no generated local may shadow.
fn user_names(shape: &Shape) -> Vec<String> {
    let mut names: Vec<String> = shape.params.iter().map(|p| p.name.to_string()).collect();
    names.extend(shape.states().map(|s| s.to_string()));
    names.push(shape.input.to_string());
    names.extend(shape.disturbance.iter().map(|d| d.to_string()));
    names.extend(shape.interconnections.iter().map(|s| s.to_string()));
    names.extend(shape.coefficients.iter().map(|c| c.to_string()));
    names.push(shape.name.to_string());
    names
}
