//! Every emitted partial derivative ∂ξ_m*/∂x and ∂W/∂x agrees with central
//! finite differences (Richardson-extrapolated) at random states, for every
//! model: relative error ≤ 1e-7 (normwise per gradient). For the sin-type
//! weightings the states straddle the switching surface η = π/2 (both sides
//! are required) but keep a distance of 0.02 from it.

mod common;

use common::*;
use systems::models::synthetic::*;
use systems::models::{Excitation, ReheatSteamValve, SteamValve, SteamValveAccel};

const TOL: f64 = 1e-7;
const STATES: usize = 300;

#[test]
fn excitation() {
    let worst = check_gradients(
        &design::<Excitation>(&paper_excitation()),
        1,
        STATES,
        2.5,
        2.0,
        TOL,
    );
    println!("excitation: worst relative error {worst:e}");
}

#[test]
fn steam_valve() {
    let worst = check_gradients(
        &design::<SteamValve>(&paper_steam_valve()),
        2,
        STATES,
        2.5,
        1.0,
        TOL,
    );
    println!("steam valve: worst relative error {worst:e}");
}

#[test]
fn steam_valve_accel() {
    let worst = check_gradients(
        &design::<SteamValveAccel>(&steam_valve_accel_n(2)),
        5,
        STATES,
        2.5,
        1.0,
        TOL,
    );
    println!("steam valve, accelerating power: worst relative error {worst:e}");
}

#[test]
fn reheat_steam_valve() {
    let worst = check_gradients(
        &design::<ReheatSteamValve>(&reheat_n(2)),
        3,
        STATES,
        2.5,
        1.0,
        TOL,
    );
    println!("reheat steam valve: worst relative error {worst:e}");
}

#[test]
fn synthetic_r1_to_r4() {
    for (name, worst) in [
        (
            "r = 1",
            check_gradients(&design::<ChainR1>(&chain_r1(2)), 4, STATES, 2.5, 2.0, TOL),
        ),
        (
            "r = 2",
            check_gradients(&design::<ChainR2>(&chain_r2(2)), 5, STATES, 2.0, 2.0, TOL),
        ),
        (
            "r = 3",
            check_gradients(&design::<ChainR3>(&chain_r3(2)), 6, STATES, 2.0, 2.0, TOL),
        ),
        (
            "r = 4",
            check_gradients(&design::<ChainR4>(&chain_r4(2)), 7, STATES, 2.5, 1.0, TOL),
        ),
    ] {
        println!("synthetic {name}: worst relative error {worst:e}");
    }
}
