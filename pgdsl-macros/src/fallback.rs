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
        quote! {
            #err
            #vis struct #name;
            #[derive(Clone, Copy, Debug, PartialEq)]
            #vis struct #params_ty { #(pub #params: f64),* }
            #[derive(Clone, Debug, Default, PartialEq)]
            #vis struct #bounds_ty { #(pub #coefficients: Vec<f64>),* }
            impl #name {
                pub fn control(&self, _x: &[f64; #states]) -> f64 {
                    unreachable!()
                }
            }
        }
    }
}
