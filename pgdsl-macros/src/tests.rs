//! Pipeline tests: expand a declaration in-crate and look at the
//! prettyplease-formatted result (cxx's `macro/src/tests.rs`).

use proc_macro2::TokenStream;
use quote::quote;

use crate::expand::{expand, pretty};

pub fn excitation() -> TokenStream {
    quote! {
        /// Excitation loop, eq. (33).
        pub system Excitation {
            params { h, damping, omega0, t_d0 }
            z = [delta, omega];
            chain = [p_e];
            input v_f;
            disturbance d;
            interconnection gamma;
            d/dt delta = omega;
            d/dt omega = -damping / (2 * h) * omega - omega0 / (2 * h) * p_e + d;
            d/dt p_e = -p_e / t_d0 + v_f / t_d0 + gamma;
            |gamma| <= sum_j(gamma1[j] * |sin(delta[j])| + gamma2[j] * |omega[j]|);
            output y = omega / (2 * pi);
        }
    }
}

pub fn steam_valve() -> TokenStream {
    quote! {
        pub system SteamValve {
            params { h, damping, omega0, t_m, k_m, t_e, r, k_e }
            z = [delta, omega];
            chain = [p_m, x_e];
            input p_c;
            disturbance d;
            interconnection g;
            d/dt delta = omega;
            d/dt omega = -damping / (2 * h) * omega + omega0 / (2 * h) * (p_m - g) + d;
            d/dt p_m = -p_m / t_m + k_m / t_m * x_e;
            d/dt x_e = -k_e / (t_e * r * omega0) * omega - x_e / t_e + p_c / t_e;
            |g| <= sum_j(g_sin[j] * |sin(delta[j])|);
            output y = omega / (2 * pi);
        }
    }
}

fn expanded(input: TokenStream) -> String {
    pretty(&expand(input))
}

#[test]
fn excitation_expands_to_parseable_rust() {
    let src = expanded(excitation());
    assert!(!src.contains("compile_error"), "{src}");
    assert!(src.contains("pub fn control(&self"), "{src}");
    assert!(src.contains("pub fn xi_star_1(&self"));
    assert!(src.contains("pub fn grad_xi_star_1(&self"));
    println!("{src}");
}

#[test]
fn steam_valve_expands_to_parseable_rust() {
    let src = expanded(steam_valve());
    assert!(!src.contains("compile_error"), "{src}");
    assert!(src.contains("pub fn phi_d3(&self"), "{src}");
    assert!(
        !src.contains("pub fn phi_d4(&self"),
        "only the derivatives the recursion needs"
    );
}

#[test]
fn expansion_is_deterministic() {
    assert_eq!(expanded(steam_valve()), expanded(steam_valve()));
}

/// The growth family: the swing equation with a sin-bounded z-level
/// interconnection (nonlinear φ), then a chain of r nonlinear lags
/// `ξ_m' = −ξ_m/t + k sin(ξ_{m−1}) + ξ_{m+1}/t` with ξ₀ := δ.
pub fn growth_family(r: usize) -> TokenStream {
    growth_variant(r, true, true)
}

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

/// Emitted operations and expansion time for r = 1..6 of the growth family.
/// Run `cargo test --release -p pgdsl-macros growth -- --nocapture` for the table.
#[test]
fn growth_is_polynomial() {
    let max_r: usize = std::env::var("GROWTH_MAX_R")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(6);
    let variants: Vec<(bool, bool)> = match std::env::var("GROWTH_VARIANT").as_deref() {
        Ok("linear") => vec![(false, false)],
        _ => vec![(false, false), (true, false), (false, true), (true, true)],
    };
    for (nl, sb) in variants {
        println!("nonlinear chain {nl}, sin bound {sb}");
        let mut rows = Vec::new();
        for r in 1..=max_r {
            let tokens = growth_variant(r, nl, sb);
            let start = std::time::Instant::now();
            let system: crate::ast::System = syn::parse2(tokens).expect("parses");
            let model = crate::check::check(system).expect("checks");
            let mut ir = crate::lower::lower(&model).expect("lowers");
            let syn = crate::synth::synthesize(&mut ir, model.weighting);
            let emitted = crate::emit::emit(&model, &mut ir, &syn);
            let _ = pretty(&emitted.items);
            let elapsed = start.elapsed();
            let ops: usize = emitted.ops.iter().map(|(_, n)| n).sum();
            let control = emitted
                .ops
                .iter()
                .find(|(f, _)| f == "control")
                .map(|(_, n)| *n)
                .unwrap_or(0);
            rows.push((r, ops, control, ir.arena_len(), elapsed));
        }
        println!("r | emitted ops (all fns) | ops in control | arena nodes | expansion time");
        for (r, ops, control, nodes, t) in &rows {
            println!(
                "{r} | {ops} | {control} | {nodes} | {:.1} ms",
                t.as_secs_f64() * 1e3
            );
        }
        let ops: Vec<f64> = rows.iter().map(|r| r.1 as f64).collect();
        for w in ops.windows(2) {
            println!("ratio {:.3}", w[1] / w[0]);
        }
    }
}

/// Diagnostic: nodes reachable from the control that are structurally
/// distinct but numerically equal (at two random points) — sharing a
/// stronger canonical form could still find.
#[test]
fn duplicate_values_in_control() {
    use std::collections::{HashMap, HashSet};
    let r: usize = std::env::var("DUP_R")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    for (nl, sb) in [(false, false), (false, true)] {
        let system: crate::ast::System = syn::parse2(growth_variant(r, nl, sb)).expect("parses");
        let model = crate::check::check(system).expect("checks");
        let mut ir = crate::lower::lower(&model).expect("lowers");
        let syn = crate::synth::synthesize(&mut ir, model.weighting);
        let a = &ir.arena;
        let mut seen = HashSet::new();
        let mut stack = vec![syn.control()];
        while let Some(id) = stack.pop() {
            if seen.insert(id) {
                stack.extend(a.node(id).children());
            }
        }
        struct E(u64);
        impl crate::sym::Env for E {
            fn sym(&self, s: crate::sym::Sym) -> f64 {
                let h = (s.index() as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15 ^ self.0);
                0.3 + (h % 1000) as f64 / 700.0
            }
            fn call(&self, c: crate::sym::Callee, x: f64) -> f64 {
                let crate::sym::Callee::Phi(k) = c;
                (k as f64 + 1.3) * (-(x * 0.1 + self.0 as f64 * 0.01)).exp()
            }
        }
        let mut classes: HashMap<(i64, i64), usize> = HashMap::new();
        for &id in &seen {
            let v1 = a.eval(id, &E(1));
            let v2 = a.eval(id, &E(7));
            let key = |v: f64| (v * 1e9).round() as i64;
            *classes.entry((key(v1), key(v2))).or_insert(0) += 1;
        }
        let dup: usize = classes.values().map(|n| n - 1).sum();
        println!(
            "nonlinear chain {nl}, sin {sb}, r = {r}: {} nodes, {} distinct values, {dup} duplicates",
            seen.len(),
            classes.len()
        );
    }
}
