//! Stage 6: the synthesis → Rust items.
//!
//! One model struct (parameters, design values, the weighting constants),
//! a parameter struct, a bound-coefficient struct, the emitted control law
//! and everything a user needs to check it, each documented with the
//! equation it implements; the `pgdsl::Model` and `pgdsl::Subsystem` impls
//! connect it to the runtime's domination step and verification harness.

mod body;
mod cse;
mod function;
mod items;
mod names;
mod specs;

use std::collections::{BTreeSet, HashMap};

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::ast::{TermKind, WeightingKind};
use crate::check::Model;
use crate::lower::Ir;
use crate::sym::{Id, Sym};
use crate::synth::{PhiSyms, Synthesis};
use body::{Printer, reachable_syms};
use names::Names;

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
}

/// How a function receives its data.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Receiver {
    /// `&self, x: &[f64; N]`
    State,
    /// `&self, x, u, interconnections, d` — the model's right-hand side.
    Dynamics,
    /// `&self, x, d, interconnection`
    Dissipation,
    /// `&self, v0: f64`
    Weighting,
    /// `params: &Params` (an associated function)
    Params,
}

#[derive(Clone, Copy)]
enum Ret {
    Scalar,
    Array,
    Matrix(usize),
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

struct FnSpec {
    name: Ident,
    docs: Vec<String>,
    receiver: Receiver,
    ret: Ret,
    roots: Vec<Id>,
}

pub struct Emitted {
    pub items: TokenStream,
    #[cfg_attr(not(test), allow(dead_code))]
    /// Emitted arithmetic operations, per function and in all.
    pub ops: Vec<(String, usize)>,
}

struct Ctx<'a> {
    model: &'a Model,
    ir: &'a mut Ir,
    syn: &'a Synthesis,
    sources: HashMap<Sym, Source>,
    named: HashMap<Id, String>,
    user_names: Vec<String>,
    params_ty: Ident,
}

pub fn emit(model: &Model, ir: &mut Ir, syn: &Synthesis) -> Emitted {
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

    let states: Vec<String> = model
        .z
        .iter()
        .chain(&model.chain)
        .map(|s| s.to_string())
        .collect();
    let inters: Vec<String> = model.interconnections.iter().map(|s| s.to_string()).collect();
    let mut named = HashMap::new();
    for (id, name) in syn.names(&states, &inters) {
        named.entry(id).or_insert(name);
    }
    let mut user_names: Vec<String> = model.roles.keys().cloned().collect();
    user_names.push(model.name.to_string());
    let params_ty = format_ident!("{}Params", model.name);
    let mut ctx = Ctx {
        model,
        ir,
        syn,
        sources,
        named,
        user_names,
        params_ty,
    };
    ctx.items()
}

impl Ctx<'_> {
    fn n(&self) -> usize {
        self.ir.kappa + self.ir.r
    }
}
