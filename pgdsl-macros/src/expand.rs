//! The pipeline, top to bottom:
//! parse → check → lower to symbolic IR → synthesize → partially evaluate →
//! share → emit.
//!
//! Simplification is not a pass of its own: the arena's constructors keep
//! every expression canonical as it is built. Partial evaluation (`partial`)
//! splits every law into parameter-only coefficients, evaluated once by the
//! generated `new`, and a state part; the readable law stays beside it.
//! Sharing inside n-ary sums and products (`share`) runs per emitted
//! function, and common subexpressions are bound by use counts when the
//! emitter prints (`emit::cse`).

use proc_macro2::TokenStream;
use quote::quote_spanned;

use crate::ast::System;
use crate::emit::{self, Emitted, Shape, at};
use crate::{check, fallback, lower, parse, share, synth};

pub fn expand(input: TokenStream) -> TokenStream {
    let system: System = match parse::parse_system(input) {
        Ok(s) => s,
        Err(e) => return e.to_compile_error(),
    };
    let skeleton = fallback::shape_of(&system);
    match compile(system) {
        Ok((shape, emitted)) => with_source(&shape, emitted.items),
        Err(e) => fallback::with_error(&skeleton, e),
    }
}

/// A parsed declaration → its items, or the first stage's errors.
pub fn compile(system: System) -> syn::Result<(Shape, Emitted)> {
    let model = check::check(system)?;
    let mut ir = lower::lower(&model)?;
    let synthesis = synth::synthesize(&mut ir, model.weighting, &model.budget)?;
    if ir.arena.overflowed() {
        return Err(syn::Error::new(
            model.name.span(),
            "the synthesis overflowed exact 128-bit rational arithmetic; please report this model",
        ));
    }
    let shape = Shape::of_model(&model, &ir, &synthesis);
    let mut functions = emit::functions(&shape, &ir, &synthesis);
    // The budget once more on the derived functions, before partial
    // evaluation, sharing and printing spend time on them.
    let estimate = functions
        .iter()
        .filter(|f| f.is_derived())
        .map(|f| f.estimated_ops(&ir.arena))
        .sum();
    model.budget.check_estimate(estimate)?;
    let varying = emit::varying(&ir, &synthesis);
    let split = emit::with_state_parts(&shape, &mut ir.arena, &varying, &mut functions);
    if ir.arena.overflowed() {
        return Err(syn::Error::new(
            model.name.span(),
            "partial evaluation overflowed exact 128-bit rational arithmetic; please report this model",
        ));
    }
    // Sharing runs per function: a pair is worth a node only if it occurs
    // twice in the code that one function executes.
    for f in &mut functions {
        let (roots, renamed) = share::share(&mut ir.arena, &f.roots);
        f.reroot(roots, &renamed);
    }
    let emitted = emit::emit(&shape, &ir, &synthesis, &split.coefficients, &functions);
    if emitted.total_ops() > model.budget.ops {
        return Err(model.budget.over(emitted.total_ops()));
    }
    Ok((shape, emitted))
}

/// The items and, as `SOURCE`, their formatted text.
fn with_source(shape: &Shape, items: TokenStream) -> TokenStream {
    let source = pretty(&items);
    let name = &shape.name;
    let span = at(name.span());
    quote_spanned! {span=>
        #items
        impl #name {
            /// The code above as `pgdsl::backstepping!` generated it, formatted
            /// with prettyplease: pin it with `insta::assert_snapshot!` to review
            /// every change of the synthesis like code.
            pub const SOURCE: &'static str = #source;
        }
    }
}

/// prettyplease-formatted source of generated items.
pub fn pretty(items: &TokenStream) -> String {
    match syn::parse2::<syn::File>(items.clone()) {
        Ok(file) => prettyplease::unparse(&file),
        Err(e) => format!("// the generated items do not parse: {e}\n{items}"),
    }
}
