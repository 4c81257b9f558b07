//! Pipeline tests: expand a declaration in-crate and look at the
//! prettyplease-formatted result (cxx's `macro/src/tests.rs`).

use proc_macro2::TokenStream;
use quote::quote;

use crate::expand::{expand, pretty};
use crate::models::{model, model_invocations};

fn expanded(input: TokenStream) -> String {
    pretty(&expand(input))
}

#[test]
fn excitation_expands_to_parseable_rust() {
    let src = expanded(model("Excitation"));
    assert!(!src.contains("compile_error"), "{src}");
    assert!(src.contains("pub fn control(&self"), "{src}");
    assert!(src.contains("pub fn xi_star_1(&self"));
    assert!(src.contains("pub fn grad_xi_star_1(&self"));
}

#[test]
fn steam_valve_expands_to_parseable_rust() {
    let src = expanded(model("SteamValve"));
    assert!(!src.contains("compile_error"), "{src}");
    assert!(src.contains("pub fn phi_d3(&self"), "{src}");
    assert!(
        !src.contains("pub fn phi_d4(&self"),
        "only the derivatives the recursion needs"
    );
}

#[test]
fn expansion_is_deterministic() {
    assert_eq!(expanded(model("SteamValve")), expanded(model("SteamValve")));
}

/// The growth family: the swing equation with a z-level interconnection,
/// then a chain of r lags `ξ_m' = −ξ_m/t + k g(ξ_{m−1}) + ξ_{m+1}/t`
/// (ξ₀ := δ) with `g` linear or `sin`, and a linear or sin-type bound.
pub fn growth_variant(r: usize, nonlinear_chain: bool, sin_bound: bool) -> TokenStream {
    let chain: Vec<proc_macro2::Ident> = (1..=r).map(|m| quote::format_ident!("xi{}", m)).collect();
    let mut eqs = Vec::new();
    for m in 0..r {
        let own = &chain[m];
        let prev = if m == 0 {
            quote!(delta)
        } else {
            let p = &chain[m - 1];
            quote!(#p)
        };
        let next = if m + 1 < r {
            let n = &chain[m + 1];
            quote!(#n)
        } else {
            quote!(u)
        };
        if nonlinear_chain {
            eqs.push(quote! { d/dt #own = -#own / t + k * sin(#prev) + #next / t; });
        } else {
            eqs.push(quote! { d/dt #own = -#own / t + k * #prev + #next / t; });
        }
    }
    let bound = if sin_bound {
        quote! { |g| <= sum_j(g_sin[j] * |sin(delta[j])|); }
    } else {
        quote! { |g| <= sum_j(g_lin[j] * |omega[j]|); }
    };
    quote! {
        pub system Growth {
            params { h, damping, omega0, t, k }
            z = [delta, omega];
            chain = [#(#chain),*];
            input u;
            disturbance d;
            interconnection g;
            d/dt delta = omega;
            d/dt omega = -damping / (2 * h) * omega + omega0 / (2 * h) * (xi1 - g) + d;
            #(#eqs)*
            #bound
            output y = omega;
        }
    }
}

/// (emitted ops over all functions, ops in `control`, expansion time) for r = 1..=max_r.
fn growth_table(max_r: usize, nonlinear_chain: bool, sin_bound: bool) -> Vec<Row> {
    (1..=max_r)
        .map(|r| {
            let start = std::time::Instant::now();
            let system: crate::ast::System =
                syn::parse2(growth_variant(r, nonlinear_chain, sin_bound)).expect("parses");
            let (_, emitted) = crate::expand::compile(system).expect("compiles");
            let _ = pretty(&emitted.items);
            let ms = start.elapsed().as_secs_f64() * 1e3;
            (ops_of(&emitted), ms)
        })
        .collect()
}

/// Emitted operations: all functions, the readable `control_readable`, the
/// partially evaluated `control`.
type Ops = (usize, usize, usize);

/// One row of a growth table: the operations and the expansion time (ms).
type Row = (Ops, f64);

fn ops_of(emitted: &crate::emit::Emitted) -> Ops {
    let of = |name: &str| emitted.ops.iter().find(|(f, _)| f == name).map_or(0, |(_, n)| *n);
    (emitted.total_ops(), of("control_readable"), of("control"))
}

fn print_growth(title: &str, rows: &[Row]) {
    println!("{title}");
    println!("r | emitted ops (all fns) | ops in control_readable | ops in control | ratio | expansion time");
    for (i, ((total, readable, control), ms)) in rows.iter().enumerate() {
        let ratio = if i == 0 {
            String::new()
        } else {
            format!("{:.2}", *total as f64 / (rows[i - 1].0).0 as f64)
        };
        println!(
            "{} | {total} | {readable} | {control} | {ratio} | {ms:.1} ms",
            i + 1
        );
    }
}

/// Emitted operations (all functions, `control`) of the growth family for
/// r = 1..6: linear lags with a linear bound, then with a sin-type bound.
/// The expansion is deterministic, so these are exact; a change of the
/// synthesis or of the simplifier shows here as a reviewed diff.
const LINEAR_OPS: [Ops; 6] = [
    (508, 86, 5),
    (1236, 188, 7),
    (2333, 318, 9),
    (3847, 468, 11),
    (5880, 666, 13),
    (8583, 896, 15),
];
const SIN_OPS: [Ops; 5] = [
    (904, 108, 50),
    (2376, 312, 133),
    (6395, 907, 355),
    (17380, 2576, 932),
    (46192, 6910, 2285),
];

/// Emitted operations for chain lengths r = 1..6, pinned, with the shape of
/// their growth asserted. For the family whose nonlinearity does not
/// propagate through the recursion (linear lags, linear bound, linear φ) the
/// growth is polynomial: the ratio of successive counts falls, and the local
/// exponent `ln(ops_{r+1}/ops_r) / ln((r+1)/r)` at r = 6 stays below 2.5 (about
/// quadratic: each step differentiates the previous virtual control once).
/// For a sin-type bound φ'(V0) is nonlinear, no derivative collapses, and
/// the program grows by a roughly constant factor per step, between 2.5 and
/// 3.2 — the structure of backstepping, not a defect the engine could remove.
/// `cargo test --release -p pgdsl-macros growth -- --nocapture` prints the
/// tables; `GROWTH_MAX_R=10` extends them (the pins cover r ≤ 6).
#[test]
fn growth_is_polynomial_for_linear_chains() {
    let max_r: usize = std::env::var("GROWTH_MAX_R")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(6)
        .max(3);
    let linear = growth_table(max_r, false, false);
    print_growth("linear lags, linear bound (linear φ)", &linear);
    let sin = growth_table(max_r.min(5), false, true);
    print_growth("linear lags, sin-type bound (nonlinear φ)", &sin);

    let counts = |rows: &[Row]| -> Vec<Ops> { rows.iter().map(|&(ops, _)| ops).collect() };
    let pinned = LINEAR_OPS.len().min(max_r);
    assert_eq!(
        counts(&linear)[..pinned],
        LINEAR_OPS[..pinned],
        "op counts of the linear family (pinned)"
    );
    let pinned = SIN_OPS.len().min(max_r);
    assert_eq!(
        counts(&sin)[..pinned],
        SIN_OPS[..pinned],
        "op counts of the sin family (pinned)"
    );

    let ratios: Vec<f64> = linear
        .windows(2)
        .map(|w| (w[1].0).0 as f64 / (w[0].0).0 as f64)
        .collect();
    for w in ratios.windows(2) {
        assert!(
            w[1] < w[0],
            "the growth ratio must fall (polynomial growth): {ratios:?}"
        );
    }
    let r = (max_r - 1) as f64;
    let exponent = ratios[ratios.len() - 1].ln() / ((r + 1.0) / r).ln();
    println!("local exponent at r = {max_r}: {exponent:.2}");
    assert!(exponent < 2.5, "local exponent {exponent:.2} at r = {max_r}");

    let sin_ratios: Vec<f64> = sin
        .windows(2)
        .map(|w| (w[1].0).0 as f64 / (w[0].0).0 as f64)
        .collect();
    assert!(
        sin_ratios.iter().all(|q| (2.5..3.2).contains(q)),
        "the sin family grows by a factor in [2.5, 3.2) per step: {sin_ratios:?}"
    );
}

/// The growth table of README.md is these pinned counts.
#[test]
fn the_readme_growth_table_is_the_pinned_counts() {
    let readme = include_str!("../../../README.md");
    let marker = "<!-- checked by pgdsl-macros/src/tests/mod.rs: growth -->";
    let table = &readme[readme.find(marker).expect("README growth table marker")..];
    let row = |label: &str| -> Vec<usize> {
        let line = table
            .lines()
            .find(|l| l.starts_with(&format!("| {label} |")))
            .expect(label);
        line.split('|')
            .skip(2)
            .filter_map(|c| c.trim().parse().ok())
            .collect()
    };
    let column = |pins: &[Ops], k: usize| pins.iter().map(|p| [p.0, p.1, p.2][k]).collect::<Vec<_>>();
    assert_eq!(row("emitted ops, linear bound"), column(&LINEAR_OPS, 0));
    assert_eq!(row("`control_readable`, linear bound"), column(&LINEAR_OPS, 1));
    assert_eq!(row("`control`, linear bound"), column(&LINEAR_OPS, 2));
    assert_eq!(row("emitted ops, sin-type bound"), column(&SIN_OPS, 0));
    assert_eq!(row("`control_readable`, sin-type bound"), column(&SIN_OPS, 1));
    assert_eq!(row("`control`, sin-type bound"), column(&SIN_OPS, 2));
}

/// Emitted operations (all functions, `control_readable`, `control`) and
/// the operations of `evaluate_coefficients` of every model in `systems`,
/// pinned: exact, since the expansion is deterministic.
const MODEL_OPS: &[(&str, Ops, usize)] = &[
    ("Excitation", (448, 71, 5), 132),
    ("ReheatSteamValve", (6469, 931, 348), 282),
    ("SteamValve", (2456, 332, 133), 134),
    ("SteamValveAccel", (464, 75, 5), 140),
    ("ChainR1", (629, 63, 33), 40),
    ("ChainR2", (795, 117, 58), 114),
    ("ChainR3", (2606, 336, 97), 281),
    ("ChainR4", (46200, 6771, 3762), 972),
];

/// Expansion time and emitted operations of every model in `systems`, the
/// operations checked against [`MODEL_OPS`]:
/// `cargo test --release -p pgdsl-macros model_expansion -- --nocapture`.
#[test]
fn model_expansion_report() {
    println!(
        "model | r | κ | emitted ops | ops in control_readable | ops in control | ops in evaluate_coefficients | expansion time"
    );
    let mut mismatches = Vec::new();
    for (name, tokens) in model_invocations() {
        let start = std::time::Instant::now();
        let out = expand(tokens);
        let elapsed = start.elapsed();
        let system: crate::ast::System = syn::parse2(model(&name)).expect("parses");
        let (shape, emitted) = crate::expand::compile(system).expect("compiles");
        let ops = ops_of(&emitted);
        let coefficients = emitted
            .ops
            .iter()
            .find(|(f, _)| f == "evaluate_coefficients")
            .map_or(0, |(_, n)| *n);
        assert!(
            !out.to_string().contains("compile_error"),
            "{name} expands without errors"
        );
        println!(
            "{name} | {} | {} | {} | {} | {} | {coefficients} | {:.1} ms",
            shape.r(),
            shape.kappa(),
            ops.0,
            ops.1,
            ops.2,
            elapsed.as_secs_f64() * 1e3
        );
        let pinned = MODEL_OPS
            .iter()
            .find(|(n, ..)| *n == name)
            .map(|&(_, ops, c)| (ops, c));
        if pinned != Some((ops, coefficients)) {
            mismatches.push(format!("{name}: {ops:?}, {coefficients}, pinned {pinned:?}"));
        }
    }
    assert!(
        mismatches.is_empty(),
        "op counts not as pinned in MODEL_OPS: {mismatches:#?}"
    );
}

/// Every token of the expansion, flattened, with the line of its span.
fn token_lines(ts: TokenStream) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    for tt in ts {
        match tt {
            proc_macro2::TokenTree::Group(g) => {
                out.push((g.delimiter_string(), g.span().start().line));
                out.extend(token_lines(g.stream()));
            }
            other => out.push((other.to_string(), other.span().start().line)),
        }
    }
    out
}

trait DelimiterString {
    fn delimiter_string(&self) -> String;
}

impl DelimiterString for proc_macro2::Group {
    fn delimiter_string(&self) -> String {
        format!("{:?}", self.delimiter())
    }
}

/// The line of the model file `file` that contains `needle`.
fn line_of(file: &str, needle: &str) -> usize {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../systems/src/models")
        .join(file);
    let text = std::fs::read_to_string(path).expect("a model file");
    1 + text
        .lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("`{needle}` in {file}"))
}

/// The tokens of the first `fn name` of the expansion, up to the next item
/// (its docs or its `fn`).
fn function_tokens<'a>(tokens: &'a [(String, usize)], name: &str) -> &'a [(String, usize)] {
    let start = tokens
        .windows(2)
        .position(|w| w[0].0 == "fn" && w[1].0 == name)
        .unwrap_or_else(|| panic!("fn {name}"));
    let len = tokens[start + 1..]
        .iter()
        .position(|(t, _)| t == "fn" || t == "#")
        .unwrap_or(tokens.len() - start - 1);
    &tokens[start..start + 1 + len]
}

/// Emitted tokens carry the location of the DSL tokens they come from, so a
/// type error in generated code points at the declaration's line: `control`
/// at `input v_f;`, each row of `dynamics` at its equation, each parameter
/// field at the parameter, the virtual control at its chain state.
#[test]
fn emitted_tokens_point_at_their_dsl_lines() {
    let tokens = token_lines(expand(model("Excitation")));
    let file = "excitation.rs";
    let control = function_tokens(&tokens, "control");
    assert!(
        control.iter().all(|&(_, l)| l == line_of(file, "input v_f;")),
        "{control:?}"
    );
    let xi = function_tokens(&tokens, "xi_star_1");
    assert!(
        xi.iter().all(|&(_, l)| l == line_of(file, "chain = [p_e];")),
        "{xi:?}"
    );
    let dynamics: std::collections::BTreeSet<usize> = function_tokens(&tokens, "dynamics")
        .iter()
        .map(|&(_, l)| l)
        .collect();
    for eq in ["d/dt delta", "d/dt omega", "d/dt p_e"] {
        assert!(
            dynamics.contains(&line_of(file, eq)),
            "a row of `dynamics` at `{eq}`: {dynamics:?}"
        );
    }
    let field = tokens
        .windows(3)
        .find(|w| w[0].0 == "pub" && w[1].0 == "t_d0" && w[2].0 == ":")
        .expect("the field t_d0");
    assert_eq!(field[1].1, line_of(file, "t_d0 > 0,"));
    // And nothing at the call site (line 0 outside a compiler): every token
    // has a location of its own.
    assert!(
        tokens.iter().all(|&(_, l)| l > 0),
        "a token without a DSL location"
    );
}

/// The API of an expansion: every struct with its fields, and every item of
/// every impl with its signature (argument names left out: unused ones are
/// spelled `_x`).
fn api(expansion: TokenStream) -> Vec<String> {
    use quote::ToTokens;
    let file: syn::File = syn::parse2(expansion).expect("the expansion parses");
    let mut out = Vec::new();
    for item in &file.items {
        match item {
            // The coefficient struct's fields are the algebra's (`crate::partial`),
            // which a rejected declaration does not have.
            syn::Item::Struct(s) if s.ident.to_string().ends_with("Coefficients") => {
                out.push(format!("struct {}", s.ident));
            }
            syn::Item::Struct(s) => {
                let fields: Vec<String> = s.fields.iter().map(|f| f.to_token_stream().to_string()).collect();
                out.push(format!("struct {} {{ {} }}", s.ident, fields.join(", ")));
            }
            syn::Item::Impl(i) => {
                let of = i.trait_.as_ref().map(|(p, _)| p.to_token_stream().to_string());
                for it in &i.items {
                    let sig = match it {
                        syn::ImplItem::Fn(f) => {
                            let args: Vec<String> = f
                                .sig
                                .inputs
                                .iter()
                                .map(|a| match a {
                                    syn::FnArg::Receiver(r) => r.to_token_stream().to_string(),
                                    syn::FnArg::Typed(t) => t.ty.to_token_stream().to_string(),
                                })
                                .collect();
                            format!(
                                "fn {}({}) {}",
                                f.sig.ident,
                                args.join(", "),
                                f.sig.output.to_token_stream()
                            )
                        }
                        syn::ImplItem::Const(c) => format!("const {}: {}", c.ident, c.ty.to_token_stream()),
                        syn::ImplItem::Type(t) => format!("type {} = {}", t.ident, t.ty.to_token_stream()),
                        other => other.to_token_stream().to_string(),
                    };
                    out.push(format!("{of:?}: {sig}"));
                }
            }
            _ => {}
        }
    }
    out
}

/// The fallback of a rejected declaration has exactly the API of the
/// expansion of the accepted one: same items, same signatures (its shape is
/// read off the syntax tree, the templates are the same).
#[test]
fn fallback_has_the_api_of_the_expansion() {
    for name in ["Excitation", "SteamValve", "ChainR1", "ChainR2"] {
        let good = model(name);
        // One rejected equation: the first equation also uses an undeclared symbol.
        let bad_text = good
            .to_string()
            .replacen(";", "; d / dt undeclared_state = 0;", 1);
        let bad: TokenStream = bad_text.parse().expect("lexes");
        let bad_out = expand(bad);
        let bad_str = bad_out.to_string();
        assert!(
            bad_str.contains("compile_error"),
            "{name}: the broken declaration is rejected"
        );
        let bad_items: TokenStream = bad_out
            .into_iter()
            .skip_while(|t| t.to_string() != "compile_error")
            .skip(3)
            .collect();
        let api_good = api(expand(good));
        assert!(api_good.len() > 30, "{name}: {api_good:?}");
        assert_eq!(api_good, api(bad_items), "{name}: the fallback's API");
    }
}

mod budget;
mod fuzz;
mod limits;
mod params;
