//! Fuzzing the macro (issue 12, "make the classes impossible"): token
//! streams of the DSL grammar — valid declarations, mutated ones, random
//! token soup, hostile nesting and sizes — through the in-crate pipeline.
//! The properties: no panic (a stack overflow aborts the test binary, so it
//! fails too), and every error carries a span of the user's tokens (line ≥ 1;
//! a call-site span is line 0 outside a compiler).
//!
//! 10⁴ cases by default (about 20 s in release on two cores). For a long run:
//! `PROPTEST_CASES=1000000 cargo test --release -p pgdsl-macros fuzz -- --nocapture`.

use std::panic::{AssertUnwindSafe, catch_unwind};

use proc_macro2::TokenStream;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Names a chain drift may use (states up to its own level, parameters, `pi`).
const NAMES: &[&str] = &["delta", "omega", "xi1", "h", "k", "t", "pi"];
/// Names that break a rule somewhere: a later state, the input, exogenous
/// inputs, undeclared names, keywords.
const STRAYS: &[&str] = &["xi2", "u", "d", "g", "undeclared", "j", "sin", "z"];
const FUNCTIONS: &[&str] = &["sin", "cos", "sqrt", "exp", "ln", "abs", "tan", "sum_j"];
const NUMBERS: &[&str] = &[
    "0",
    "1",
    "2",
    "0.5",
    "1e300",
    "1e-300",
    "340282366920938463463374607431768211456",
    "3f32",
    "2.5",
    "1_000",
];

fn expr() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        6 => proptest::sample::select(NAMES).prop_map(str::to_owned),
        1 => proptest::sample::select(STRAYS).prop_map(str::to_owned),
        3 => proptest::sample::select(NUMBERS).prop_map(str::to_owned),
    ];
    leaf.prop_recursive(5, 48, 4, |inner| {
        prop_oneof![
            (
                inner.clone(),
                proptest::sample::select(&["+", "-", "*", "/"][..]),
                inner.clone()
            )
                .prop_map(|(a, op, b)| format!("{a} {op} {b}")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a})^({b})")),
            inner.clone().prop_map(|a| format!("-{a}")),
            inner.clone().prop_map(|a| format!("({a})")),
            inner.clone().prop_map(|a| format!("|{a}|")),
            (
                proptest::sample::select(FUNCTIONS),
                proptest::collection::vec(inner, 0..3)
            )
                .prop_map(|(f, args)| format!("{f}({})", args.join(", "))),
        ]
    })
}

/// A declaration of the grammar: the growth family's skeleton with random
/// right-hand sides, chain length, bound kind and optional items.
fn declaration() -> impl Strategy<Value = String> {
    (
        1..=2usize,
        proptest::collection::vec(expr(), 4),
        any::<bool>(),
        proptest::option::of(1..200_000usize),
        any::<bool>(),
        any::<[bool; 2]>(),
    )
        .prop_map(|(r, rhs, sin_bound, budget, safe, [z_extra, y_extra])| {
            // A random term in the (linear) z-block or output is mostly refused: only sometimes.
            let z_term = if z_extra { format!(" + ({})", rhs[0]) } else { String::new() };
            let y_term = if y_extra { format!(" + ({})", rhs[3]) } else { String::new() };
            let chain: Vec<String> = (1..=r).map(|m| format!("xi{m}")).collect();
            let mut eqs = vec![
                "d/dt delta = omega;".to_owned(),
                format!("d/dt omega = -k * omega + xi1 / (2 * h) + g + d{z_term};"),
            ];
            for m in 1..=r {
                let next = if m == r { "u".to_owned() } else { format!("xi{}", m + 1) };
                let drift = if m == 1 { rhs[1].clone() } else { rhs[2].replace("xi1", "xi2") };
                let attr = if safe { "#[origin_safe(\"fuzz\")]" } else { "" };
                eqs.push(format!("{attr} d/dt xi{m} = -xi{m} / t + {next} / t + {drift};"));
            }
            let bound = if sin_bound { "g_s[j] * |sin(delta[j])|" } else { "g_l[j] * |omega[j]|" };
            let budget = budget.map(|n| format!("budget = {n};")).unwrap_or_default();
            format!(
                "pub system Fuzz {{ params {{ h, k, t }} z = [delta, omega]; chain = [{}]; input u; \
                 disturbance d; interconnection g; {budget} {} |g| <= sum_j({bound}); output y = omega{y_term}; }}",
                chain.join(", "),
                eqs.join(" "),
            )
        })
}

/// The vocabulary of the grammar, for mutations and soup.
const TOKENS: &[&str] = &[
    "params",
    "z",
    "chain",
    "input",
    "disturbance",
    "interconnection",
    "output",
    "weighting",
    "linear",
    "sin",
    "budget",
    "d",
    "/",
    "dt",
    "sum_j",
    "j",
    "[",
    "]",
    "(",
    ")",
    "{",
    "}",
    "|",
    "<=",
    "=",
    ";",
    ",",
    "+",
    "-",
    "*",
    "^",
    "#",
    "!",
    "delta",
    "omega",
    "xi1",
    "u",
    "g",
    "h",
    "1",
    "0",
    "2.5",
    "pub",
    "system",
    "Fuzz",
    "'a",
    "\"s\"",
];

/// A declaration with a few token-level edits: deletions, duplications,
/// insertions from the vocabulary, swaps.
fn mutated() -> impl Strategy<Value = String> {
    (
        declaration(),
        proptest::collection::vec(
            (
                0..4u8,
                any::<prop::sample::Index>(),
                proptest::sample::select(TOKENS),
            ),
            1..6,
        ),
    )
        .prop_map(|(decl, edits)| {
            let mut words: Vec<String> = decl.split(' ').map(str::to_owned).collect();
            for (kind, at, token) in edits {
                let i = at.index(words.len().max(1));
                match kind {
                    0 if !words.is_empty() => {
                        words.remove(i);
                    }
                    1 if !words.is_empty() => {
                        let w = words[i].clone();
                        words.insert(i, w);
                    }
                    2 => words.insert(i.min(words.len()), token.to_owned()),
                    _ if words.len() > 1 => {
                        let j = (i + 1) % words.len();
                        words.swap(i, j);
                    }
                    _ => {}
                }
            }
            words.join(" ")
        })
}

/// Random tokens of the vocabulary, inside or outside a system body.
fn soup() -> impl Strategy<Value = String> {
    (
        any::<bool>(),
        proptest::collection::vec(proptest::sample::select(TOKENS), 0..60),
    )
        .prop_map(|(wrap, ts)| {
            let body = ts.join(" ");
            if wrap {
                format!("pub system Fuzz {{ {body} }}")
            } else {
                body
            }
        })
}

/// Hostile sizes: deep nesting of every kind, long flat sums.
fn hostile() -> impl Strategy<Value = String> {
    (
        0..5u8,
        200..600usize,
        proptest::sample::select(&["(", "|", "sin(", "-", "^"][..]),
    )
        .prop_map(|(kind, n, open)| {
            let close = match open {
                "(" | "sin(" => ")",
                "|" => "|",
                _ => "",
            };
            let rhs = match (kind, open) {
                (0, "^") => format!("xi1{}", "^1".repeat(n)),
                (0, _) => format!("{}xi1{}", open.repeat(n), close.repeat(n)),
                (1, _) => vec!["xi1"; n * 10].join(" + "),
                (2, _) => vec!["(1 + k)"; n].join(" * "),
                (3, _) => format!("{}xi1{}", "(".repeat(n), ")".repeat(n.saturating_sub(1))),
                _ => vec!["sin(delta)"; n].join(" - "),
            };
            format!(
                "pub system Fuzz {{ params {{ h, k, t }} z = [delta, omega]; chain = [xi1]; input u; \
                 disturbance d; interconnection g; d/dt delta = omega; \
                 d/dt omega = -k * omega + xi1 / (2 * h) + g + d; d/dt xi1 = -xi1 / t + u / t + {rhs}; \
                 |g| <= sum_j(g_l[j] * |omega[j]|); output y = omega; }}"
            )
        })
}

/// The properties, on one input: it lexes (what rustc would hand the
/// macro) or is skipped; the pipeline does not panic; every error is spanned.
fn run(source: &str, tally: &mut Tally) -> Result<(), TestCaseError> {
    let Ok(tokens) = source.parse::<TokenStream>() else {
        tally.unlexed += 1;
        return Ok(());
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        crate::parse::parse_system(tokens.clone()).and_then(|s| crate::expand::compile(s).map(|_| ()))
    }));
    let result = outcome.map_err(|_| TestCaseError::fail(format!("the pipeline panicked on: {source}")))?;
    match &result {
        Ok(()) => tally.expanded += 1,
        Err(_) => tally.refused += 1,
    }
    if let Err(errors) = result {
        for e in errors {
            let line = e.span().start().line;
            prop_assert!(
                line >= 1,
                "an error without a span of the input: `{e}` on: {source}"
            );
        }
    }
    // And the proc-macro entry point itself, fallback included.
    let expanded = catch_unwind(AssertUnwindSafe(|| crate::expand::expand(tokens)));
    prop_assert!(expanded.is_ok(), "expand panicked on: {source}");
    Ok(())
}

/// What became of the cases: the generators must reach every stage.
#[derive(Default, Debug)]
struct Tally {
    unlexed: usize,
    refused: usize,
    expanded: usize,
}

#[test]
fn fuzz_the_pipeline() {
    let cases: u32 = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let input = prop_oneof![
        3 => declaration(),
        4 => mutated(),
        2 => soup(),
        1 => hostile(),
    ];
    let start = std::time::Instant::now();
    let tally = std::cell::RefCell::new(Tally::default());
    let result = TestRunner::new(config).run(&input, |source| run(&source, &mut tally.borrow_mut()));
    let tally = tally.into_inner();
    println!(
        "{cases} cases in {:.1} s: {tally:?}",
        start.elapsed().as_secs_f64()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    // Shrinking reruns cases, so the tally counts at least `cases`.
    assert!(
        tally.expanded * 50 >= cases as usize && tally.refused * 2 >= cases as usize,
        "the generators reach both the accepted and the refused paths: {tally:?}"
    );
}
