//! Model instances written in the `backstepping!` DSL, each with the
//! paper's data as its reference case.

pub mod excitation;
pub mod steam_valve;

pub use excitation::{Excitation, ExcitationBounds, ExcitationParams};
pub use steam_valve::{SteamValve, SteamValveBounds, SteamValveParams};
