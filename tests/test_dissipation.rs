//! The dissipation inequalities hold with the worst admissible
//! interconnections (each Δ_s = ±β_s(z), the sign that hurts) and the worst
//! disturbance, at 10⁴ random global states of a 2-subsystem and a
//! 5-subsystem interconnection of every model: per subsystem, (50)/(73)/(80)/(83),
//! and after the domination step, (56)/(92). States include η > π/2.

mod common;

use common::*;
use systems::models::synthetic::*;
use systems::models::{Excitation, ReheatSteamValve, SteamValve, SteamValveAccel};

const STATES: usize = 10_000;

#[test]
fn excitation() {
    for d in [
        design::<Excitation>(&paper_excitation()),
        design::<Excitation>(&excitation_n(5)),
    ] {
        let slack = check_dissipation(&d, 11, STATES, 3.0, 3.0);
        println!(
            "excitation, {} subsystems: smallest relative slack {slack:e}",
            d.controllers.len()
        );
    }
}

#[test]
fn steam_valve() {
    for d in [
        design::<SteamValve>(&paper_steam_valve()),
        design::<SteamValve>(&steam_valve_n(5)),
    ] {
        let slack = check_dissipation(&d, 12, STATES, 3.0, 1.0);
        println!(
            "steam valve, {} subsystems: smallest relative slack {slack:e}",
            d.controllers.len()
        );
    }
}

#[test]
fn steam_valve_accel() {
    for n in [2, 5] {
        let d = design::<SteamValveAccel>(&steam_valve_accel_n(n));
        let slack = check_dissipation(&d, 18, STATES, 3.0, 1.0);
        println!("steam valve, accelerating power, {n} subsystems: smallest relative slack {slack:e}");
    }
}

#[test]
fn reheat_steam_valve() {
    for n in [2, 5] {
        let d = design::<ReheatSteamValve>(&reheat_n(n));
        let slack = check_dissipation(&d, 13, STATES, 3.0, 1.0);
        println!("reheat steam valve, {n} subsystems: smallest relative slack {slack:e}");
    }
}

#[test]
fn synthetic_r1_to_r4() {
    for n in [2, 5] {
        let s1 = check_dissipation(&design::<ChainR1>(&chain_r1(n)), 14, STATES, 3.0, 3.0);
        let s2 = check_dissipation(&design::<ChainR2>(&chain_r2(n)), 15, STATES, 3.0, 3.0);
        let s3 = check_dissipation(&design::<ChainR3>(&chain_r3(n)), 16, STATES, 3.0, 3.0);
        let s4 = check_dissipation(&design::<ChainR4>(&chain_r4(n)), 17, STATES, 3.0, 2.0);
        println!(
            "synthetic, {n} subsystems: smallest relative slacks r=1 {s1:e}, r=2 {s2:e}, r=3 {s3:e}, r=4 {s4:e}"
        );
    }
}

/// The check can fail: a controller with an extra destabilizing term
/// `u + k ξ̃_r` (here k b_r > 0) must violate the inequality somewhere.
#[test]
fn a_wrong_controller_is_caught() {
    use pgdsl::{Subsystem, Weighting, verify};

    struct Detuned<'a>(&'a Excitation);
    impl Subsystem for Detuned<'_> {
        fn info(&self) -> &'static pgdsl::ModelInfo {
            self.0.info()
        }
        fn control(&self, x: &[f64]) -> f64 {
            let tilde = x[2] - self.0.virtual_control(1, x);
            Subsystem::control(self.0, x) + 50.0 * tilde
        }
        fn virtual_control(&self, m: usize, x: &[f64]) -> f64 {
            if m == 2 {
                self.control(x)
            } else {
                self.0.virtual_control(m, x)
            }
        }
        fn virtual_control_gradient(&self, m: usize, x: &[f64]) -> Vec<f64> {
            self.0.virtual_control_gradient(m, x)
        }
        fn storage(&self, x: &[f64]) -> f64 {
            Subsystem::storage(self.0, x)
        }
        fn storage_gradient(&self, x: &[f64]) -> Vec<f64> {
            Subsystem::storage_gradient(self.0, x)
        }
        fn dissipation_bound(&self, x: &[f64], d: f64, i: f64) -> f64 {
            Subsystem::dissipation_bound(self.0, x, d, i)
        }
        fn dynamics(&self, x: &[f64], u: f64, delta: &[f64], d: f64) -> Vec<f64> {
            Subsystem::dynamics(self.0, x, u, delta, d)
        }
        fn weighting(&self) -> Weighting {
            Subsystem::weighting(self.0)
        }
    }

    let d = design::<Excitation>(&paper_excitation());
    let detuned: Vec<Detuned> = d.controllers.iter().map(Detuned).collect();
    let subs: Vec<&dyn Subsystem> = detuned.iter().map(|c| c as &dyn Subsystem).collect();
    let mut rng = rng(99);
    let violations = (0..1000)
        .filter(|_| {
            let x: Vec<Vec<f64>> = d
                .controllers
                .iter()
                .map(|c| random_state(&mut rng, c.info(), 3.0, 3.0))
                .collect();
            let ex = verify::worst_case(&subs, &d.plans, &x);
            !verify::dissipation(&subs, &d.plans, &d.solution, &x, &ex).holds(1e-10)
        })
        .count();
    assert!(
        violations > 100,
        "only {violations} of 1000 states caught the detuned controller"
    );
}
