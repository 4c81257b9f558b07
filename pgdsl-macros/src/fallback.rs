//! When a declaration is rejected, still emit its types with the right
//! shape and `unreachable!()` bodies (thiserror's `fallback.rs`), so the user
//! sees the one real error and not fifty follow-ups where the types are used.

use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use syn::{Ident, Visibility};

use crate::ast::{Item, System};

pub struct Skeleton {
    vis: Visibility,
    name: Ident,
    params: Vec<Ident>,
    coefficients: Vec<Ident>,
    states: usize,
}

impl Skeleton {
    pub fn of(sys: &System) -> Self {
        let mut params = Vec::new();
        let mut coefficients: Vec<Ident> = Vec::new();
        let mut states = 0;
        for item in &sys.items {
            match item {
                Item::Params(_, ps) => params.extend(ps.iter().map(|p| p.name.clone())),
                Item::Z(_, v) | Item::Chain(_, v) => states += v.len(),
                Item::Bound(b) => {
                    for t in &b.terms {
                        if !coefficients.contains(&t.coefficient) {
                            coefficients.push(t.coefficient.clone());
                        }
                    }
                }
                _ => {}
            }
        }
        params.dedup_by(|a, b| a == b);
        Skeleton {
            vis: sys.vis.clone(),
            name: sys.name.clone(),
            params,
            coefficients,
            states,
        }
    }

    pub fn with_error(&self, e: syn::Error) -> TokenStream {
        let err = e.to_compile_error();
        let Skeleton {
            vis,
            name,
            params,
            coefficients,
            states,
        } = self;
        let params_ty = format_ident!("{}Params", name);
        let bounds_ty = format_ident!("{}Bounds", name);
        let mut seen = std::collections::HashSet::new();
        let params: Vec<&Ident> = params.iter().filter(|p| seen.insert(p.to_string())).collect();
        let name_str = name.to_string();
        // Every item and trait impl of a successful expansion, with the same
        // signatures and `unreachable!()` bodies: uses compile, the error stands alone.
        quote! {
            #err
            #[derive(Clone, Debug)]
            #vis struct #name;
            #[derive(Clone, Copy, Debug, PartialEq)]
            #vis struct #params_ty { #(pub #params: f64),* }
            #[derive(Clone, Debug, Default, PartialEq)]
            #vis struct #bounds_ty { #(pub #coefficients: Vec<f64>),* }
            #[allow(unused_variables, clippy::all)]
            impl #name {
                pub const INFO: ::pgdsl::ModelInfo = ::pgdsl::ModelInfo {
                    name: #name_str,
                    states: &[],
                    kappa: 0,
                    r: 0,
                    weighting: ::pgdsl::WeightingKind::Linear,
                    n_d: 0,
                    interconnections: &[],
                };
                pub const SOURCE: &'static str = "";
                pub const OPS: usize = 0;
                pub fn plan(params: &#params_ty, design: &::pgdsl::Design, bounds: &#bounds_ty)
                    -> ::core::result::Result<::pgdsl::Plan, ::pgdsl::DesignError> { unreachable!() }
                pub fn new(params: #params_ty, design: &::pgdsl::Design, solution: &::pgdsl::SubsystemSolution, sum_rho: f64)
                    -> ::core::result::Result<Self, ::pgdsl::DesignError> { unreachable!() }
                pub fn control(&self, x: &[f64; #states]) -> f64 { unreachable!() }
                pub fn storage(&self, x: &[f64; #states]) -> f64 { unreachable!() }
                pub fn output(&self, x: &[f64; #states]) -> f64 { unreachable!() }
                pub fn weighting(&self) -> ::pgdsl::Weighting { unreachable!() }
            }
            #[allow(unused_variables)]
            impl ::pgdsl::Model for #name {
                type Params = #params_ty;
                type Bounds = #bounds_ty;
                const INFO: ::pgdsl::ModelInfo = #name::INFO;
                fn plan(params: &Self::Params, design: &::pgdsl::Design, bounds: &Self::Bounds)
                    -> ::core::result::Result<::pgdsl::Plan, ::pgdsl::DesignError> { unreachable!() }
                fn from_solution(params: Self::Params, design: &::pgdsl::Design, solution: &::pgdsl::SubsystemSolution, sum_rho: f64)
                    -> ::core::result::Result<Self, ::pgdsl::DesignError> { unreachable!() }
            }
            #[allow(unused_variables)]
            impl ::pgdsl::Subsystem for #name {
                fn info(&self) -> &'static ::pgdsl::ModelInfo { unreachable!() }
                fn control(&self, x: &[f64]) -> f64 { unreachable!() }
                fn virtual_control(&self, m: usize, x: &[f64]) -> f64 { unreachable!() }
                fn virtual_control_gradient(&self, m: usize, x: &[f64]) -> Vec<f64> { unreachable!() }
                fn storage(&self, x: &[f64]) -> f64 { unreachable!() }
                fn storage_gradient(&self, x: &[f64]) -> Vec<f64> { unreachable!() }
                fn dissipation_bound(&self, x: &[f64], d: f64, interconnection: f64) -> f64 { unreachable!() }
                fn dynamics(&self, x: &[f64], u: f64, interconnections: &[f64], d: f64) -> Vec<f64> { unreachable!() }
                fn weighting(&self) -> ::pgdsl::Weighting { unreachable!() }
            }
        }
    }
}
