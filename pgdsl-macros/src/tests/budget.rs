//! The expansion budget (issue 12, item 6): a declaration over it is a
//! spanned error stating the count, `budget = N;` raises it, and a runaway
//! chain stops during the recursion instead of after minutes.

use std::time::Instant;

use proc_macro2::TokenStream;
use quote::quote;

use super::growth_variant;
use super::limits::first_error;
use crate::check::budget::{DEFAULT_OPS, ESTIMATE_SLACK};
use crate::models::model_invocations;

/// (the budget's estimate before sharing, emitted operations) of a declaration.
fn estimate_and_ops(input: TokenStream) -> (usize, usize) {
    let system: crate::ast::System = syn::parse2(input.clone()).expect("parses");
    let model = crate::check::check(system).expect("checks");
    let mut ir = crate::lower::lower(&model).expect("lowers");
    let synthesis =
        crate::synth::synthesize(&mut ir, model.weighting, &model.budget).expect("within the budget");
    let shape = crate::emit::Shape::of_model(&model, &ir, &synthesis);
    let functions = crate::emit::functions(&shape, &ir, &synthesis);
    let estimate = functions.iter().map(|f| f.estimated_ops(&ir.arena)).sum();
    let system: crate::ast::System = syn::parse2(input).expect("parses");
    let (_, emitted) = crate::expand::compile(system).expect("compiles");
    (estimate, emitted.total_ops())
}

/// `growth_variant` with `budget = n;` declared.
fn with_budget(tokens: TokenStream, n: usize) -> TokenStream {
    let n = proc_macro2::Literal::usize_unsuffixed(n);
    let text = tokens
        .to_string()
        .replacen("input u ;", &format!("input u ; budget = {n} ;"), 1);
    text.parse().expect("lexes")
}

/// The early refusal is sound only if the estimate never exceeds
/// `ESTIMATE_SLACK` times the emitted count: measured on every shipped model
/// and the growth families.
#[test]
fn the_estimate_bounds_the_emitted_count() {
    let mut cases: Vec<(String, TokenStream)> = model_invocations();
    for r in 1..=5 {
        cases.push((format!("linear r={r}"), growth_variant(r, false, false)));
        cases.push((format!("sin bound r={r}"), growth_variant(r, false, true)));
        cases.push((format!("sin chain r={r}"), growth_variant(r, true, false)));
    }
    let mut worst: f64 = 0.0;
    for (name, tokens) in cases {
        let (estimate, ops) = estimate_and_ops(with_budget(tokens, 10_000_000));
        let ratio = estimate as f64 / ops as f64;
        println!("{name}: estimate {estimate}, emitted {ops}: {ratio:.2}");
        worst = worst.max(ratio);
    }
    assert!(
        worst < ESTIMATE_SLACK as f64,
        "estimate up to {worst:.2} × the emitted count"
    );
}

#[test]
fn every_shipped_model_is_within_the_default_budget() {
    for (name, tokens) in model_invocations() {
        let (_, ops) = estimate_and_ops(tokens);
        assert!(ops * 2 < DEFAULT_OPS, "{name}: {ops} operations");
    }
}

/// Over the budget: the error states the count and how to raise it, at the
/// `budget` literal when declared, at the system's name otherwise.
#[test]
fn over_the_budget_is_a_spanned_error_with_the_count() {
    let tokens = growth_variant(3, false, true);
    let (_, ops) = estimate_and_ops(tokens.clone());
    let (msg, ..) = first_error(with_budget(tokens.clone(), ops - 1)).expect("one op too many");
    assert!(
        msg.contains(&format!(
            "emits {ops} operations, more than the declared budget of {}",
            ops - 1
        )),
        "{msg}"
    );
    assert!(msg.contains("`budget = N;`"), "{msg}");
    assert_eq!(
        first_error(with_budget(tokens, ops)),
        None,
        "exactly at the budget"
    );
}

/// A sin chain at r = 8 expanded for minutes before the budget; now the
/// default stops it in the recursion, and a raised budget states its count.
#[test]
fn a_runaway_chain_stops_early() {
    let start = Instant::now();
    let (msg, ..) = first_error(growth_variant(8, true, true)).expect("over the default budget");
    let elapsed = start.elapsed().as_secs_f64();
    println!("sin chain, sin bound, r = 8: refused in {elapsed:.1} s: {msg}");
    assert!(msg.contains("would emit about"), "{msg}");
    assert!(
        msg.contains(&format!("the default budget of {DEFAULT_OPS} operations")),
        "{msg}"
    );
    assert!(elapsed < 30.0, "stopped after {elapsed:.1} s");
}

#[test]
fn a_malformed_budget_is_refused_at_its_literal() {
    for bad in [
        quote!(budget = 0;),
        quote!(budget = -5;),
        quote!(budget = 1.5;),
        quote!(budget = 99999999999999999999999999;),
    ] {
        let text =
            growth_variant(1, false, false)
                .to_string()
                .replacen("input u ;", &format!("input u ; {bad}"), 1);
        let (msg, ..) = first_error(text.parse().expect("lexes")).expect("refused");
        assert!(
            msg.contains("budget") || msg.contains("expected integer literal"),
            "{bad}: {msg}"
        );
    }
    let twice = with_budget(with_budget(growth_variant(1, false, false), 10), 20);
    let (msg, ..) = first_error(twice).expect("refused");
    assert_eq!(msg, "duplicate `budget` declaration");
}
