//! `pgdsl::Model` and `pgdsl::Subsystem` for the model: the runtime's view,
//! every method forwarding to the inherent one.

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use super::shape::Shape;
use super::{at, lit, respan};

pub(super) fn trait_impls(shape: &Shape) -> TokenStream {
    let name = &shape.name;
    let params_ty = format_ident!("{}Params", name);
    let bounds_ty = format_ident!("{}Bounds", name);
    let (n, r, r1) = (lit(shape.n()), lit(shape.r()), lit(shape.r() + 1));
    let xi_arms = (1..=shape.r()).map(|m| {
        let f = format_ident!("xi_star_{}", m);
        let m = lit(m);
        quote! { #m => self.#f(x), }
    });
    let grad_arms = (1..=shape.r()).map(|m| {
        let f = format_ident!("grad_xi_star_{}", m);
        let m = lit(m);
        quote! { #m => self.#f(x).to_vec(), }
    });
    respan(
        quote! {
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
                    let x: &[f64; #n] = ::pgdsl::__private::state(x);
                    match m {
                        #(#xi_arms)*
                        #r1 => #name::control(self, x),
                        _ => panic!("virtual control index {m} outside 1..={}", #r1),
                    }
                }
                fn virtual_control_gradient(&self, m: usize, x: &[f64]) -> Vec<f64> {
                    let x: &[f64; #n] = ::pgdsl::__private::state(x);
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
        },
        at(shape.name.span()),
    )
}
