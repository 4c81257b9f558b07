//! The generated controllers, pinned as code: a change of the synthesis
//! shows up here as a diff to review (`cargo insta review`), never silently.
//! Under `CI=true` a new or changed snapshot fails the test.

use systems::models::synthetic::{ChainR1, ChainR2};
use systems::models::{Excitation, ReheatSteamValve, SteamValve, SteamValveAccel};

#[test]
fn excitation_controller() {
    insta::assert_snapshot!("excitation", Excitation::SOURCE);
}

#[test]
fn steam_valve_controller() {
    insta::assert_snapshot!("steam_valve", SteamValve::SOURCE);
}

#[test]
fn steam_valve_accel_controller() {
    insta::assert_snapshot!("steam_valve_accel", SteamValveAccel::SOURCE);
}

#[test]
fn reheat_steam_valve_controller() {
    insta::assert_snapshot!("reheat_steam_valve", ReheatSteamValve::SOURCE);
}

/// The synthetic r = 1 and r = 2 models (the larger ones are checked
/// numerically; their sources are too long to review line by line).
#[test]
fn synthetic_controllers() {
    insta::assert_snapshot!("chain_r1", ChainR1::SOURCE);
    insta::assert_snapshot!("chain_r2", ChainR2::SOURCE);
}
