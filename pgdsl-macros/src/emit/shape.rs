//! The shape of the emitted items: every name, count and piece of
//! documentation the item templates need, and nothing of the algebra. The
//! real expansion takes it from the checked model and the synthesis; the
//! fallback (`crate::fallback`) from the raw syntax tree, so that both emit
//! the same items from the same templates.

use proc_macro2::Span;
use syn::{Attribute, Ident, Visibility};

use crate::ast::{Param, TermKind, WeightingKind};
use crate::check::{Cite, Model};
use crate::lower::Ir;
use crate::synth::Synthesis;

pub struct Shape {
    pub attrs: Vec<Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    pub cite: Cite,
    pub params: Vec<Param>,
    /// Bound coefficient families, in order of first appearance.
    pub coefficients: Vec<Ident>,
    pub z: Vec<Ident>,
    pub chain: Vec<Ident>,
    pub input: Ident,
    pub disturbance: Option<Ident>,
    pub interconnections: Vec<Ident>,
    /// One bound per interconnection.
    pub bounds: Vec<BoundShape>,
    /// The doc text of each state's equation, state order.
    pub equation_docs: Vec<String>,
    /// Where each state's equation is declared (its `d/dt x`).
    pub equation_spans: Vec<Span>,
    pub output_name: String,
    pub output_docs: String,
    pub weighting: WeightingKind,
    /// Young splits of the disturbance, and of each interconnection bound.
    pub n_d: usize,
    pub splits: Vec<usize>,
    /// Level of each interconnection (0: z-block).
    pub levels: Vec<usize>,
    /// The orders `k` of the emitted helpers `φ^(k)`.
    pub phi_orders: Vec<u8>,
}

pub struct BoundShape {
    pub symbol: Ident,
    /// `(coefficient, kind, z coordinate, z state)` of each term.
    pub terms: Vec<(Ident, TermKind, usize, Ident)>,
}

impl Shape {
    pub fn kappa(&self) -> usize {
        self.z.len()
    }

    pub fn r(&self) -> usize {
        self.chain.len()
    }

    pub fn n(&self) -> usize {
        self.kappa() + self.r()
    }

    pub fn states(&self) -> impl Iterator<Item = &Ident> {
        self.z.iter().chain(&self.chain)
    }

    pub fn of_model(model: &Model, ir: &Ir, syn: &Synthesis) -> Self {
        let bounds = model
            .bounds
            .iter()
            .map(|b| BoundShape {
                symbol: b.symbol.clone(),
                terms: b
                    .terms
                    .iter()
                    .map(|t| {
                        let coord = model
                            .z
                            .iter()
                            .position(|z| *z == t.state)
                            .expect("checked: a z state");
                        (t.coefficient.clone(), t.kind, coord, t.state.clone())
                    })
                    .collect(),
            })
            .collect();
        Shape {
            attrs: model.attrs.clone(),
            vis: model.vis.clone(),
            name: model.name.clone(),
            cite: model.cite,
            params: model.params.clone(),
            coefficients: model.coefficients.clone(),
            z: model.z.clone(),
            chain: model.chain.clone(),
            input: model.input.clone(),
            disturbance: model.disturbance.clone(),
            interconnections: model.interconnections.clone(),
            bounds,
            equation_docs: model
                .equations
                .iter()
                .map(|e| super::doc_text(&e.attrs))
                .collect(),
            equation_spans: model.equations.iter().map(|e| e.state.span()).collect(),
            output_name: model
                .output
                .name
                .as_ref()
                .map_or("y".to_owned(), |n| n.to_string()),
            output_docs: super::doc_text(&model.output.attrs),
            weighting: model.weighting,
            n_d: syn.n_d,
            splits: syn.splits.clone(),
            levels: ir.level.clone(),
            phi_orders: syn.phi_helpers.iter().map(|&(k, _)| k).collect(),
        }
    }
}
