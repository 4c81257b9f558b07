//! One emitted function: signature, the preamble binding the symbols it uses, the body.

use super::*;

impl Ctx<'_> {
    /// A function: signature, the preamble that binds the symbols it uses, the body.
    pub(super) fn function(&mut self, spec: &FnSpec, named: &HashMap<Id, String>) -> (TokenStream, usize) {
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
}
