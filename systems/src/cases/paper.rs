//! Numbers printed in the paper that are data rather than case files.

use std::sync::OnceLock;

use crate::design_file::PAPER_EXCITATION;

/// The printed excitation law (94): `v_fi = g_δ (δ_i − δ_i0) + g_ω ω_i + g_P (P_ei − P_mi0)`,
/// `[g_δ, g_ω, g_P]` per machine. Not reproducible from (49)/(54) (see `docs/theory.md` §6); it
/// is run as a plain linear law for comparison with the derived controller.
///
/// Read from the `[machines.printed]` rows of the shipped `data/design/paper_excitation.toml`
/// (embedded at compile time and checked by the tests), so the numbers exist in one place.
pub fn printed_excitation_gains_94() -> &'static [[f64; 3]] {
    static GAINS: OnceLock<Vec<[f64; 3]>> = OnceLock::new();
    GAINS.get_or_init(|| {
        let file = PAPER_EXCITATION.load().expect("the shipped design file is valid");
        file.machines
            .iter()
            .map(|m| {
                let g = m.printed.gains.as_deref().expect("the shipped file prints (94)");
                [g[0], g[1], g[2]]
            })
            .collect()
    })
}
