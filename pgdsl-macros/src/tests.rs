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
