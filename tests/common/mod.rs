//! Shared harness: reference interconnections of every model, random states,
//! and the generic gradient and dissipation checks (`pgdsl::verify`).
#![allow(dead_code)]

pub mod cli;
pub mod energy;

use std::f64::consts::FRAC_PI_2;

use pgdsl::{Design, Designed, Model, Subsystem, Weighting, interconnect, verify};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Designs an interconnection, panicking with the design error (tests only).
pub fn design<M: Model>(subs: &[(M::Params, Design, M::Bounds)]) -> Designed<M> {
    interconnect::<M>(subs).unwrap_or_else(|e| panic!("design of {} failed: {e}", M::INFO.name))
}

/// A random state: z-block entries in `±z_scale`, chain entries in `±xi_scale`.
pub fn random_state(rng: &mut ChaCha8Rng, info: &pgdsl::ModelInfo, z_scale: f64, xi_scale: f64) -> Vec<f64> {
    (0..info.kappa + info.r)
        .map(|k| {
            let s = if k < info.kappa { z_scale } else { xi_scale };
            rng.random_range(-s..s)
        })
        .collect()
}

/// η(V0) = √(V0/λmax(P)) of eq. (88) for subsystem `i` at `x`.
pub fn eta<M: Model>(d: &Designed<M>, i: usize, x: &[f64]) -> f64 {
    let sol = &d.solution.subsystems[i];
    let k = d.plans[i].info.kappa;
    let z = nalgebra::DVector::from_column_slice(&x[..k]);
    let v0 = (z.transpose() * &sol.p * &z)[(0, 0)];
    (v0 / sol.lambda_max_p).sqrt()
}

/// Checks every emitted gradient against central differences at `count`
/// random states of each subsystem. With a sin-type weighting the states
/// near the switching surface η = π/2 are skipped (φ'' jumps there, so a
/// difference quotient across it is meaningless), and both sides are
/// required to have been visited. Returns the worst error seen.
pub fn check_gradients<M: Model>(
    d: &Designed<M>,
    seed: u64,
    count: usize,
    z_scale: f64,
    xi_scale: f64,
    tol: f64,
) -> f64 {
    let mut rng = rng(seed);
    let mut worst: f64 = 0.0;
    let (mut inside, mut outside) = (0, 0);
    for (i, c) in d.controllers.iter().enumerate() {
        let sin = matches!(c.weighting(), Weighting::Sin { .. });
        let mut tested = 0;
        while tested < count {
            let x = random_state(&mut rng, c.info(), z_scale, xi_scale);
            if sin {
                let e = eta(d, i, &x);
                if (e - FRAC_PI_2).abs() < 0.02 {
                    continue;
                }
                if e < FRAC_PI_2 { inside += 1 } else { outside += 1 }
            }
            for g in verify::gradient_errors(c, &x, 1e-4) {
                assert!(
                    g.error <= tol,
                    "{} subsystem {}: {} relative error {:e} at {x:?}",
                    M::INFO.name,
                    i + 1,
                    g.function,
                    g.error
                );
                worst = worst.max(g.error);
            }
            tested += 1;
        }
        if sin {
            assert!(
                inside > count / 20 && outside > count / 20,
                "both sides of η = π/2: {inside} / {outside}"
            );
        }
    }
    worst
}

/// Checks the dissipation inequalities of every subsystem (50)/(83) and of
/// the interconnection after domination (56)/(92) at `count` random global
/// states, against the worst admissible interconnections and disturbances.
/// Returns the smallest relative slack (≥ 0 up to rounding).
pub fn check_dissipation<M: Model>(
    d: &Designed<M>,
    seed: u64,
    count: usize,
    z_scale: f64,
    xi_scale: f64,
) -> f64 {
    let mut rng = rng(seed);
    let subs: Vec<&dyn Subsystem> = d.controllers.iter().map(|c| c as &dyn Subsystem).collect();
    let mut worst = f64::INFINITY;
    let mut beyond_knee = 0;
    for _ in 0..count {
        let x: Vec<Vec<f64>> = d
            .controllers
            .iter()
            .map(|c| random_state(&mut rng, c.info(), z_scale, xi_scale))
            .collect();
        beyond_knee += (0..x.len()).filter(|&i| eta(d, i, &x[i]) > FRAC_PI_2).count();
        let ex = verify::worst_case(&subs, &d.plans, &x);
        let r = verify::dissipation(&subs, &d.plans, &d.solution, &x, &ex);
        assert!(
            r.holds(1e-10),
            "{}: dissipation fails at {x:?}: slacks {:?}, total {:e}, scale {:e}",
            M::INFO.name,
            r.subsystem_slack,
            r.total_slack,
            r.scale
        );
        let rel = r
            .subsystem_slack
            .iter()
            .chain([&r.total_slack])
            .fold(f64::INFINITY, |m, s| m.min(s / r.scale));
        worst = worst.min(rel);
    }
    assert!(beyond_knee > 0, "some states must have η > π/2");
    worst
}

use systems::models::excitation::{self, Excitation, ExcitationBounds, ExcitationParams};
use systems::models::reheat::{self, ReheatSteamValveBounds, ReheatSteamValveParams};
use systems::models::steam_valve::{self, SteamValveBounds, SteamValveParams};
use systems::models::steam_valve_accel::{SteamValveAccelBounds, SteamValveAccelParams};

/// ω0 of Table 1.
pub const OMEGA0: f64 = 314.159;

/// Table 1 machines as (H, D, T'd0).
pub const TABLE_1: [(f64, f64, f64); 2] = [(4.0, 5.0, 6.9), (5.1, 3.0, 7.96)];

/// The paper's excitation design: Table 1, (93), Section 5.1.
pub fn paper_excitation() -> Vec<(ExcitationParams, Design, ExcitationBounds)> {
    let gamma = [(0.7817, 1.4), (0.9662, 1.5)];
    TABLE_1
        .iter()
        .zip(gamma)
        .map(|(&(h, d, t), (g1, g2))| {
            (
                ExcitationParams::new(h, d, OMEGA0, t),
                excitation::paper_design(),
                ExcitationBounds {
                    gamma1: vec![g1; 2],
                    gamma2: vec![g2; 2],
                },
            )
        })
        .collect()
}

pub fn steam_params(h: f64, d: f64) -> SteamValveParams {
    SteamValveParams {
        h,
        damping: d,
        omega0: OMEGA0,
        t_m: 0.35,
        k_m: 1.0,
        t_e: 0.1,
        r: 0.05,
        k_e: 1.0,
    }
}

/// The paper's steam-valve design: Table 1, (101), Section 5.2.
pub fn paper_steam_valve() -> Vec<(SteamValveParams, Design, SteamValveBounds)> {
    TABLE_1
        .iter()
        .zip([1.4, 1.5])
        .map(|(&(h, d, _), g)| {
            (
                steam_params(h, d),
                steam_valve::paper_design(),
                SteamValveBounds { g_sin: vec![g; 2] },
            )
        })
        .collect()
}

/// `n` machines varied around Table 1 (H, D, T'd0 and the bound constants
/// scaled per machine), for larger interconnections.
pub fn varied_machines(n: usize) -> Vec<(f64, f64, f64, f64)> {
    (0..n)
        .map(|i| {
            let (h, d, t) = TABLE_1[i % 2];
            let s = 1.0 + 0.15 * i as f64;
            (h * s, d / s, t * (1.0 + 0.05 * i as f64), 1.0 + 0.1 * i as f64)
        })
        .collect()
}

pub fn excitation_n(n: usize) -> Vec<(ExcitationParams, Design, ExcitationBounds)> {
    varied_machines(n)
        .into_iter()
        .map(|(h, d, t, s)| {
            (
                ExcitationParams::new(h, d, OMEGA0, t),
                excitation::paper_design(),
                ExcitationBounds {
                    gamma1: vec![0.78 * s; n],
                    gamma2: vec![1.4 * s; n],
                },
            )
        })
        .collect()
}

pub fn steam_valve_n(n: usize) -> Vec<(SteamValveParams, Design, SteamValveBounds)> {
    varied_machines(n)
        .into_iter()
        .map(|(h, d, _, s)| {
            (
                steam_params(h, d),
                steam_valve::paper_design(),
                SteamValveBounds {
                    g_sin: vec![1.4 * s; n],
                },
            )
        })
        .collect()
}

/// The valve loop in accelerating-power coordinates (docs/theory.md §9) on the steam-valve
/// machines: the excitation loop's constants of Section 5.1 (r = 1 like it), a sin and a
/// linear term on every machine.
pub fn steam_valve_accel_n(n: usize) -> Vec<(SteamValveAccelParams, Design, SteamValveAccelBounds)> {
    steam_valve_n(n)
        .into_iter()
        .map(|(p, _, b)| {
            (
                SteamValveAccelParams {
                    h: p.h,
                    damping: p.damping,
                    omega0: p.omega0,
                    t_m: p.t_m,
                    k_m: p.k_m,
                },
                excitation::paper_design(),
                SteamValveAccelBounds {
                    h_sin: b.g_sin.iter().map(|g| g / p.t_m).collect(),
                    h_lin: b.g_sin,
                },
            )
        })
        .collect()
}

/// The reheat loop's reference case: the steam-valve machines with T_RH = 7 s.
pub fn reheat_n(n: usize) -> Vec<(ReheatSteamValveParams, Design, ReheatSteamValveBounds)> {
    steam_valve_n(n)
        .into_iter()
        .map(|(p, _, b)| {
            (
                ReheatSteamValveParams::with_reheater(&p, 7.0),
                reheat::paper_design(),
                ReheatSteamValveBounds { g_sin: b.g_sin },
            )
        })
        .collect()
}

pub fn paper_excitation_designed() -> Designed<Excitation> {
    design(&paper_excitation())
}
