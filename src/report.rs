//! The design report: P_i, φ_i, μ and the excitation gains from a design file.
