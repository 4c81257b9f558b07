//! The `backstepping!` DSL: a lower-triangular interconnected subsystem in,
//! its decentralized robust backstepping controller out, as plain Rust.
//!
//! The pipeline (see `expand`) works on `proc_macro2` only; this file is the
//! one place that touches `proc_macro`, so every stage is unit-testable.

mod ast;
mod check;
mod emit;
mod errors;
mod expand;
mod fallback;
mod kw;
mod lower;
mod parse;
mod partial;
mod share;
mod sym;
mod synth;

// The models of `systems` as macro input; `benches/expansion.rs` includes it by path.
#[cfg(test)]
mod models;
#[cfg(test)]
mod tests;

use proc_macro::TokenStream;

/// Declares one subsystem of the class of docs/theory.md §1 and emits its
/// controller. See the `pgdsl` crate documentation for the syntax. The
/// attribute `#[paper(excitation)]` or `#[paper(steam_valve)]` on the system
/// marks one of the paper's two loops: its generated documentation then
/// cites the paper's equation numbers, where any other model cites the
/// general recursion (docs/theory.md §1, §2).
///
/// A parameter may be constrained, `params { h > 0, damping >= 0 }`; the
/// generated `plan` checks each constraint and returns
/// `DesignError::ParamConstraint` naming the parameter and its value.
///
/// Limits, each a spanned compile error: expressions nest at most
/// 256 levels (`(…)`, `|…|`, calls, unary `-` and `^` each open one; sums
/// and products are flat, whatever their length), and the expansion emits
/// at most 100,000 arithmetic operations unless the declaration raises the
/// budget with `budget = N;` (checked during the recursion, so a runaway
/// chain stops early).
///
/// Drifts must be defined and smooth at the origin of the states: a
/// division by, a negative or fractional power of, or a logarithm of an
/// expression that is zero there is refused at its operator, as is a chain
/// drift with a constant term, unless the equation says why it is safe,
/// `#[origin_safe("…")]` (see `lower/origin.rs`).
#[proc_macro]
pub fn backstepping(input: TokenStream) -> TokenStream {
    expand::expand(input.into()).into()
}
