//! Model instances written in the `backstepping!` DSL, each with a
//! reference case: the paper's excitation (33) and steam-valve (63) loops,
//! a reheat steam-valve loop (r = 3), and synthetic models for r = 1…4.

pub mod excitation;
pub mod reheat;
pub mod steam_valve;
pub mod steam_valve_accel;
pub mod synthetic;

pub use excitation::{Excitation, ExcitationBounds, ExcitationParams};
pub use reheat::{ReheatSteamValve, ReheatSteamValveBounds, ReheatSteamValveParams};
pub use steam_valve::{SteamValve, SteamValveBounds, SteamValveParams};
pub use steam_valve_accel::{SteamValveAccel, SteamValveAccelBounds, SteamValveAccelParams};
