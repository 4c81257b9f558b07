//! What the emitted documentation cites. The paper's own loops
//! (`#[paper(excitation)]`, `#[paper(steam_valve)]`) cite its numbered
//! equations; every other model cites the general recursion in
//! docs/theory.md, whose sections mirror the derivation.

use crate::check::Cite;

/// A quantity the documentation of the emitted items refers to.
#[derive(Clone, Copy)]
pub enum Quantity {
    /// The z-block `z' = A z + B […]`.
    ZBlock,
    /// The output `y = C z`.
    Output,
    /// ξ₁*.
    FirstVirtualControl,
    /// ξ_m*, m ≥ 2.
    VirtualControl,
    /// The control u.
    Control,
    /// W.
    Storage,
    /// The dissipation inequality.
    Dissipation,
    /// The constant slope φ' of a linear weighting.
    LinearSlope,
    /// `φ' = l + K ϖ(η)`.
    SinSlope,
    /// ϖ.
    Varpi,
    /// `η = √(V0/λmax)`.
    Eta,
}

/// The reference for `q`: "eq. (42)" or "docs/theory.md §2".
pub fn cite(c: Cite, q: Quantity) -> &'static str {
    use Quantity::*;
    match (c, q) {
        (Cite::Excitation, ZBlock) => "eq. (33)",
        (Cite::Excitation, Output) => "eq. (35)",
        (Cite::Excitation, FirstVirtualControl) => "eq. (42)",
        (Cite::Excitation, Control) => "eq. (49)",
        (Cite::Excitation, Storage) => "eqs. (44), (51)",
        (Cite::Excitation, Dissipation) => "eq. (50)",
        (Cite::Excitation, LinearSlope) => "eq. (54)",
        (Cite::SteamValve, ZBlock) => "eq. (63)",
        (Cite::SteamValve, Output) => "eq. (65)",
        (Cite::SteamValve, FirstVirtualControl) => "eq. (72)",
        (Cite::SteamValve, VirtualControl) => "eq. (79)",
        (Cite::SteamValve, Control) => "eq. (84)",
        (Cite::SteamValve, Storage) => "eq. (85)",
        (Cite::SteamValve, Dissipation) => "eq. (83)",
        (Cite::SteamValve, SinSlope) => "eq. (90)",
        (Cite::SteamValve, Varpi) => "eq. (87)",
        (Cite::SteamValve, Eta) => "eq. (88)",
        (_, ZBlock | Output) => "docs/theory.md §1",
        (_, LinearSlope | SinSlope | Varpi | Eta) => "docs/theory.md §2, step r+1",
        (_, _) => "docs/theory.md §2",
    }
}
