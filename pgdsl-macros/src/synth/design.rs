//! The symbols of the runtime design values: ε, τ, Σρ, c_m, P, Q, the
//! weighting constants, and the arguments of the emitted helpers.

use super::{DesignSyms, PhiSyms};
use crate::ast::WeightingKind;
use crate::lower::Ir;
use crate::sym::{Arena, Sym};

pub(super) fn design_syms(ir: &mut Ir, weighting: WeightingKind) -> DesignSyms {
    let kappa = ir.kappa;
    let a = &mut ir.arena;
    // Creation order is the order of the emitted `let`s.
    let epsilon = a.symbol("epsilon");
    let tau = a.symbol("tau");
    let sum_rho = a.symbol("sum_rho");
    let c: Vec<Sym> = (1..=ir.r).map(|m| a.symbol(&format!("c{m}"))).collect();
    let p = symmetric(a, kappa, "p");
    let q = symmetric(a, kappa, "q");
    let phi = match weighting {
        WeightingKind::Linear => PhiSyms::Linear {
            phi_p: a.symbol("phi_p"),
        },
        WeightingKind::Sin => PhiSyms::Sin {
            l: a.symbol("phi_l"),
            k: a.symbol("phi_k"),
            lambda_max: a.symbol("lambda_max"),
        },
    };
    DesignSyms {
        epsilon,
        tau,
        sum_rho,
        c,
        p,
        q,
        phi,
        d_arg: ir.syms.disturbance.unwrap_or_else(|| a.symbol("d")),
        interconnection_arg: a.symbol("interconnection"),
        v0_arg: a.symbol("v0"),
    }
}

/// A symmetric κ×κ matrix of symbols: the upper triangle (p11, p12, …, p22,
/// …), mirrored.
fn symmetric(a: &mut Arena, kappa: usize, letter: &str) -> Vec<Vec<Sym>> {
    let mut upper = std::collections::BTreeMap::new();
    for i in 0..kappa {
        for j in i..kappa {
            upper.insert((i, j), a.symbol(&format!("{letter}{}{}", i + 1, j + 1)));
        }
    }
    (0..kappa)
        .map(|i| (0..kappa).map(|j| upper[&(i.min(j), i.max(j))]).collect())
        .collect()
}
