//! Compile-fail suite of the `backstepping!` DSL (trybuild).
//!
//! Each `tests/ui/<error-name>.rs` is a realistic declaration with exactly one
//! mistake — a state used above its level of the lower-triangular chain, a
//! missing or zero chain gain, a nonlinear z-block, an unmatched disturbance,
//! a malformed interconnection bound, … — and its `.stderr` pins the one
//! error the macro reports, spanned at the offending token of the DSL. Where
//! the file also uses the generated types after the macro, it shows that the
//! fallback items keep the user at that one error.
//!
//! The `.stderr` files depend on the compiler version: they are written for the
//! toolchain pinned in `rust-toolchain.toml`. Regenerate them with
//! `TRYBUILD=overwrite cargo test --test test_ui` and review the diff like code.

#[test]
fn ui() {
    trybuild::TestCases::new().compile_fail("tests/ui/*.rs");
}
