//! The item templates: the structs, the model's inherent impl (static
//! information, the design glue, the emitted functions) and the runtime's
//! trait impls. Both the expansion and the fallback fill them.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote, quote_spanned};

use super::shape::Shape;
use super::{at, lit, respan};
use crate::ast::{TermKind, WeightingKind};

/// Every item of a model with these functions (`fns`, already printed).
/// `coefficients` are the fields of the coefficient struct, `(name, doc)`.
pub(super) fn items(
    shape: &Shape,
    fns: &[TokenStream],
    ops: usize,
    coefficients: &[(String, String)],
) -> TokenStream {
    let structs = super::structs::structs(shape, coefficients);
    let inherent = inherent_impl(shape, fns, ops);
    let traits = super::traits::trait_impls(shape);
    quote! { #structs #inherent #traits }
}

/// `impl Model { INFO, SPLITS, OPS, plan, new, weighting, output, fns… }`.
fn inherent_impl(shape: &Shape, fns: &[TokenStream], ops: usize) -> TokenStream {
    let span = at(shape.name.span());
    let name = &shape.name;
    let info = info_consts(shape, ops);
    let glue = design_glue(shape);
    let head = respan(quote! { impl #name }, span);
    quote_spanned! {span=>
        #head {
            #info
            #glue
            #(#fns)*
        }
    }
}

/// `INFO` (the structure, for the runtime), `SPLITS` and `OPS`.
fn info_consts(shape: &Shape, ops: usize) -> TokenStream {
    let name_str = shape.name.to_string();
    let states: Vec<String> = shape.states().map(|s| s.to_string()).collect();
    let (kappa, r) = (lit(shape.kappa()), lit(shape.r()));
    let weighting = match shape.weighting {
        WeightingKind::Linear => quote! { ::pgdsl::WeightingKind::Linear },
        WeightingKind::Sin => quote! { ::pgdsl::WeightingKind::Sin },
    };
    let n_d = lit(shape.n_d);
    let inters = shape.bounds.iter().enumerate().map(|(s, b)| {
        let sname = b.symbol.to_string();
        let level = lit(shape.levels.get(s).copied().unwrap_or(0));
        let splits = lit(shape.splits.get(s).copied().unwrap_or(0));
        let terms = b.terms.iter().map(|(coef, kind, coord, _)| {
            let coef = coef.to_string();
            let kind = match kind {
                TermKind::Sin => quote! { ::pgdsl::TermKind::Sin },
                TermKind::Linear => quote! { ::pgdsl::TermKind::Linear },
            };
            let coord = lit(*coord);
            quote! { ::pgdsl::TermInfo { coefficient: #coef, kind: #kind, coordinate: #coord } }
        });
        quote! {
            ::pgdsl::InterconnectionInfo { name: #sname, level: #level, splits: #splits, terms: &[#(#terms),*] }
        }
    });
    let n_inter = lit(shape.interconnections.len());
    let splits = (0..shape.interconnections.len()).map(|s| lit(shape.splits.get(s).copied().unwrap_or(0)));
    let ops = Literal::usize_unsuffixed(ops);
    respan(
        quote! {
            /// Structure of the model, for the runtime (domination step, verification).
            pub const INFO: ::pgdsl::ModelInfo = ::pgdsl::ModelInfo {
                name: #name_str,
                states: &[#(#states),*],
                kappa: #kappa,
                r: #r,
                weighting: #weighting,
                n_d: #n_d,
                interconnections: &[#(#inters),*],
            };
            /// Young splits `n_s` of each interconnection bound, in declaration order.
            pub const SPLITS: [usize; #n_inter] = [#(#splits),*];
            /// Arithmetic operations in the emitted code (all functions).
            pub const OPS: usize = #ops;
        },
        at(shape.name.span()),
    )
}

/// `plan`, `new`, `weighting` and `output`: the glue between the emitted
/// functions and the runtime's design step (no algebra of the model's own).
fn design_glue(shape: &Shape) -> TokenStream {
    let name = &shape.name;
    let params_ty = format_ident!("{}Params", name);
    let bounds_ty = format_ident!("{}Bounds", name);
    let n = lit(shape.n());
    let coef_lookup = shape.coefficients.iter().map(|c| {
        let s = c.to_string();
        quote! { (#s, bounds.#c.as_slice()) }
    });
    let (weighting_ctor, weighting_init, weighting_get) = match shape.weighting {
        WeightingKind::Linear => (
            quote! { let phi_p = ::pgdsl::__private::linear_weighting(&Self::INFO, &solution.weighting)?; },
            quote! { phi_p },
            quote! { ::pgdsl::Weighting::Linear { phi_p: self.phi_p } },
        ),
        WeightingKind::Sin => (
            quote! { let (phi_l, phi_k, lambda_max) = ::pgdsl::__private::sin_weighting(&Self::INFO, &solution.weighting)?; },
            quote! { phi_l, phi_k, lambda_max },
            quote! { ::pgdsl::Weighting::Sin { l: self.phi_l, k: self.phi_k, lambda_max: self.lambda_max } },
        ),
    };
    // Declared constraints (`h > 0`), checked first; none are emitted for a
    // model that declares none.
    let param_checks = shape.params.iter().filter_map(|p| {
        let c = p.constraint?;
        let (field, name, op) = (&p.name, p.name.to_string(), c.op);
        let bound = proc_macro2::Literal::f64_unsuffixed(c.bound.to_f64());
        Some(quote! { ::pgdsl::__private::check_param(&Self::INFO, #name, params.#field, #op, #bound)?; })
    });
    let out_docs = if shape.output_docs.is_empty() {
        ".".to_owned()
    } else {
        format!(": {}", shape.output_docs)
    };
    let output_doc = format!(" The output `{} = C z`{out_docs}", shape.output_name);
    respan(
        quote! {
            /// The design plan of one subsystem: checks the parameters and the
            /// design constants and evaluates `A`, `B`, `C` and the chain gains.
            pub fn plan(
                params: &#params_ty,
                design: &::pgdsl::Design,
                bounds: &#bounds_ty,
            ) -> ::core::result::Result<::pgdsl::Plan, ::pgdsl::DesignError> {
                #(#param_checks)*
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
                let coefficients = Self::evaluate_coefficients(&params, &gains, #weighting_init);
                Ok(Self { params, gains, #weighting_init, coefficients })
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
        },
        at(shape.name.span()),
    )
}
