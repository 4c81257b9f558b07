//! The steam-valve loop (63) on the paper's data (Section 5.2): P of (101),
//! K_i of (90), μ, and the emitted φ derivatives against the runtime's
//! independent implementation of ϖ (87), on both sides of the knee η = π/2.

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use common::*;
use pgdsl::Weighting;
use systems::models::SteamValve;

fn round4(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

#[test]
fn riccati_solutions_match_101() {
    let d = design::<SteamValve>(&paper_steam_valve());
    let printed = [
        [[0.8036, 0.0036], [0.0036, 0.0036]],
        [[0.8046, 0.0046], [0.0046, 0.0046]],
    ];
    for (c, p) in d.controllers.iter().zip(printed) {
        for (row, printed_row) in c.gains.p.iter().zip(p) {
            for (v, pv) in row.iter().zip(printed_row) {
                assert_eq!(round4(*v), pv, "P = {:?}", c.gains.p);
            }
        }
    }
    // B of (101) has the opposite sign to (93): +ω0/2H.
    assert!((d.plans[0].b[(1, 0)] - 39.27).abs() < 0.05);
}

/// K_i of (90): (3/(ρ_i λmin(Q_i))) Σ_j g_ji², recomputed from the bound constants.
#[test]
fn weighting_constant_matches_90() {
    let subs = paper_steam_valve();
    let d = design::<SteamValve>(&subs);
    for (i, c) in d.controllers.iter().enumerate() {
        let sum: f64 = subs.iter().map(|(_, _, b)| b.g_sin[i].powi(2)).sum();
        let expected = 3.0 / (subs[i].1.rho * 0.8) * sum;
        let Weighting::Sin { l, k, lambda_max } = c.weighting() else {
            panic!("sin weighting expected")
        };
        assert_eq!(l, 2.0);
        assert!((k - expected).abs() <= 1e-12 * expected, "K = {k} vs {expected}");
        assert!((lambda_max - d.solution.subsystems[i].lambda_max_p).abs() < 1e-15);
        println!("generator {}: K = {k}, φ'(0) = {}", i + 1, l + k);
    }
}

#[test]
fn l2_gain_levels() {
    let d = design::<SteamValve>(&paper_steam_valve());
    let mu = d.solution.mu;
    assert_eq!(
        (mu.paper * 2.0 * PI * 100.0).round() / 100.0,
        0.94,
        "μ·2π = {}",
        mu.paper * 2.0 * PI
    );
    println!(
        "μ (paper convention) = {:.4}/(2π), μ (L2) = {:.5}",
        mu.paper * 2.0 * PI,
        mu.l2
    );
}

/// The emitted φ, φ', φ'', φ''' equal the runtime's `Weighting` (its own
/// series and closed forms) on both sides of η = π/2 and near 0.
#[test]
fn emitted_weighting_matches_the_runtime() {
    let d = design::<SteamValve>(&paper_steam_valve());
    for c in &d.controllers {
        let w = c.weighting();
        let Weighting::Sin { lambda_max, .. } = w else {
            unreachable!()
        };
        for &eta in &[
            0.0,
            1e-6,
            0.01,
            0.3,
            1.0,
            1.5,
            FRAC_PI_2 - 1e-9,
            FRAC_PI_2 + 1e-9,
            1.7,
            2.5,
            10.0,
        ] {
            let v0 = eta * eta * lambda_max;
            let emitted = [c.phi(v0), c.phi_d1(v0), c.phi_d2(v0), c.phi_d3(v0)];
            for (order, e) in emitted.iter().enumerate() {
                let r = w.derivative(order, v0);
                let tol = 1e-13 * r.abs().max(1e-300) + 1e-300;
                assert!(
                    (e - r).abs() <= tol.max(4.0 * f64::EPSILON * r.abs()),
                    "η = {eta}, order {order}: emitted {e} vs runtime {r}"
                );
            }
        }
    }
}

/// ∂u/∂x at the origin: the spec warns the law is extremely high-gain.
#[test]
fn control_gain_at_the_origin_is_huge() {
    let d = design::<SteamValve>(&paper_steam_valve());
    for (i, c) in d.controllers.iter().enumerate() {
        let grad: Vec<f64> = (0..4)
            .map(|k| {
                let h = 1e-9;
                let mut xp = [0.0; 4];
                let mut xm = [0.0; 4];
                xp[k] = h;
                xm[k] = -h;
                (c.control(&xp) - c.control(&xm)) / (2.0 * h)
            })
            .collect();
        let shown: Vec<String> = grad.iter().map(|g| format!("{g:.3e}")).collect();
        println!(
            "generator {}: ∂u/∂(δ, ω, P_m, X_e) at 0 = [{}]",
            i + 1,
            shown.join(", ")
        );
        assert!(grad[0].abs() > 1e6, "∂u/∂δ = {}", grad[0]);
    }
}
