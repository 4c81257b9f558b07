//! Stage 6: the synthesis → Rust items.
//!
//! One model struct (parameters, design values, the weighting constants),
//! a parameter struct, a bound-coefficient struct, the emitted control law
//! and everything a user needs to check it, each documented with the
//! equation it implements; the `pgdsl::Model` and `pgdsl::Subsystem` impls
//! connect it to the runtime's domination step and verification harness.

mod body;
mod cse;
mod names;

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

    let mut named = HashMap::new();
    named.insert(syn.s, "s".to_owned());
    named.insert(syn.v0, "v0".to_owned());
    if matches!(d.phi, PhiSyms::Sin { .. }) {
        named.insert(syn.phi_p, "phi_p".to_owned());
    }
    let r = ir.r;
    for (i, st) in syn.steps.iter().enumerate() {
        let m = i + 1;
        if m <= r {
            named.entry(st.xi_star).or_insert(format!("xi_star_{m}"));
            if let Some(t) = st.xi_tilde {
                named.entry(t).or_insert(format!("xi_tilde_{m}"));
            }
            if let Some(t) = st.theta {
                named.entry(t).or_insert(format!("theta_{m}"));
            }
        }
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

    fn specs(&self) -> Vec<FnSpec> {
        let ir = &*self.ir;
        let syn = self.syn;
        let (kappa, r) = (ir.kappa, ir.r);
        let states: Vec<String> = self
            .model
            .z
            .iter()
            .chain(&self.model.chain)
            .map(|s| s.to_string())
            .collect();
        let mut v = vec![
            FnSpec {
                name: format_ident!("a_matrix"),
                docs: vec!["`A` of the z-block `z' = A z + B [ξ₁ + Δ₀ + k₀ d]` (synthesis.md §1).".into()],
                receiver: Receiver::Params,
                ret: Ret::Matrix(kappa),
                roots: ir.a.iter().flatten().copied().collect(),
            },
            FnSpec {
                name: format_ident!("b_vector"),
                docs: vec!["`B` of the z-block `z' = A z + B [ξ₁ + Δ₀ + k₀ d]` (synthesis.md §1).".into()],
                receiver: Receiver::Params,
                ret: Ret::Array,
                roots: ir.b.clone(),
            },
            FnSpec {
                name: format_ident!("chain_gains"),
                docs: vec!["The chain gains `b_m` of `ξ_m' = f_m + b_m ξ_{m+1} + Δ_m + h_m d`, m = 1…r; the design needs them nonzero.".into()],
                receiver: Receiver::Params,
                ret: Ret::Array,
                roots: ir.gain.clone(),
            },
            FnSpec {
                name: format_ident!("output_row"),
                docs: vec!["`C` of the to-be-controlled output `y = C z` (eq. (35)/(65)).".into()],
                receiver: Receiver::Params,
                ret: Ret::Array,
                roots: ir.output.clone(),
            },
        ];
        for m in 1..=r {
            let st = &syn.steps[m - 1];
            let target = &states[kappa + m - 1];
            let docs = if m == 1 {
                vec![
                    format!("Virtual control ξ₁*, the reference for `{target}`, eq. (42)/(72):"),
                    String::new(),
                    "`ξ₁* = −[ε s + φ'(V0) s (k₀²/(2τ) + ½ Σρ Σ_{Δ₀} g²)]`, `s = BᵀPz`, `V0 = zᵀPz`.".into(),
                ]
            } else {
                vec![
                    format!("Virtual control ξ_{m}*, the reference for `{target}`, eq. (49)/(79):"),
                    String::new(),
                    format!(
                        "`b_{p} ξ_{m}* = −c_{p} ξ̃_{p} − X_{p} − f_{p} + ϑ_{p} − ½ ξ̃_{p} Σρ Σ_ℓ κ²_{{{p},ℓ}} − ξ̃_{p} (κᵈ_{p})²/(2τ)`.",
                        p = m - 1
                    ),
                ]
            };
            v.push(FnSpec {
                name: format_ident!("xi_star_{}", m),
                docs,
                receiver: Receiver::State,
                ret: Ret::Scalar,
                roots: vec![st.xi_star],
            });
            let wrt: Vec<String> = states[..kappa + m - 1].iter().map(|s| format!("`{s}`")).collect();
            v.push(FnSpec {
                name: format_ident!("grad_xi_star_{}", m),
                docs: vec![
                    format!(
                        "∂ξ_{m}*/∂x_{m}, the partial derivatives with respect to {} —",
                        wrt.join(", ")
                    ),
                    format!(
                        "what step {} needs for ϑ_{m} = (∂ξ_{m}*/∂x_{m})·F_{m} and the κ coefficients.",
                        m + 1
                    ),
                ],
                receiver: Receiver::State,
                ret: Ret::Array,
                roots: st.grad.clone(),
            });
        }
        v.push(FnSpec {
            name: format_ident!("control"),
            docs: vec![
                format!("The control `{}`, eq. (49)/(84): the last step of the recursion,", self.model.input),
                format!("`b_{r} u = −c_{r} ξ̃_{r} − X_{r} − f_{r} + ϑ_{r} − ½ ξ̃_{r} Σρ Σ_ℓ κ²_{{{r},ℓ}} − ξ̃_{r} (κᵈ_{r})²/(2τ)`."),
                String::new(),
                "Uses only this subsystem's state: the controller is decentralized.".into(),
            ],
            receiver: Receiver::State,
            ret: Ret::Scalar,
            roots: vec![syn.control()],
        });
        v.push(FnSpec {
            name: format_ident!("storage"),
            docs: vec!["Storage function `W = φ(V0) + Σ_m ξ̃_m²`, eqs. (44), (51), (85).".into()],
            receiver: Receiver::State,
            ret: Ret::Scalar,
            roots: vec![syn.storage],
        });
        v.push(FnSpec {
            name: format_ident!("storage_gradient"),
            docs: vec!["∂W/∂x of [`Self::storage`].".into()],
            receiver: Receiver::State,
            ret: Ret::Array,
            roots: syn.storage_grad.clone(),
        });
        v.push(FnSpec {
            name: format_ident!("dissipation_bound"),
            docs: vec![
                "Right-hand side of the dissipation inequality (50)/(83):".into(),
                String::new(),
                "`W' ≤ −φ'(V0) zᵀQz − 2 Σ_m c_m ξ̃_m² + n^d τ d² + I`,".into(),
                String::new(),
                "where `I = Σ_s n_s Σ_j ρ_j⁻¹ β_{s,j}(z_j)²` is the interconnection residue".into(),
                "(`pgdsl::verify` computes it from all subsystems' states).".into(),
            ],
            receiver: Receiver::Dissipation,
            ret: Ret::Scalar,
            roots: vec![syn.dissipation],
        });
        let mut dyn_docs = vec![
            "The declared model `x' = F(x) + b u + G Δ + E d`, with the interconnection terms and the disturbance as inputs:".into(),
            String::new(),
        ];
        for (eq, name) in self.model.equations.iter().zip(&states) {
            let doc = doc_text(&eq.attrs);
            dyn_docs.push(if doc.is_empty() {
                format!("- `{name}'`")
            } else {
                format!("- `{name}'`: {doc}")
            });
        }
        v.push(FnSpec {
            name: format_ident!("dynamics"),
            docs: dyn_docs,
            receiver: Receiver::Dynamics,
            ret: Ret::Array,
            roots: ir.rhs.clone(),
        });
        for &(ord, e) in &syn.phi_helpers {
            let (name, docs) = match ord {
                0 => (
                    format_ident!("phi"),
                    vec![
                        "The K∞ weighting `φ(V0) = l V0 + K λmax G(V0/λmax)`, `G(x) = ∫₀ˣ ϖ(√t) dt`:".into(),
                        "`Cin(2√x)` by its series up to `x = π²/4`, then `G(π²/4) + ln(4x/π²)`.".into(),
                    ],
                ),
                1 => (
                    format_ident!("phi_d1"),
                    vec![
                        "`φ'(V0) = l + K ϖ(η)`, `η = √(V0/λmax(P))`, eq. (90), with ϖ of (87):".into(),
                        "`sin²η/η²` (by its series below η = 1), then `1/η²` beyond π/2.".into(),
                    ],
                ),
                k => (
                    format_ident!("phi_d{}", k),
                    vec![format!(
                        "φ^({k})(V0), the derivative of φ^({}) the recursion needs (differentiated piecewise).",
                        k - 1
                    )],
                ),
            };
            v.push(FnSpec {
                name,
                docs,
                receiver: Receiver::Weighting,
                ret: Ret::Scalar,
                roots: vec![e],
            });
        }
        v
    }

    /// A function: signature, the preamble that binds the symbols it uses, the body.
    fn function(&mut self, spec: &FnSpec, named: &HashMap<Id, String>) -> (TokenStream, usize) {
        let arena = &self.ir.arena;
        let n = self.n();
        let mut names = Names::new(self.user_names.iter().cloned());
        let used: BTreeSet<Sym> = reachable_syms(arena, &spec.roots);
        let mut locals: HashMap<Sym, Ident> = HashMap::new();
        let mut pre: Vec<TokenStream> = Vec::new();
        let x = names.fresh("x");
        let inter = if spec.receiver == Receiver::Dynamics {
            names.fresh("interconnections")
        } else {
            format_ident!("interconnections")
        };
        let inter_arg = if spec.receiver == Receiver::Dissipation {
            names.fresh("interconnection")
        } else {
            format_ident!("interconnection")
        };
        let v0 = if spec.receiver == Receiver::Weighting {
            names.fresh("v0")
        } else {
            format_ident!("v0")
        };

        // States.
        let state_names: Vec<&Ident> = self.model.z.iter().chain(&self.model.chain).collect();
        if used
            .iter()
            .any(|s| matches!(self.sources.get(s), Some(Source::State(_))))
        {
            let pats: Vec<TokenStream> = state_names
                .iter()
                .enumerate()
                .map(|(i, id)| {
                    let s = self.ir.syms.states[i];
                    if used.contains(&s) {
                        let id = names.user(id);
                        locals.insert(s, id.clone());
                        quote! { #id }
                    } else {
                        quote! { _ }
                    }
                })
                .collect();
            pre.push(quote! { let [#(#pats),*] = *#x; });
        }
        // Parameters.
        let used_params: Vec<(usize, Sym)> = self
            .ir
            .syms
            .params
            .iter()
            .enumerate()
            .filter(|(_, s)| used.contains(s))
            .map(|(i, s)| (i, *s))
            .collect();
        if !used_params.is_empty() {
            let ty = &self.params_ty;
            let fields: Vec<Ident> = used_params
                .iter()
                .map(|&(i, s)| {
                    let id = names.user(&self.model.params[i].name);
                    locals.insert(s, id.clone());
                    id
                })
                .collect();
            let rest = if used_params.len() < self.ir.syms.params.len() {
                quote! { , .. }
            } else {
                quote! {}
            };
            let src = if spec.receiver == Receiver::Params {
                quote! { *params }
            } else {
                quote! { self.params }
            };
            pre.push(quote! { let #ty { #(#fields),* #rest } = #src; });
        }
        // Interconnection values.
        if used
            .iter()
            .any(|s| matches!(self.sources.get(s), Some(Source::Interconnection(_))))
        {
            let pats: Vec<TokenStream> = self
                .ir
                .syms
                .interconnections
                .iter()
                .enumerate()
                .map(|(i, &s)| {
                    if used.contains(&s) {
                        let id = names.user(&self.model.interconnections[i]);
                        locals.insert(s, id.clone());
                        quote! { #id }
                    } else {
                        quote! { _ }
                    }
                })
                .collect();
            pre.push(quote! { let [#(#pats),*] = *#inter; });
        }
        // Design values and arguments.
        let input = names.user(&self.model.input);
        let dist = match &self.model.disturbance {
            Some(d) => names.user(d),
            None => names.fresh("d"),
        };
        for &s in &used {
            match self.sources.get(&s).copied() {
                Some(Source::Gain(field, idx)) => {
                    let local = names.fresh(arena.sym_name(s));
                    let f = format_ident!("{}", field);
                    let access = match idx {
                        None => quote! { self.gains.#f },
                        Some((i, None)) => {
                            let i = lit(i);
                            quote! { self.gains.#f[#i] }
                        }
                        Some((i, Some(j))) => {
                            let (i, j) = (lit(i), lit(j));
                            quote! { self.gains.#f[#i][#j] }
                        }
                    };
                    pre.push(quote! { let #local = #access; });
                    locals.insert(s, local);
                }
                Some(Source::Field(field)) => {
                    let local = names.fresh(field);
                    let f = format_ident!("{}", field);
                    pre.push(quote! { let #local = self.#f; });
                    locals.insert(s, local);
                }
                Some(Source::Input) => {
                    locals.insert(s, input.clone());
                }
                Some(Source::Disturbance) => {
                    locals.insert(s, dist.clone());
                }
                Some(Source::InterconnectionArg) => {
                    locals.insert(s, inter_arg.clone());
                }
                Some(Source::V0Arg) => {
                    locals.insert(s, v0.clone());
                }
                Some(Source::State(_) | Source::Param(_) | Source::Interconnection(_)) => {}
                None => panic!("symbol `{}` has no source", arena.sym_name(s)),
            }
        }

        let rank: HashMap<Sym, u8> = self
            .sources
            .iter()
            .map(|(&s, src)| {
                let r = match src {
                    Source::Param(_) => 0,
                    Source::Gain(..) | Source::Field(_) => 1,
                    _ => 2,
                };
                (s, r)
            })
            .collect();
        let body = Printer::new(arena, &locals, &rank, named, names).body(&spec.roots);
        let stmts = &body.stmts;
        let roots = &body.roots;
        let (ret_ty, value) = match spec.ret {
            Ret::Scalar => (quote! { f64 }, quote! { #(#roots)* }),
            Ret::Array => {
                let len = lit(spec.roots.len());
                (quote! { [f64; #len] }, quote! { [#(#roots),*] })
            }
            Ret::Matrix(k) => {
                let rows: Vec<TokenStream> = roots.chunks(k).map(|row| quote! { [#(#row),*] }).collect();
                let k = lit(k);
                (quote! { [[f64; #k]; #k] }, quote! { [#(#rows),*] })
            }
        };
        let name = &spec.name;
        let docs = spec.docs.iter().map(|d| {
            let d = format!(" {d}");
            quote! { #[doc = #d] }
        });
        let underscore = |used: bool, id: &Ident| {
            if used {
                id.clone()
            } else {
                format_ident!("_{}", id)
            }
        };
        let uses =
            |pred: &dyn Fn(&Source) -> bool| used.iter().any(|s| self.sources.get(s).is_some_and(pred));
        let n = lit(n);
        let sig = match spec.receiver {
            Receiver::State => quote! { (&self, #x: &[f64; #n]) },
            Receiver::Dynamics => {
                let l = lit(self.ir.syms.interconnections.len());
                let u = underscore(uses(&|s| *s == Source::Input), &input);
                let d = underscore(uses(&|s| *s == Source::Disturbance), &dist);
                let i = underscore(uses(&|s| matches!(s, Source::Interconnection(_))), &inter);
                quote! { (&self, #x: &[f64; #n], #u: f64, #i: &[f64; #l], #d: f64) }
            }
            Receiver::Dissipation => {
                let d = underscore(uses(&|s| *s == Source::Disturbance), &dist);
                quote! { (&self, #x: &[f64; #n], #d: f64, #inter_arg: f64) }
            }
            Receiver::Weighting => quote! { (&self, #v0: f64) },
            Receiver::Params => {
                let ty = &self.params_ty;
                quote! { (params: &#ty) }
            }
        };
        let allow = if stmts.len() > 40 {
            quote! { #[allow(clippy::too_many_lines)] }
        } else {
            quote! {}
        };
        let ts = quote! {
            #(#docs)*
            #allow
            #[must_use]
            pub fn #name #sig -> #ret_ty {
                #(#pre)*
                #(#stmts)*
                #value
            }
        };
        (ts, body.ops)
    }

    fn items(&mut self) -> Emitted {
        // Sharing (stage 5) runs per function: a pair is worth a node only if it
        // occurs twice in the code that one function executes.
        let mut fns = Vec::new();
        let mut ops = Vec::new();
        for mut spec in self.specs() {
            let (roots, renamed) = crate::share::share(&mut self.ir.arena, &spec.roots);
            spec.roots = roots;
            let named: HashMap<Id, String> = self
                .named
                .iter()
                .map(|(id, name)| (renamed.get(id).copied().unwrap_or(*id), name.clone()))
                .collect();
            let (ts, count) = self.function(&spec, &named);
            fns.push(ts);
            ops.push((spec.name.to_string(), count));
        }
        let model = self.model;
        let ir = &*self.ir;
        let syn = self.syn;
        let name = &model.name;
        let vis = &model.vis;
        let params_ty = &self.params_ty;
        let bounds_ty = format_ident!("{}Bounds", name);
        let (kappa_n, r_n) = (ir.kappa, ir.r);
        let (kappa, r, n) = (lit(kappa_n), lit(r_n), lit(kappa_n + r_n));
        let n_inter = lit(ir.syms.interconnections.len());

        let total_ops: usize = ops.iter().map(|(_, c)| c).sum();

        // Structs.
        let user_docs: Vec<&syn::Attribute> = model.attrs.iter().collect();
        let weighting_name = match model.weighting {
            WeightingKind::Linear => "linear (φ' constant)",
            WeightingKind::Sin => "nonlinear, φ' = l + K ϖ(η(V0)) (eq. (90))",
        };
        let summary = format!(
            " Generated by `pgdsl::backstepping!`: κ = {kappa_n} z states, chain length r = {r_n}; weighting {weighting_name}; n^d = {} disturbance splits.",
            syn.n_d
        );
        let param_fields = model.params.iter().map(|p| {
            let attrs = &p.attrs;
            let id = &p.name;
            quote! { #(#attrs)* pub #id: f64 }
        });
        let coef_fields = model.coefficients.iter().map(|c| {
            let uses: Vec<String> = model
                .bounds
                .iter()
                .flat_map(|b| b.terms.iter().map(move |t| (b, t)))
                .filter(|(_, t)| t.coefficient == *c)
                .map(|(b, t)| match t.kind {
                    TermKind::Sin => format!("`|sin {}[j]|` in the bound of `{}`", t.state, b.symbol),
                    TermKind::Linear => format!("`|{}[j]|` in the bound of `{}`", t.state, b.symbol),
                })
                .collect();
            let doc = format!(
                " Coefficient of {}; entry `j` belongs to subsystem `j`.",
                uses.join(" and ")
            );
            quote! { #[doc = #doc] pub #c: Vec<f64> }
        });
        let weighting_fields = match syn.design.phi {
            PhiSyms::Linear { .. } => quote! {
                /// The constant slope φ' of the linear weighting, from the domination step (eq. (54)).
                pub phi_p: f64,
            },
            PhiSyms::Sin { .. } => quote! {
                /// `l` of `φ' = l + K ϖ(η)`.
                pub phi_l: f64,
                /// `K` of `φ' = l + K ϖ(η)`, from the domination step (eq. (90)).
                pub phi_k: f64,
                /// λmax(P), for `η = √(V0/λmax)` (eq. (88)).
                pub lambda_max: f64,
            },
        };
        let (weighting_ctor, weighting_init, weighting_get) = match syn.design.phi {
            PhiSyms::Linear { .. } => (
                quote! { let phi_p = ::pgdsl::__private::linear_weighting(&Self::INFO, &solution.weighting)?; },
                quote! { phi_p },
                quote! { ::pgdsl::Weighting::Linear { phi_p: self.phi_p } },
            ),
            PhiSyms::Sin { .. } => (
                quote! { let (phi_l, phi_k, lambda_max) = ::pgdsl::__private::sin_weighting(&Self::INFO, &solution.weighting)?; },
                quote! { phi_l, phi_k, lambda_max },
                quote! { ::pgdsl::Weighting::Sin { l: self.phi_l, k: self.phi_k, lambda_max: self.lambda_max } },
            ),
        };

        // Static model information for the runtime.
        let state_strs: Vec<String> = model
            .z
            .iter()
            .chain(&model.chain)
            .map(|s| s.to_string())
            .collect();
        let weighting_kind = match model.weighting {
            WeightingKind::Linear => quote! { ::pgdsl::WeightingKind::Linear },
            WeightingKind::Sin => quote! { ::pgdsl::WeightingKind::Sin },
        };
        let n_d = lit(syn.n_d);
        let inter_infos = model.bounds.iter().enumerate().map(|(s, b)| {
            let sname = b.symbol.to_string();
            let level = lit(ir.level[s]);
            let splits = lit(syn.splits[s]);
            let terms = b.terms.iter().map(|t| {
                let coef = t.coefficient.to_string();
                let kind = match t.kind {
                    TermKind::Sin => quote! { ::pgdsl::TermKind::Sin },
                    TermKind::Linear => quote! { ::pgdsl::TermKind::Linear },
                };
                let coord = lit(model.z.iter().position(|z| *z == t.state).expect("checked: a z state"));
                quote! { ::pgdsl::TermInfo { coefficient: #coef, kind: #kind, coordinate: #coord } }
            });
            quote! {
                ::pgdsl::InterconnectionInfo { name: #sname, level: #level, splits: #splits, terms: &[#(#terms),*] }
            }
        });
        let name_str = name.to_string();
        let out_name = model
            .output
            .name
            .as_ref()
            .map_or("y".to_owned(), |n| n.to_string());
        let out_docs = doc_text(&model.output.attrs);
        let output_doc = format!(
            " The output `{out_name} = C z`{}",
            if out_docs.is_empty() {
                ".".to_owned()
            } else {
                format!(": {out_docs}")
            }
        );
        let params_doc = format!(
            " Parameters of [`{name_str}`]: runtime values (the structure is fixed at compile time)."
        );
        let bounds_doc = format!(
            " Interconnection bound coefficients of [`{name_str}`]: `|Δ| ≤ Σ_j (…)`, one entry per subsystem `j`."
        );
        let coef_lookup = model.coefficients.iter().map(|c| {
            let s = c.to_string();
            quote! { (#s, bounds.#c.as_slice()) }
        });
        let splits_lits = syn.splits.iter().map(|s| Literal::usize_unsuffixed(*s));
        let ops_lit = Literal::usize_unsuffixed(total_ops);
        let xi_arms = (1..=r_n).map(|m| {
            let f = format_ident!("xi_star_{}", m);
            let m = lit(m);
            quote! { #m => self.#f(x), }
        });
        let grad_arms = (1..=r_n).map(|m| {
            let f = format_ident!("grad_xi_star_{}", m);
            let m = lit(m);
            quote! { #m => self.#f(x).to_vec(), }
        });
        let r1 = lit(r_n + 1);

        let items = quote! {
            #(#user_docs)*
            #[doc = ""]
            #[doc = #summary]
            #[derive(Clone, Debug)]
            #vis struct #name {
                /// Model parameters.
                pub params: #params_ty,
                /// Riccati solution, `Q`, the design constants and Σρ.
                pub gains: ::pgdsl::Gains<#kappa, #r>,
                #weighting_fields
            }

            #[doc = #params_doc]
            #[derive(Clone, Copy, Debug, PartialEq)]
            #vis struct #params_ty {
                #(#param_fields),*
            }

            #[doc = #bounds_doc]
            #[derive(Clone, Debug, Default, PartialEq)]
            #vis struct #bounds_ty {
                #(#coef_fields),*
            }

            impl #name {
                /// Structure of the model, for the runtime (domination step, verification).
                pub const INFO: ::pgdsl::ModelInfo = ::pgdsl::ModelInfo {
                    name: #name_str,
                    states: &[#(#state_strs),*],
                    kappa: #kappa,
                    r: #r,
                    weighting: #weighting_kind,
                    n_d: #n_d,
                    interconnections: &[#(#inter_infos),*],
                };
                /// Young splits `n_s` of each interconnection bound, in declaration order.
                pub const SPLITS: [usize; #n_inter] = [#(#splits_lits),*];
                /// Arithmetic operations in the emitted code (all functions).
                pub const OPS: usize = #ops_lit;

                /// The design plan of one subsystem: checks the parameters and the
                /// design constants and evaluates `A`, `B`, `C` and the chain gains.
                pub fn plan(
                    params: &#params_ty,
                    design: &::pgdsl::Design,
                    bounds: &#bounds_ty,
                ) -> ::core::result::Result<::pgdsl::Plan, ::pgdsl::DesignError> {
                    ::pgdsl::__private::plan(
                        &Self::INFO,
                        &Self::a_matrix(params).concat(),
                        &Self::b_vector(params),
                        &Self::chain_gains(params),
                        &Self::output_row(params),
                        design,
                        &[#(#coef_lookup),*],
                    )
                }

                /// The controller of one subsystem from its solved design (see [`::pgdsl::interconnect`]).
                pub fn new(
                    params: #params_ty,
                    design: &::pgdsl::Design,
                    solution: &::pgdsl::SubsystemSolution,
                    sum_rho: f64,
                ) -> ::core::result::Result<Self, ::pgdsl::DesignError> {
                    ::pgdsl::__private::check_chain_gains(&Self::INFO, &Self::chain_gains(&params))?;
                    let gains = ::pgdsl::__private::gains(&Self::INFO, design, solution, sum_rho)?;
                    #weighting_ctor
                    Ok(Self { params, gains, #weighting_init })
                }

                /// The weighting function φ of this subsystem.
                #[must_use]
                pub fn weighting(&self) -> ::pgdsl::Weighting {
                    #weighting_get
                }

                #[doc = #output_doc]
                #[must_use]
                pub fn output(&self, x: &[f64; #n]) -> f64 {
                    let c = Self::output_row(&self.params);
                    c.iter().zip(x.iter()).map(|(c, x)| c * x).sum()
                }

                #(#fns)*
            }

            impl ::pgdsl::Model for #name {
                type Params = #params_ty;
                type Bounds = #bounds_ty;
                const INFO: ::pgdsl::ModelInfo = #name::INFO;

                fn plan(
                    params: &Self::Params,
                    design: &::pgdsl::Design,
                    bounds: &Self::Bounds,
                ) -> ::core::result::Result<::pgdsl::Plan, ::pgdsl::DesignError> {
                    #name::plan(params, design, bounds)
                }

                fn from_solution(
                    params: Self::Params,
                    design: &::pgdsl::Design,
                    solution: &::pgdsl::SubsystemSolution,
                    sum_rho: f64,
                ) -> ::core::result::Result<Self, ::pgdsl::DesignError> {
                    #name::new(params, design, solution, sum_rho)
                }
            }

            impl ::pgdsl::Subsystem for #name {
                fn info(&self) -> &'static ::pgdsl::ModelInfo {
                    &<Self as ::pgdsl::Model>::INFO
                }
                fn control(&self, x: &[f64]) -> f64 {
                    #name::control(self, ::pgdsl::__private::state(x))
                }
                fn virtual_control(&self, m: usize, x: &[f64]) -> f64 {
                    let x = ::pgdsl::__private::state(x);
                    match m {
                        #(#xi_arms)*
                        #r1 => #name::control(self, x),
                        _ => panic!("virtual control index {m} outside 1..={}", #r1),
                    }
                }
                fn virtual_control_gradient(&self, m: usize, x: &[f64]) -> Vec<f64> {
                    let x = ::pgdsl::__private::state(x);
                    match m {
                        #(#grad_arms)*
                        _ => panic!("virtual control gradient index {m} outside 1..={}", #r),
                    }
                }
                fn storage(&self, x: &[f64]) -> f64 {
                    #name::storage(self, ::pgdsl::__private::state(x))
                }
                fn storage_gradient(&self, x: &[f64]) -> Vec<f64> {
                    #name::storage_gradient(self, ::pgdsl::__private::state(x)).to_vec()
                }
                fn dissipation_bound(&self, x: &[f64], d: f64, interconnection: f64) -> f64 {
                    #name::dissipation_bound(self, ::pgdsl::__private::state(x), d, interconnection)
                }
                fn dynamics(&self, x: &[f64], u: f64, interconnections: &[f64], d: f64) -> Vec<f64> {
                    #name::dynamics(
                        self,
                        ::pgdsl::__private::state(x),
                        u,
                        ::pgdsl::__private::state(interconnections),
                        d,
                    )
                    .to_vec()
                }
                fn weighting(&self) -> ::pgdsl::Weighting {
                    #name::weighting(self)
                }
            }
        };
        Emitted { items, ops }
    }
}
