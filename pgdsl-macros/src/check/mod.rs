//! Stage 2: name resolution and structural checks on the syntax tree.
//!
//! Everything that can be said about the user's declaration without
//! algebra is said here, with a span on the offending token: duplicate or
//! undeclared names, missing or repeated equations, a chain state used
//! before its level, bounds on non-z states. The algebraic checks (linearity,
//! nonzero gains) follow in `lower`.
//!
//! One file per kind of check, in the order they run: the declarations
//! themselves (`declarations`), the names they introduce (`names`), the
//! equations (`equations`), the interconnections and their bounds
//! (`interconnections`), the output and the weighting (`output`). Errors of a
//! phase are collected; a phase whose successors read its result stops the
//! stage (`Errors::finish`).

pub mod budget;
mod declarations;
mod equations;
mod interconnections;
mod names;
mod output;
mod suggest;

use std::collections::BTreeMap;

use syn::{Attribute, Ident, Visibility};

use crate::ast::*;
use crate::errors::Errors;
pub use budget::Budget;
pub use declarations::paper_attribute;
pub use suggest::nearest;

/// What a name in the declaration stands for.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Role {
    Param(usize),
    /// State `z_{i+1}` of the z-block.
    Z(usize),
    /// Chain state `ξ_{m+1}`.
    Chain(usize),
    Input,
    Disturbance,
    /// Interconnection term `Δ_s`.
    Interconnection(usize),
    /// A bound coefficient family, indexed by subsystem.
    Coefficient(usize),
}

impl Role {
    /// What the name is, with its article: "`v_f` is the input".
    fn noun(self) -> &'static str {
        match self {
            Role::Param(_) => "a parameter",
            Role::Z(_) => "a z state",
            Role::Chain(_) => "a chain state",
            Role::Input => "the input",
            Role::Disturbance => "the disturbance",
            Role::Interconnection(_) => "an interconnection",
            Role::Coefficient(_) => "a bound coefficient",
        }
    }
}

/// Which equations of the paper the generated documentation cites: the
/// paper's own loops (declared with `#[paper(excitation)]` or
/// `#[paper(steam_valve)]` on the system) cite its numbered equations;
/// every other model cites the general recursion, docs/theory.md §2.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Cite {
    Theory,
    /// Section 4.1, eqs. (33)–(54).
    Excitation,
    /// Section 4.2, eqs. (63)–(90).
    SteamValve,
}

/// A checked declaration: every list in state order, every name resolved.
pub struct Model {
    /// The system's attributes, `#[paper(…)]` removed (it is the DSL's own).
    pub attrs: Vec<Attribute>,
    pub cite: Cite,
    pub vis: Visibility,
    pub name: Ident,
    pub params: Vec<Param>,
    pub z: Vec<Ident>,
    pub chain: Vec<Ident>,
    pub input: Ident,
    pub disturbance: Option<Ident>,
    pub interconnections: Vec<Ident>,
    /// Bound coefficient families, in order of first appearance.
    pub coefficients: Vec<Ident>,
    /// One equation per state: z-block first, then the chain.
    pub equations: Vec<Equation>,
    /// One bound per interconnection, in declaration order.
    pub bounds: Vec<Bound>,
    pub output: Output,
    pub weighting: WeightingKind,
    pub roles: BTreeMap<String, Role>,
    /// The most operations the expansion may emit.
    pub budget: Budget,
}

impl Model {
    pub fn kappa(&self) -> usize {
        self.z.len()
    }

    pub fn r(&self) -> usize {
        self.chain.len()
    }
}

/// Largest z-block the runtime Riccati solver supports.
pub const MAX_KAPPA: usize = 6;

/// The built-in names of expressions.
pub const CONSTANTS: &[&str] = &["pi"];
pub const FUNCTIONS: &[&str] = &["sin", "cos", "sqrt", "exp", "ln", "abs"];

/// The checks in order; each phase that a later one reads stops the stage
/// on its own errors.
pub fn check(sys: System) -> syn::Result<Model> {
    let System {
        attrs,
        vis,
        name,
        items,
    } = sys;
    let mut errs = Errors::new();
    let (attrs, cite) = declarations::paper_attribute(attrs, &mut errs);
    let Some(mut decls) = declarations::collect(&name, items, &mut errs) else {
        return Err(errs.finish().unwrap_err());
    };
    let names::Names { roles, coefficients } = names::resolve(&decls, &mut errs);
    errs.finish()?;

    let mut errs = Errors::new();
    let declared_equations = std::mem::take(&mut decls.equations);
    let declared_bounds = std::mem::take(&mut decls.bounds);
    let scope = equations::Scope::new(&decls, &roles);
    let slots = equations::assign(&scope, declared_equations, &mut errs);
    // The checks below read the equations: stop here if one is missing.
    errs.finish()?;
    let equations: Vec<Equation> = slots.into_iter().map(|e| e.expect("checked above")).collect();

    let mut errs = Errors::new();
    equations::check_symbols(&scope, &equations, &mut errs);
    equations::check_disturbance_used(decls.disturbance.as_ref(), &equations, &mut errs);
    interconnections::check_uses(&scope, &decls.interconnections, &equations, &mut errs);
    let bounds = interconnections::assign_bounds(&scope, &decls.interconnections, declared_bounds, &mut errs);
    output::check_output(&decls.output, &roles, &mut errs);
    let weighting = output::choose_weighting(decls.weighting, &bounds, &mut errs);
    errs.finish()?;

    let declarations::Declarations {
        params,
        z,
        chain,
        input,
        disturbance,
        interconnections,
        output,
        budget,
        ..
    } = decls;
    Ok(Model {
        attrs,
        cite,
        vis,
        name,
        params,
        z,
        chain,
        input,
        disturbance,
        interconnections,
        coefficients,
        equations,
        bounds: bounds.into_iter().map(|b| b.expect("checked above")).collect(),
        output,
        weighting,
        roles,
        budget,
    })
}
