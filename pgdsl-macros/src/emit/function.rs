//! One emitted function: its header (from the [`Signature`]), the preamble
//! binding the symbols it uses, the body. [`stub`] is the same header with
//! an `unreachable!()` body, for the fallback.

use std::collections::{BTreeSet, HashMap};

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote, quote_spanned};

use super::body::{Printer, reachable_syms};
use super::names::Names;
use super::shape::Shape;
use super::signatures::{Kind, Receiver, Ret, Signature, Variant};
use super::{Ctx, Function, Source, at, lit, respan};
use crate::sym::Sym;

/// The argument names of a function, and which of them its body reads:
/// an unused one is spelled `_x`, so the signature stays the same.
struct Args {
    x: Ident,
    input: Ident,
    inters: Ident,
    dist: Ident,
    inter_arg: Ident,
    v0: Ident,
    params: Ident,
    gains: Ident,
    /// The weighting constants, arguments of `evaluate_coefficients`.
    fields: Vec<(&'static str, Ident)>,
}

/// Which arguments a body reads.
#[derive(Default)]
struct Used {
    x: bool,
    input: bool,
    inters: bool,
    dist: bool,
    inter_arg: bool,
    v0: bool,
    params: bool,
    gains: bool,
    /// The weighting constants read (`phi_p`, …), for `Receiver::Design`.
    fields: BTreeSet<&'static str>,
}

impl Used {
    fn of(syms: &BTreeSet<Sym>, sources: &HashMap<Sym, Source>) -> Self {
        let mut u = Used::default();
        for src in syms.iter().filter_map(|s| sources.get(s)) {
            match src {
                Source::State(_) => u.x = true,
                Source::Input => u.input = true,
                Source::Interconnection(_) => u.inters = true,
                Source::Disturbance => u.dist = true,
                Source::InterconnectionArg => u.inter_arg = true,
                Source::V0Arg => u.v0 = true,
                Source::Param(_) => u.params = true,
                Source::Gain(..) => u.gains = true,
                Source::Field(f) => {
                    u.fields.insert(f);
                }
                Source::Const(_) | Source::Coefficient(_) => {}
            }
        }
        u
    }
}

fn underscore(used: bool, id: &Ident) -> Ident {
    if used {
        id.clone()
    } else {
        format_ident!("_{}", id)
    }
}

/// `pub fn name(args) -> ret`, with its docs and attributes.
fn header(shape: &Shape, sig: &Signature, args: &Args, used: &Used, long: bool) -> TokenStream {
    let n = lit(shape.n());
    let x = underscore(used.x, &args.x);
    let params = match sig.receiver {
        Receiver::State => quote! { (&self, #x: &[f64; #n]) },
        Receiver::Dynamics => {
            let l = lit(shape.interconnections.len());
            let u = underscore(used.input, &args.input);
            let d = underscore(used.dist, &args.dist);
            let i = underscore(used.inters, &args.inters);
            quote! { (&self, #x: &[f64; #n], #u: f64, #i: &[f64; #l], #d: f64) }
        }
        Receiver::Dissipation => {
            let d = underscore(used.dist, &args.dist);
            let i = underscore(used.inter_arg, &args.inter_arg);
            quote! { (&self, #x: &[f64; #n], #d: f64, #i: f64) }
        }
        Receiver::Weighting => {
            let v0 = underscore(used.v0, &args.v0);
            quote! { (&self, #v0: f64) }
        }
        Receiver::Params => {
            let ty = format_ident!("{}Params", shape.name);
            let p = underscore(used.params, &args.params);
            quote! { (#p: &#ty) }
        }
        Receiver::Design => {
            let ty = format_ident!("{}Params", shape.name);
            let p = underscore(used.params, &args.params);
            let g = underscore(used.gains, &args.gains);
            let (kappa, r) = (lit(shape.kappa()), lit(shape.r()));
            let fields = args.fields.iter().map(|(f, id)| {
                let id = underscore(used.fields.contains(f), id);
                quote! { , #id: f64 }
            });
            quote! { (#p: &#ty, #g: &::pgdsl::Gains<#kappa, #r> #(#fields)*) }
        }
    };
    let ret = match sig.ret {
        Ret::Scalar => quote! { f64 },
        Ret::Array(len) => {
            let len = lit(len);
            quote! { [f64; #len] }
        }
        Ret::Matrix(k) => {
            let k = lit(k);
            quote! { [[f64; #k]; #k] }
        }
        Ret::Coefficients => {
            let ty = format_ident!("{}Coefficients", shape.name);
            quote! { #ty }
        }
    };
    let name = &sig.name;
    let docs = sig.docs.iter().map(|d| {
        let d = format!(" {d}");
        quote! { #[doc = #d] }
    });
    let allow = long.then(|| quote! { #[allow(clippy::too_many_lines)] });
    quote! {
        #(#docs)*
        #allow
        #[must_use]
        pub fn #name #params -> #ret
    }
}

/// The weighting constants of the model struct, by field name: the
/// arguments of `evaluate_coefficients`.
pub(super) fn weighting_fields(shape: &Shape) -> Vec<&'static str> {
    match shape.weighting {
        crate::ast::WeightingKind::Linear => vec!["phi_p"],
        crate::ast::WeightingKind::Sin => vec!["phi_l", "phi_k", "lambda_max"],
    }
}

/// The header of `sig` with an `unreachable!()` body.
pub(super) fn stub(shape: &Shape, sig: &Signature) -> TokenStream {
    let args = Args {
        x: format_ident!("x"),
        input: format_ident!("u"),
        inters: format_ident!("interconnections"),
        dist: format_ident!("d"),
        inter_arg: format_ident!("interconnection"),
        v0: format_ident!("v0"),
        params: format_ident!("params"),
        gains: format_ident!("gains"),
        fields: weighting_fields(shape)
            .into_iter()
            .map(|f| (f, format_ident!("{}", f)))
            .collect(),
    };
    let head = header(shape, sig, &args, &Used::default(), false);
    respan(quote! { #head { unreachable!() } }, at(sig.span))
}

impl Ctx<'_> {
    /// A function: header, the preamble that binds the symbols it uses, the body.
    pub(super) fn function(&self, f: &Function) -> (TokenStream, usize) {
        let sig = &f.sig;
        let arena = &self.ir.arena;
        let mut names = Names::new(self.user_names.iter().cloned());
        let args = self.args(&mut names, sig.receiver);
        let used: BTreeSet<Sym> = reachable_syms(arena, &f.roots);
        let mut locals: HashMap<Sym, Ident> = HashMap::new();
        let mut pre = Vec::new();
        pre.extend(self.bind_states(&used, &args, &mut names, &mut locals));
        pre.extend(self.bind_params(&used, sig.receiver, &mut names, &mut locals));
        pre.extend(self.bind_interconnections(&used, &args, &mut names, &mut locals));
        pre.extend(self.bind_design(&used, sig.receiver, &args, &mut names, &mut locals));
        pre.extend(self.bind_coefficients(&used, &mut names, &mut locals));

        let rank = self.rank();
        let calls = match sig.variant {
            Variant::Readable => "_readable",
            _ => "",
        };
        let body = Printer::new(arena, &locals, &rank, &f.named, names, calls).body(&f.roots);
        let span = at(sig.span);
        let value = self.value(sig, body.roots);
        let head = header(
            self.shape,
            sig,
            &args,
            &Used::of(&used, &self.sources),
            body.stmts.len() > 40,
        );
        let head = respan(head, span);
        let pre = respan(quote! { #(#pre)* }, span);
        let stmts = &body.stmts;
        let stmts = respan(quote! { #(#stmts)* }, span);
        let ts = quote_spanned! {span=>
            #head {
                #pre
                #stmts
                #value
            }
        };
        (ts, body.ops)
    }

    /// The returned value; each row of `dynamics` at its equation's line.
    fn value(&self, sig: &Signature, roots: Vec<TokenStream>) -> TokenStream {
        let span = at(sig.span);
        let roots: Vec<TokenStream> = match sig.kind {
            Kind::Dynamics => roots
                .into_iter()
                .zip(&self.shape.equation_spans)
                .map(|(r, &s)| respan(r, at(s)))
                .collect(),
            _ => roots.into_iter().map(|r| respan(r, span)).collect(),
        };
        match sig.ret {
            Ret::Coefficients => {
                let ty = format_ident!("{}Coefficients", self.shape.name);
                // `field` alone where the value is the local of that name.
                let fields = self.coefficients.iter().zip(roots).map(|(c, root)| {
                    let field = format_ident!("{}", c.name);
                    if root.to_string() == c.name {
                        quote_spanned! {span=> #field }
                    } else {
                        quote_spanned! {span=> #field: #root }
                    }
                });
                quote_spanned! {span=> #ty { #(#fields),* } }
            }
            Ret::Scalar => quote_spanned! {span=> #(#roots)* },
            Ret::Array(_) => quote_spanned! {span=> [#(#roots),*] },
            Ret::Matrix(k) => {
                let rows = roots.chunks(k).map(|row| quote_spanned! {span=> [#(#row),*] });
                quote_spanned! {span=> [#(#rows),*] }
            }
        }
    }

    /// The argument names, reserved so that no local shadows them.
    fn args(&self, names: &mut Names, receiver: Receiver) -> Args {
        let fresh_if = |names: &mut Names, cond: bool, name: &str| {
            if cond {
                names.fresh(name)
            } else {
                format_ident!("{}", name)
            }
        };
        let x = names.fresh("x");
        let inters = fresh_if(names, receiver == Receiver::Dynamics, "interconnections");
        let inter_arg = fresh_if(names, receiver == Receiver::Dissipation, "interconnection");
        let v0 = fresh_if(names, receiver == Receiver::Weighting, "v0");
        let input = names.user(&self.shape.input);
        let dist = match &self.shape.disturbance {
            Some(d) => names.user(d),
            None => names.fresh("d"),
        };
        Args {
            x,
            input,
            inters,
            dist,
            inter_arg,
            v0,
            params: format_ident!("params"),
            gains: format_ident!("gains"),
            fields: weighting_fields(self.shape)
                .into_iter()
                .map(|f| {
                    let id = fresh_if(names, receiver == Receiver::Design, f);
                    (f, id)
                })
                .collect(),
        }
    }

    /// `let [delta, omega, _] = *x;`
    fn bind_states(
        &self,
        used: &BTreeSet<Sym>,
        args: &Args,
        names: &mut Names,
        locals: &mut HashMap<Sym, Ident>,
    ) -> Option<TokenStream> {
        let syms = &self.ir.syms.states;
        if !syms.iter().any(|s| used.contains(s)) {
            return None;
        }
        let pats = self.shape.states().zip(syms).map(|(id, s)| {
            if used.contains(s) {
                let id = names.user(id);
                locals.insert(*s, id.clone());
                quote! { #id }
            } else {
                quote! { _ }
            }
        });
        let pats: Vec<TokenStream> = pats.collect();
        let x = &args.x;
        Some(quote! { let [#(#pats),*] = *#x; })
    }

    /// `let ModelParams { h, omega0, .. } = self.params;`
    fn bind_params(
        &self,
        used: &BTreeSet<Sym>,
        receiver: Receiver,
        names: &mut Names,
        locals: &mut HashMap<Sym, Ident>,
    ) -> Option<TokenStream> {
        let all = &self.ir.syms.params;
        let fields: Vec<Ident> = all
            .iter()
            .enumerate()
            .filter(|(_, s)| used.contains(s))
            .map(|(i, &s)| {
                let id = names.user(&self.shape.params[i].name);
                locals.insert(s, id.clone());
                id
            })
            .collect();
        if fields.is_empty() {
            return None;
        }
        let rest = (fields.len() < all.len()).then(|| quote! { , .. });
        let src = match receiver {
            Receiver::Params | Receiver::Design => quote! { *params },
            _ => quote! { self.params },
        };
        let ty = &self.params_ty;
        Some(quote! { let #ty { #(#fields),* #rest } = #src; })
    }

    /// `let [gamma] = *interconnections;`
    fn bind_interconnections(
        &self,
        used: &BTreeSet<Sym>,
        args: &Args,
        names: &mut Names,
        locals: &mut HashMap<Sym, Ident>,
    ) -> Option<TokenStream> {
        let syms = &self.ir.syms.interconnections;
        if !syms.iter().any(|s| used.contains(s)) {
            return None;
        }
        let pats: Vec<TokenStream> = syms
            .iter()
            .enumerate()
            .map(|(i, s)| {
                if used.contains(s) {
                    let id = names.user(&self.shape.interconnections[i]);
                    locals.insert(*s, id.clone());
                    quote! { #id }
                } else {
                    quote! { _ }
                }
            })
            .collect();
        let inters = &args.inters;
        Some(quote! { let [#(#pats),*] = *#inters; })
    }

    /// Design values (`let tau = self.gains.tau;`), weighting fields,
    /// expansion-time constants and the scalar arguments.
    fn bind_design(
        &self,
        used: &BTreeSet<Sym>,
        receiver: Receiver,
        args: &Args,
        names: &mut Names,
        locals: &mut HashMap<Sym, Ident>,
    ) -> Vec<TokenStream> {
        let arena = &self.ir.arena;
        let gains = match receiver {
            Receiver::Design => quote! { gains },
            _ => quote! { self.gains },
        };
        let mut pre = Vec::new();
        for &s in used {
            let local = match self.sources.get(&s).copied() {
                Some(Source::Gain(field, idx)) => {
                    let local = names.fresh(arena.sym_name(s));
                    let f = format_ident!("{}", field);
                    let access = match idx {
                        None => quote! { #gains.#f },
                        Some((i, None)) => {
                            let i = lit(i);
                            quote! { #gains.#f[#i] }
                        }
                        Some((i, Some(j))) => {
                            let (i, j) = (lit(i), lit(j));
                            quote! { #gains.#f[#i][#j] }
                        }
                    };
                    pre.push(quote! { let #local = #access; });
                    local
                }
                // `evaluate_coefficients` has the weighting constants as arguments.
                Some(Source::Field(field)) if receiver == Receiver::Design => args
                    .fields
                    .iter()
                    .find(|(f, _)| *f == field)
                    .map(|(_, id)| id.clone())
                    .expect("a weighting constant of the model"),
                Some(Source::Field(field)) => {
                    let local = names.fresh(field);
                    let f = format_ident!("{}", field);
                    pre.push(quote! { let #local = self.#f; });
                    local
                }
                Some(Source::Const(i)) => {
                    let c = &self.syn.constants[i];
                    let local = names.fresh(c.name);
                    let doc = format!(" {}", c.doc);
                    let value = super::body::float(c.value);
                    pre.push(quote! { #[doc = #doc] const #local: f64 = #value; });
                    local
                }
                Some(Source::Input) => args.input.clone(),
                Some(Source::Disturbance) => args.dist.clone(),
                Some(Source::InterconnectionArg) => args.inter_arg.clone(),
                Some(Source::V0Arg) => args.v0.clone(),
                Some(
                    Source::State(_) | Source::Param(_) | Source::Interconnection(_) | Source::Coefficient(_),
                ) => continue,
                None => panic!("symbol `{}` has no source", arena.sym_name(s)),
            };
            locals.insert(s, local);
        }
        pre
    }

    /// `let ModelCoefficients { v_f_delta, .. } = self.coefficients;`
    fn bind_coefficients(
        &self,
        used: &BTreeSet<Sym>,
        names: &mut Names,
        locals: &mut HashMap<Sym, Ident>,
    ) -> Option<TokenStream> {
        let mut fields = Vec::new();
        for &s in used {
            let Some(Source::Coefficient(i)) = self.sources.get(&s).copied() else {
                continue;
            };
            let field = format_ident!("{}", self.coefficients[i].name);
            let local = names.fresh(&self.coefficients[i].name);
            fields.push(if local == field {
                quote! { #field }
            } else {
                quote! { #field: #local }
            });
            locals.insert(s, local);
        }
        if fields.is_empty() {
            return None;
        }
        let rest = (fields.len() < self.coefficients.len()).then(|| quote! { , .. });
        let ty = format_ident!("{}Coefficients", self.shape.name);
        Some(quote! { let #ty { #(#fields),* #rest } = self.coefficients; })
    }

    /// Display rank of a symbol in products: parameters, then design
    /// values, then states (`damping * omega` reads like the paper).
    fn rank(&self) -> HashMap<Sym, u8> {
        self.sources
            .iter()
            .map(|(&s, src)| {
                let r = match src {
                    Source::Param(_) => 0,
                    Source::Gain(..) | Source::Field(_) | Source::Const(_) | Source::Coefficient(_) => 1,
                    _ => 2,
                };
                (s, r)
            })
            .collect()
    }
}
