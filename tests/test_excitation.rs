//! The excitation loop (33) on the paper's data: what the paper prints and its
//! own formulas support must come back out of the model (docs/theory.md §5),
//! and the generated law must equal the closed form of docs/theory.md §3.

mod common;

use std::f64::consts::PI;

use common::*;
use pgdsl::{Design, Weighting};
use rand::Rng;
use systems::models::excitation::{Excitation, ExcitationBounds, ExcitationParams};

fn round4(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

/// P of (93), to the printed digits, from Table 1 through (39).
#[test]
fn riccati_solutions_match_93() {
    let d = paper_excitation_designed();
    let printed = [
        [[0.8043, 0.0043], [0.0043, 0.0043]],
        [[0.8055, 0.0055], [0.0055, 0.0055]],
    ];
    for (c, p) in d.controllers.iter().zip(printed) {
        for (row, printed_row) in c.gains.p.iter().zip(p) {
            for (v, pv) in row.iter().zip(printed_row) {
                assert_eq!(round4(*v), pv, "P = {:?}", c.gains.p);
            }
        }
    }
}

/// A and B of (93) from Table 1: A = [[0, 1], [0, −D/2H]], B = [0, −ω0/2H].
#[test]
fn model_matrices_match_93() {
    let d = paper_excitation_designed();
    let printed = [(-0.625, -39.27), (-0.2941, -30.8)];
    for (plan, (a22, b2)) in d.plans.iter().zip(printed) {
        assert_eq!(plan.a[(0, 1)], 1.0);
        assert!((plan.a[(1, 1)] - a22).abs() < 5e-5, "a22 = {}", plan.a[(1, 1)]);
        assert!((plan.b[(1, 0)] - b2).abs() < 0.05, "b2 = {}", plan.b[(1, 0)]);
    }
}

/// φ' of (54): l + (2/(ρ λmin(Q))) Σ_j max{γ_j1i, γ_j2i}², recomputed here
/// from the bound constants.
#[test]
fn weighting_slope_matches_54() {
    let subs = paper_excitation();
    let d = design::<Excitation>(&subs);
    for (i, c) in d.controllers.iter().enumerate() {
        let (design, _) = (&subs[i].1, ());
        let sum: f64 = subs
            .iter()
            .map(|(_, _, b)| b.gamma1[i].max(b.gamma2[i]).powi(2))
            .sum();
        let expected = design.l + 2.0 / (design.rho * 0.8) * sum;
        let Weighting::Linear { phi_p } = c.weighting() else {
            panic!("linear weighting expected")
        };
        assert!(
            (phi_p - expected).abs() <= 1e-12 * expected,
            "{phi_p} vs {expected}"
        );
        assert!(
            (phi_p - 107.25).abs() < 1e-9,
            "the paper's data give 107.25: {phi_p}"
        );
    }
}

/// μ in the paper's convention (60) is the printed 0.63/(2π); the L2 level is 2π times smaller.
#[test]
fn l2_gain_levels() {
    let d = paper_excitation_designed();
    let mu = d.solution.mu;
    assert_eq!(
        (mu.paper * 2.0 * PI * 100.0).round() / 100.0,
        0.63,
        "μ·2π = {}",
        mu.paper * 2.0 * PI
    );
    assert!((mu.l2 * 2.0 * PI - mu.paper).abs() < 1e-15);
    println!(
        "μ (paper convention) = {:.4}/(2π), μ (L2, |C|² = 1/4π²) = {:.5}",
        mu.paper * 2.0 * PI,
        mu.l2
    );
}

/// The closed form of docs/theory.md §3: with b = ω0/2H, a = D/2H,
/// K1 = ε + φ'k0²/(2τ), C = c + ½Σρ + σ²/(2τ) (σ = K1 b p22), S = T'd0:
/// g_δ = S b p12 (C K1 + φ'), g_ω = S [b p22 (C K1 + φ') + K1 b (p12 − a p22)],
/// g_P = S [−C + 1/T'd0 − K1 b² p22].
fn closed_form(c: &Excitation) -> [f64; 3] {
    let p = &c.params;
    let g = &c.gains;
    let Weighting::Linear { phi_p } = c.weighting() else {
        unreachable!()
    };
    let b = p.omega0 / (2.0 * p.h);
    let a = p.damping / (2.0 * p.h);
    let k0 = -2.0 * p.h / p.omega0;
    let k1 = g.epsilon + phi_p * k0 * k0 / (2.0 * g.tau);
    let sigma = k1 * b * g.p[1][1];
    let cc = g.c[0] + 0.5 * g.sum_rho + sigma * sigma / (2.0 * g.tau);
    let s = p.t_d0;
    [
        s * b * g.p[0][1] * (cc * k1 + phi_p),
        s * (b * g.p[1][1] * (cc * k1 + phi_p) + k1 * b * (g.p[0][1] - a * g.p[1][1])),
        s * (-cc + 1.0 / p.t_d0 - k1 * b * b * g.p[1][1]),
    ]
}

/// The generated law at the basis states (it is linear: φ' is constant).
fn gains(c: &Excitation) -> [f64; 3] {
    let e = |k: usize| {
        let mut x = [0.0; 3];
        x[k] = 1.0;
        c.control(&x)
    };
    [e(0), e(1), e(2)]
}

fn assert_close(a: [f64; 3], b: [f64; 3], what: &str) {
    for k in 0..3 {
        let rel = (a[k] - b[k]).abs() / b[k].abs();
        assert!(
            rel <= 1e-12,
            "{what}: gain {k}: {} vs {} (relative {rel:e})",
            a[k],
            b[k]
        );
    }
}

#[test]
fn generated_law_equals_closed_form_on_paper_data() {
    let d = paper_excitation_designed();
    for (i, c) in d.controllers.iter().enumerate() {
        let g = gains(c);
        assert_close(g, closed_form(c), "paper data");
        // Linear: the law at a general state is the gain combination.
        let x = [0.3, -1.7, 0.25];
        let lin = g[0] * x[0] + g[1] * x[1] + g[2] * x[2];
        assert!((c.control(&x) - lin).abs() <= 1e-12 * lin.abs().max(1.0));
        println!(
            "generator {}: derived v_f = {:.2} Δδ + {:.2} ω + {:.2} ΔP_e",
            i + 1,
            g[0],
            g[1],
            g[2]
        );
    }
}

#[test]
fn generated_law_equals_closed_form_on_random_parameters() {
    let mut rng = rng(2024);
    for _ in 0..200 {
        let n = rng.random_range(1..=4);
        let subs: Vec<(ExcitationParams, Design, ExcitationBounds)> = (0..n)
            .map(|_| {
                let p = ExcitationParams::new(
                    rng.random_range(2.0..10.0),
                    rng.random_range(0.0..6.0),
                    rng.random_range(100.0..400.0),
                    rng.random_range(2.0..10.0),
                );
                let q = rng.random_range(0.2..2.0);
                let design = Design {
                    q: Design::scaled_identity(2, q),
                    epsilon: rng.random_range(1.0..30.0),
                    rho: rng.random_range(0.01..1.0),
                    tau: rng.random_range(0.1..2.0),
                    l: rng.random_range(0.5..5.0),
                    c: vec![rng.random_range(0.01..2.0)],
                };
                let b = ExcitationBounds {
                    gamma1: (0..n).map(|_| rng.random_range(0.0..2.0)).collect(),
                    gamma2: (0..n).map(|_| rng.random_range(0.0..2.0)).collect(),
                };
                (p, design, b)
            })
            .collect();
        let d = design::<Excitation>(&subs);
        for c in &d.controllers {
            assert_close(gains(c), closed_form(c), "random parameters");
        }
    }
}

/// The printed gains (94) are not those of the derived law (docs/theory.md §6
/// explains why no choice of the design constants yields them). The derived
/// gains are printed beside (94); the assertion is the structural fact that
/// each derived gain is larger in magnitude — the factor T'd0 of (49), which
/// the printed set lacks, alone is 6.9 and 7.96.
#[test]
fn printed_gains_94_differ_from_the_derived_law() {
    let d = paper_excitation_designed();
    let file = systems::design_file::PAPER_EXCITATION.load().unwrap();
    let printed = file.printed_gains().expect("the paper's design file prints (94)");
    for (c, p) in d.controllers.iter().zip(printed) {
        let g = gains(c);
        println!("derived {g:.2?} vs printed (94) {p:?}");
        for k in 0..3 {
            assert!(
                g[k].abs() > p[k].abs(),
                "gain {k}: derived {} vs printed {}",
                g[k],
                p[k]
            );
        }
    }
}
