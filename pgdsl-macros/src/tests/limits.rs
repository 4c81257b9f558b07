//! Hostile sizes (issue 12, item 3): deep nesting is a spanned error at
//! the level too many, and flat sums and products of thousands of operands
//! expand without a recursion per operand. The test threads have the
//! default 2 MiB stack, a quarter of the compiler's, so a pass here leaves
//! rustc ample room.

use proc_macro2::TokenStream;

use crate::parse::MAX_DEPTH;

/// The excitation loop with the drift of `p_e` replaced by `drift`.
fn with_chain_drift(drift: &str) -> TokenStream {
    format!(
        "pub system Deep {{
            params {{ h, damping, omega0, t_d0, k }}
            z = [delta, omega];
            chain = [p_e];
            input v_f;
            disturbance d;
            interconnection gamma;
            d/dt delta = omega;
            d/dt omega = -damping / (2 * h) * omega - omega0 / (2 * h) * p_e + d;
            d/dt p_e = {drift} + v_f / t_d0 + gamma;
            |gamma| <= sum_j(gamma1[j] * |sin(delta[j])| + gamma2[j] * |omega[j]|);
            output y = omega;
        }}"
    )
    .parse()
    .expect("lexes")
}

/// The first error of the pipeline, as (message, line, column).
pub fn first_error(input: TokenStream) -> Option<(String, usize, usize)> {
    let result =
        crate::parse::parse_system(input).and_then(|system| crate::expand::compile(system).map(|_| ()));
    result.err().map(|e| {
        let start = e.span().start();
        (e.to_string(), start.line, start.column)
    })
}

fn nested(open: &str, close: &str, levels: usize, inner: &str) -> String {
    format!("{}{inner}{}", open.repeat(levels), close.repeat(levels))
}

#[test]
fn nesting_up_to_the_limit_expands() {
    // Parentheses around a sum, so that no level simplifies away in parsing.
    let parens = nested("(", ")", MAX_DEPTH, "p_e / t_d0 - 2 * p_e / t_d0");
    assert_eq!(first_error(with_chain_drift(&parens)), None);
    // Calls nest in the symbolic engine too: sin(sin(…(p_e)…)) stays deep.
    let calls = format!("-p_e / t_d0 + k * {}", nested("sin(", ")", MAX_DEPTH, "p_e"));
    assert_eq!(first_error(with_chain_drift(&calls)), None);
}

#[test]
fn nesting_past_the_limit_is_a_spanned_error() {
    for (open, close) in [("(", ")"), ("|", "|"), ("sin(", ")"), ("-", "")] {
        for levels in [MAX_DEPTH + 1, 1_500, 20_000] {
            let drift = format!("-p_e / t_d0 + {}", nested(open, close, levels, "p_e"));
            let (msg, line, column) = first_error(with_chain_drift(&drift))
                .unwrap_or_else(|| panic!("{open} × {levels} is refused"));
            assert!(
                msg.contains("nested more than 256 levels"),
                "{open} × {levels}: {msg}"
            );
            assert_eq!(line, 10, "{open} × {levels}: the error is on the equation's line");
            // At the token that opens level 257 (the `(` of a call), past
            // the 256 that are allowed.
            let expected =
                "            d/dt p_e = -p_e / t_d0 + ".len() + open.len() * MAX_DEPTH + open.len() - 1;
            assert_eq!(
                column,
                expected,
                "{open} × {levels}: the column of level {}",
                MAX_DEPTH + 1
            );
        }
    }
    // Exponents nest to the right: `p_e^2^2^…` opens a level per `^`.
    let towers = format!("-p_e / t_d0 + p_e{}", "^1".repeat(MAX_DEPTH + 1));
    let (msg, ..) = first_error(with_chain_drift(&towers)).expect("refused");
    assert!(msg.contains("nested more than 256 levels"), "{msg}");
}

/// 5,000 terms: one node of the syntax tree and one of the arena.
#[test]
fn a_flat_sum_of_five_thousand_terms_expands() {
    let like: Vec<String> = (0..5_000).map(|_| "p_e / t_d0".to_owned()).collect();
    let drift = format!("-5001 * p_e / t_d0 + {}", like.join(" + "));
    assert_eq!(first_error(with_chain_drift(&drift)), None);
    let distinct: Vec<String> = (1..=5_000).map(|n| format!("k * sin({n} * delta)")).collect();
    let drift = format!("-p_e / t_d0 + {}", distinct.join(" - "));
    assert_eq!(first_error(with_chain_drift(&drift)), None);
}

#[test]
fn a_flat_product_of_five_thousand_factors_expands() {
    let factors: Vec<String> = (1..=5_000).map(|n| format!("({n} + k)")).collect();
    let drift = format!("-p_e / t_d0 * {}", factors.join(" * "));
    assert_eq!(first_error(with_chain_drift(&drift)), None);
    let ratios: Vec<String> = (0..5_000).map(|_| "k / k".to_owned()).collect();
    let drift = format!("-p_e / t_d0 * {}", ratios.join(" * "));
    assert_eq!(first_error(with_chain_drift(&drift)), None);
}

/// Issue 12, item 4: drifts undefined or not smooth at the equilibrium are
/// refused at their operator; `#[origin_safe("…")]` on the equation accepts
/// them, a constant term in a chain drift is refused.
#[test]
fn laws_undefined_at_the_equilibrium_are_refused() {
    let cases = [
        (
            "-p_e / t_d0 + omega / delta",
            "omega ",
            "division by an expression",
        ),
        ("-p_e / t_d0 + p_e * omega^(-1)", "p_e * omega", "negative power"),
        ("-p_e / t_d0 + ln(omega)", "", "logarithm"),
        ("-p_e / t_d0 + p_e^(1/3)", "p_e", "fractional power"),
        ("-p_e / t_d0 + omega * p_e^2.5", "omega * p_e", "fractional power"),
        ("-p_e / t_d0 + sqrt(omega^2)", "", "fractional power"),
        (
            "-p_e / t_d0 + omega / (delta * (1 + p_e))",
            "omega ",
            "division by an expression",
        ),
    ];
    let prefix = "            d/dt p_e = ";
    for (drift, before_operator, what) in cases {
        let (msg, line, column) =
            first_error(with_chain_drift(drift)).unwrap_or_else(|| panic!("{drift} is refused"));
        assert!(msg.contains(what), "{drift}: {msg}");
        assert!(msg.contains("origin_safe"), "{drift}: says how to opt out: {msg}");
        assert_eq!(line, 10, "{drift}");
        let at = prefix.len() + "-p_e / t_d0 + ".len() + before_operator.len();
        assert_eq!(column, at, "{drift}: {msg}");
        let safe = with_chain_drift(drift).to_string().replacen(
            "d / dt p_e",
            "# [origin_safe (\"p_e is the absolute power, never 0\")] d / dt p_e",
            1,
        );
        assert_eq!(
            first_error(safe.parse().expect("lexes")),
            None,
            "{drift} with origin_safe"
        );
    }
    // Defined at the origin: a divisor, a logarithm or a root that is not 0 there.
    for drift in [
        "-p_e / t_d0 + omega / (1 + delta^2)",
        "-p_e / t_d0 + ln(1 + omega^2)",
        "-p_e / t_d0 + sqrt(1 + p_e^2) - 1",
    ] {
        assert_eq!(first_error(with_chain_drift(drift)), None, "{drift}");
    }
    let (msg, ..) = first_error(with_chain_drift("-p_e / t_d0 + k")).expect("a constant term");
    assert!(msg.contains("f_m(0) = 0"), "{msg}");
    let empty = with_chain_drift("omega / delta").to_string().replacen(
        "d / dt p_e",
        "# [origin_safe (\"\")] d / dt p_e",
        1,
    );
    let (msg, ..) = first_error(empty.parse().expect("lexes")).expect("a reason is required");
    assert!(msg.contains("say why"), "{msg}");
}
