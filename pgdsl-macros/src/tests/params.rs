//! Parameter constraints (`params { h > 0, … }`): the parse, the errors,
//! and the checks the generated `plan` gets.

use super::limits::first_error;
use crate::expand::{expand, pretty};

fn with_params(params: &str) -> proc_macro2::TokenStream {
    format!(
        "pub system P {{
            params {{ {params} }}
            z = [delta, omega];
            chain = [p_e];
            input v_f;
            d/dt delta = omega;
            d/dt omega = -damping / (2 * h) * omega - p_e / h;
            d/dt p_e = -p_e / h + v_f;
            output y = omega;
        }}"
    )
    .parse()
    .expect("lexes")
}

#[test]
fn declared_constraints_are_checked_first_in_plan() {
    let src = pretty(&expand(with_params("h > 0, damping >= -1.5")));
    assert!(!src.contains("compile_error"), "{src}");
    // Whitespace removed: prettyplease wraps the longer calls.
    let plan: String = src[src.find("pub fn plan(").expect("plan")..]
        .split_whitespace()
        .collect();
    let h = plan.find(r#"check_param(&Self::INFO,"h",params.h,">",0.0)?"#);
    let damping = plan.find(r#"check_param(&Self::INFO,"damping",params.damping,">=",-1.5,)?"#);
    let rest = plan.find("::pgdsl::__private::plan(").expect("the plan call");
    assert!(h.is_some() && damping.is_some(), "{plan}");
    assert!(
        h < damping && damping < Some(rest),
        "declaration order, before the plan: {plan}"
    );
    // No constraint, no check: the models that declare none expand as before.
    let plain = pretty(&expand(with_params("h, damping")));
    assert!(!plain.contains("check_param"), "{plain}");
}

#[test]
fn a_constraint_without_a_number_is_a_spanned_error() {
    for bad in [
        "h >, damping",
        "h > damping, damping",
        "h >= , damping",
        "h > 1u8, damping",
    ] {
        let (msg, line, _) = first_error(with_params(bad)).unwrap_or_else(|| panic!("`{bad}` is refused"));
        assert_eq!(line, 2, "{bad}: {msg}");
        assert!(
            msg.contains("compares with a number") || msg.contains("suffix"),
            "{bad}: {msg}"
        );
    }
}
