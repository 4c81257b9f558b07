//! Numbers printed in the paper that are data rather than case files.

/// The printed excitation law (94): `v_fi = g_δ (δ_i − δ_i0) + g_ω ω_i + g_P (P_ei − P_mi0)`,
/// `[g_δ, g_ω, g_P]` per machine. Not reproducible from (49)/(54) (see `ambiguities.md`); it
/// is run as a plain linear law for comparison with the derived controller.
pub const PRINTED_EXCITATION_GAINS_94: [[f64; 3]; 2] = [[19.68, 20.60, -93.81], [19.69, 21.45, -73.95]];
