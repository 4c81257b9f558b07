//! Every generated law in its partially evaluated form (the state part,
//! reading the coefficients `new` evaluated once) equals its readable form
//! (the law as the recursion writes it) to 1e-13 relative, at random states
//! of every shipped model: the control, the virtual controls and their
//! gradients, the storage function and its gradient, the dissipation bound,
//! the model's right-hand side and the weighting helpers. The states are
//! those of the gradient checks (`test_derivatives`: same seeds, scales and
//! draws), with the knee of a sin-type weighting included.

mod common;

use common::*;
use std::f64::consts::FRAC_PI_2;

use pgdsl::{Designed, Model, Weighting};
use rand::Rng;
use systems::models::synthetic::*;
use systems::models::{Excitation, ReheatSteamValve, SteamValve, SteamValveAccel};

const TOL: f64 = 1e-13;
const STATES: usize = 300;

/// The differences of each function over all states: normwise, the
/// largest difference over the largest readable value (a value near zero
/// at one state, `K₁δ + K₂ω` with δ and ω nearly cancelling, has no
/// pointwise relative accuracy in either form).
#[derive(Default)]
struct Agreement {
    /// Function → (largest |difference|, largest |readable value|).
    by_function: std::collections::BTreeMap<&'static str, (f64, f64)>,
}

impl Agreement {
    fn add(&mut self, what: &'static str, fast: &[f64], readable: &[f64]) {
        let e = self.by_function.entry(what).or_default();
        for (a, b) in fast.iter().zip(readable) {
            assert!(a.is_finite() == b.is_finite(), "{what}: {a} vs {b}");
            e.0 = e.0.max((a - b).abs());
            e.1 = e.1.max(b.abs());
        }
    }

    /// Asserts the tolerance; returns the worst relative difference and its function.
    fn check(&self, model: &str) -> (f64, &'static str) {
        let mut worst = (0.0, "");
        for (&what, &(diff, scale)) in &self.by_function {
            let rel = if scale == 0.0 { diff } else { diff / scale };
            assert!(rel <= TOL, "{model} {what}: relative difference {rel:e}");
            if rel > worst.0 {
                worst = (rel, what);
            }
        }
        worst
    }
}

/// The states `check_gradients` draws from `seed`: `STATES` per subsystem
/// away from the knee η = π/2 of a sin-type weighting, and the ones it
/// skipped there.
fn states<M: Model>(d: &Designed<M>, seed: u64, z: f64, xi: f64) -> Vec<(usize, Vec<f64>)> {
    let mut rng = rng(seed);
    let mut out = Vec::new();
    for (i, c) in d.controllers.iter().enumerate() {
        let sin = matches!(c.weighting(), Weighting::Sin { .. });
        let mut tested = 0;
        while tested < STATES {
            let x = random_state(&mut rng, c.info(), z, xi);
            if !(sin && (eta(d, i, &x) - FRAC_PI_2).abs() < 0.02) {
                tested += 1;
            }
            out.push((i, x));
        }
    }
    out
}

/// The helpers' argument, on both sides of their knee: `|x|²`.
fn v0(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// Compares the listed functions of one model pairwise, `f` against
/// `f_readable`: scalar laws of the state, array laws of the state, the
/// weighting helpers, then the dissipation bound and the dynamics.
macro_rules! agreement {
    (
        $model:ty, $subs:expr, seed = $seed:expr, scales = ($z:expr, $xi:expr),
        scalars = [$($s:ident / $sr:ident),*],
        arrays = [$($a:ident / $ar:ident),*],
        helpers = [$($h:ident / $hr:ident),*]
    ) => {{
        let d = design::<$model>(&$subs);
        // The other arguments of the dissipation bound and the dynamics.
        let mut rng = rng(1000 + $seed);
        let mut agreement = Agreement::default();
        let n_inter = <$model as Model>::INFO.interconnections.len();
        for (i, x) in states(&d, $seed, $z, $xi) {
            let c = &d.controllers[i];
            let x = x.as_slice().try_into().expect("the model's state");
            $( agreement.add(stringify!($s), &[c.$s(x)], &[c.$sr(x)]); )*
            $( agreement.add(stringify!($a), &c.$a(x), &c.$ar(x)); )*
            $( agreement.add(stringify!($h), &[c.$h(v0(x))], &[c.$hr(v0(x))]); )*
            let (dist, inter) = (rng.random_range(-1.0..1.0), rng.random_range(0.0..2.0));
            agreement.add(
                "dissipation_bound",
                &[c.dissipation_bound(x, dist, inter)],
                &[c.dissipation_bound_readable(x, dist, inter)],
            );
            let u = rng.random_range(-5.0..5.0);
            let inters: Vec<f64> = (0..n_inter).map(|_| rng.random_range(-1.0..1.0)).collect();
            let inters = inters.as_slice().try_into().expect("the interconnections");
            agreement.add(
                "dynamics",
                &c.dynamics(x, u, inters, dist),
                &c.dynamics_readable(x, u, inters, dist),
            );
        }
        let name = <$model as Model>::INFO.name;
        let (rel, what) = agreement.check(name);
        println!("{name}: worst relative difference {rel:e} ({what})");
    }};
}

#[test]
fn excitation() {
    agreement!(
        Excitation,
        paper_excitation(),
        seed = 1,
        scales = (2.5, 2.0),
        scalars = [
            control / control_readable,
            xi_star_1 / xi_star_1_readable,
            storage / storage_readable
        ],
        arrays = [
            grad_xi_star_1 / grad_xi_star_1_readable,
            storage_gradient / storage_gradient_readable
        ],
        helpers = []
    );
}

#[test]
fn steam_valve() {
    agreement!(
        SteamValve,
        paper_steam_valve(),
        seed = 2,
        scales = (2.5, 1.0),
        scalars = [
            control / control_readable,
            xi_star_1 / xi_star_1_readable,
            xi_star_2 / xi_star_2_readable,
            storage / storage_readable
        ],
        arrays = [
            grad_xi_star_1 / grad_xi_star_1_readable,
            grad_xi_star_2 / grad_xi_star_2_readable,
            storage_gradient / storage_gradient_readable
        ],
        helpers = [
            phi / phi_readable,
            phi_d1 / phi_d1_readable,
            phi_d2 / phi_d2_readable,
            phi_d3 / phi_d3_readable
        ]
    );
}

#[test]
fn steam_valve_accel() {
    agreement!(
        SteamValveAccel,
        steam_valve_accel_n(2),
        seed = 4,
        scales = (2.5, 1.0),
        scalars = [
            control / control_readable,
            xi_star_1 / xi_star_1_readable,
            storage / storage_readable
        ],
        arrays = [
            grad_xi_star_1 / grad_xi_star_1_readable,
            storage_gradient / storage_gradient_readable
        ],
        helpers = []
    );
}

#[test]
fn reheat_steam_valve() {
    agreement!(
        ReheatSteamValve,
        reheat_n(2),
        seed = 3,
        scales = (2.5, 1.0),
        scalars = [
            control / control_readable,
            xi_star_1 / xi_star_1_readable,
            xi_star_2 / xi_star_2_readable,
            xi_star_3 / xi_star_3_readable,
            storage / storage_readable
        ],
        arrays = [
            grad_xi_star_1 / grad_xi_star_1_readable,
            grad_xi_star_2 / grad_xi_star_2_readable,
            grad_xi_star_3 / grad_xi_star_3_readable,
            storage_gradient / storage_gradient_readable
        ],
        helpers = [
            phi / phi_readable,
            phi_d1 / phi_d1_readable,
            phi_d2 / phi_d2_readable,
            phi_d3 / phi_d3_readable,
            phi_d4 / phi_d4_readable
        ]
    );
}

#[test]
fn synthetic_r1_r2() {
    agreement!(
        ChainR1,
        chain_r1(2),
        seed = 4,
        scales = (2.5, 2.0),
        scalars = [
            control / control_readable,
            xi_star_1 / xi_star_1_readable,
            storage / storage_readable
        ],
        arrays = [
            grad_xi_star_1 / grad_xi_star_1_readable,
            storage_gradient / storage_gradient_readable
        ],
        helpers = [
            phi / phi_readable,
            phi_d1 / phi_d1_readable,
            phi_d2 / phi_d2_readable
        ]
    );
    agreement!(
        ChainR2,
        chain_r2(2),
        seed = 5,
        scales = (2.0, 2.0),
        scalars = [
            control / control_readable,
            xi_star_1 / xi_star_1_readable,
            xi_star_2 / xi_star_2_readable,
            storage / storage_readable
        ],
        arrays = [
            grad_xi_star_1 / grad_xi_star_1_readable,
            grad_xi_star_2 / grad_xi_star_2_readable,
            storage_gradient / storage_gradient_readable
        ],
        helpers = []
    );
}

#[test]
fn synthetic_r3_r4() {
    agreement!(
        ChainR3,
        chain_r3(2),
        seed = 6,
        scales = (2.0, 2.0),
        scalars = [
            control / control_readable,
            xi_star_1 / xi_star_1_readable,
            xi_star_2 / xi_star_2_readable,
            xi_star_3 / xi_star_3_readable,
            storage / storage_readable
        ],
        arrays = [
            grad_xi_star_1 / grad_xi_star_1_readable,
            grad_xi_star_2 / grad_xi_star_2_readable,
            grad_xi_star_3 / grad_xi_star_3_readable,
            storage_gradient / storage_gradient_readable
        ],
        helpers = []
    );
    agreement!(
        ChainR4,
        chain_r4(2),
        seed = 7,
        scales = (2.5, 1.0),
        scalars = [
            control / control_readable,
            xi_star_1 / xi_star_1_readable,
            xi_star_2 / xi_star_2_readable,
            xi_star_3 / xi_star_3_readable,
            xi_star_4 / xi_star_4_readable,
            storage / storage_readable
        ],
        arrays = [
            grad_xi_star_1 / grad_xi_star_1_readable,
            grad_xi_star_2 / grad_xi_star_2_readable,
            grad_xi_star_3 / grad_xi_star_3_readable,
            grad_xi_star_4 / grad_xi_star_4_readable,
            storage_gradient / storage_gradient_readable
        ],
        helpers = [
            phi / phi_readable,
            phi_d1 / phi_d1_readable,
            phi_d2 / phi_d2_readable,
            phi_d3 / phi_d3_readable,
            phi_d4 / phi_d4_readable,
            phi_d5 / phi_d5_readable
        ]
    );
}
