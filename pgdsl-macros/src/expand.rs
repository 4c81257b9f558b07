//! The pipeline, top to bottom:
//! parse → check → lower to symbolic IR → synthesize → share/CSE → emit.
//!
//! Simplification is not a pass of its own: the arena's constructors keep
//! every expression canonical as it is built. Sharing inside n-ary sums and
//! products (`share`) runs per emitted function, and common subexpressions
//! are bound by use counts when the emitter prints (`emit::cse`).

use proc_macro2::{Group, Span, TokenStream, TokenTree};
use quote::quote;

use crate::{check, emit, fallback, lower, synth};

pub fn expand(input: TokenStream) -> TokenStream {
    let system: crate::ast::System = match syn::parse2(input) {
        Ok(s) => s,
        Err(e) => return e.to_compile_error(),
    };
    let skeleton = fallback::Skeleton::of(&system);
    let model = match check::check(system) {
        Ok(m) => m,
        Err(e) => return skeleton.with_error(e),
    };
    let mut ir = match lower::lower(&model) {
        Ok(ir) => ir,
        Err(e) => return skeleton.with_error(e),
    };
    let synthesis = synth::synthesize(&mut ir, model.weighting);
    if ir.arena.overflowed() {
        let e = syn::Error::new(
            model.name.span(),
            "the synthesis overflowed exact 128-bit rational arithmetic; please report this model",
        );
        return skeleton.with_error(e);
    }
    let emitted = emit::emit(&model, &mut ir, &synthesis);
    let source = pretty(&emitted.items);
    let items = &emitted.items;
    let name = &model.name;
    let out = quote! {
        #items
        impl #name {
            /// The code above as `pgdsl::backstepping!` generated it, formatted
            /// with prettyplease: pin it with `insta::assert_snapshot!` to review
            /// every change of the synthesis like code.
            pub const SOURCE: &'static str = #source;
        }
    };
    respan(out, Span::call_site().located_at(name.span()))
}

/// Gives every token call-site hygiene at one single-token location (the
/// system's name). `Span::call_site()` alone covers the whole invocation,
/// which misleads span-based lints (clippy's `possible_missing_comma` sees a
/// line break between every operand and its operator).
fn respan(ts: TokenStream, span: Span) -> TokenStream {
    ts.into_iter()
        .map(|tt| match tt {
            TokenTree::Group(g) => {
                let mut ng = Group::new(g.delimiter(), respan(g.stream(), span));
                ng.set_span(span);
                TokenTree::Group(ng)
            }
            mut other => {
                other.set_span(span);
                other
            }
        })
        .collect()
}

/// prettyplease-formatted source of generated items.
pub fn pretty(items: &TokenStream) -> String {
    match syn::parse2::<syn::File>(items.clone()) {
        Ok(file) => prettyplease::unparse(&file),
        Err(e) => format!("// the generated items do not parse: {e}\n{items}"),
    }
}
