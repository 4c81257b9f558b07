//! When a declaration is rejected, still emit its items with the right
//! shape and `unreachable!()` bodies (thiserror's `fallback.rs`), so the user
//! sees the one real error and not fifty follow-ups where the items are used.
//!
//! The items come from the same templates as a successful expansion
//! (`emit::fallback`); only their [`Shape`] is read off the raw syntax tree,
//! as well as it can be: names deduplicated, counts as declared, the
//! weighting the bounds call for, and the φ helpers a chain of this length
//! needs (φ, φ', …, φ^(r+1)).

use proc_macro2::{Span, TokenStream};
use quote::quote_spanned;
use syn::Ident;

use crate::ast::{Item, Param, System, TermKind, WeightingKind};
use crate::emit::{Shape, at, shape::BoundShape};
use crate::errors::Errors;

/// The shape of the items a declaration asks for, read off its syntax tree.
pub fn shape_of(sys: &System) -> Shape {
    let (attrs, cite) = crate::check::paper_attribute(sys.attrs.clone(), &mut Errors::new());
    let mut shape = Shape {
        attrs,
        vis: sys.vis.clone(),
        name: sys.name.clone(),
        cite,
        params: Vec::new(),
        coefficients: Vec::new(),
        z: Vec::new(),
        chain: Vec::new(),
        input: Ident::new("u", sys.name.span()),
        disturbance: None,
        interconnections: Vec::new(),
        bounds: Vec::new(),
        equation_docs: Vec::new(),
        equation_spans: Vec::new(),
        output_name: "y".to_owned(),
        output_docs: String::new(),
        weighting: WeightingKind::Linear,
        n_d: 0,
        splits: Vec::new(),
        levels: Vec::new(),
        phi_orders: Vec::new(),
    };
    let mut declared_weighting = None;
    for item in &sys.items {
        read_item(&mut shape, item, &mut declared_weighting);
    }
    dedup(&mut shape.z);
    dedup(&mut shape.chain);
    shape.equation_docs = vec![String::new(); shape.n()];
    shape.equation_spans = vec![sys.name.span(); shape.n()];
    shape.splits = vec![0; shape.interconnections.len()];
    shape.levels = vec![0; shape.interconnections.len()];
    let any_linear = shape
        .bounds
        .iter()
        .flat_map(|b| &b.terms)
        .any(|t| t.1 == TermKind::Linear);
    shape.weighting = match declared_weighting {
        _ if any_linear => WeightingKind::Linear,
        Some(k) => k,
        None if shape.bounds.is_empty() => WeightingKind::Linear,
        None => WeightingKind::Sin,
    };
    if shape.weighting == WeightingKind::Sin {
        shape.phi_orders = (0..=shape.r() as u8 + 1).collect();
    }
    shape
}

/// One declaration's contribution to the shape (the first of each kind).
fn read_item(shape: &mut Shape, item: &Item, weighting: &mut Option<WeightingKind>) {
    match item {
        Item::Params(_, ps) => {
            for p in ps {
                if !shape.params.iter().any(|q: &Param| q.name == p.name) {
                    shape.params.push(p.clone());
                }
            }
        }
        Item::Z(_, v) if shape.z.is_empty() => shape.z = v.clone(),
        Item::Chain(_, v) if shape.chain.is_empty() => shape.chain = v.clone(),
        Item::Input(_, i) => shape.input = i.clone(),
        Item::Disturbance(_, d) => shape.disturbance = Some(d.clone()),
        Item::Interconnection(_, v) if shape.interconnections.is_empty() => {
            shape.interconnections = v.clone();
            dedup(&mut shape.interconnections);
        }
        Item::Bound(b) => {
            for t in &b.terms {
                if !shape.coefficients.contains(&t.coefficient) {
                    shape.coefficients.push(t.coefficient.clone());
                }
            }
            let terms = b
                .terms
                .iter()
                .map(|t| {
                    let coord = shape.z.iter().position(|z| *z == t.state).unwrap_or(0);
                    (t.coefficient.clone(), t.kind, coord, t.state.clone())
                })
                .collect();
            shape.bounds.push(BoundShape {
                symbol: b.symbol.clone(),
                terms,
            });
        }
        Item::Weighting(_, k) => *weighting = Some(*k),
        _ => {}
    }
}

fn dedup(v: &mut Vec<Ident>) {
    let mut seen = Vec::new();
    v.retain(|i| {
        let new = !seen.contains(i);
        seen.push(i.clone());
        new
    });
}

/// The error, then the fallback items.
pub fn with_error(shape: &Shape, e: syn::Error) -> TokenStream {
    let err = e.to_compile_error();
    let items = crate::emit::fallback(shape);
    let name = &shape.name;
    let span: Span = at(name.span());
    quote_spanned! {span=>
        #err
        #items
        impl #name {
            /// The expansion of a rejected declaration is its fallback: no source.
            pub const SOURCE: &'static str = "";
        }
    }
}
