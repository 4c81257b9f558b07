//! Stage 4: the backstepping recursion of docs/theory.md §2, on symbols.
//!
//! Parameters, the Riccati solution `P`, `Q` and the design constants stay
//! symbols: only the structure is fixed at compile time, so one expansion
//! serves every machine. The recursion reads like the paper:
//!
//! ```text
//! ξ₁* = −[ε s + φ' s (k₀²/(2τ) + ½ Σρ Σ_{s∈Δ₀} g_s²)]                         (42), (72)
//! b_m ξ*_{m+1} = −c_m ξ̃_m − X_m − f_m + ϑ_m − ½ ξ̃_m Σρ Σ_ℓ κ²_{m,ℓ} − ξ̃_m (κᵈ_m)²/(2τ)   (49), (79), (84)
//! ```
//!
//! One file per part: the design symbols (`design`), the recursion itself
//! (`recursion`), the storage function and dissipation bound that certify it
//! (`certificate`), and the weighting φ with the derivatives it needs
//! (`weighting`).

mod certificate;
mod design;
mod recursion;
mod weighting;

use crate::ast::WeightingKind;
use crate::check::Budget;
use crate::lower::Ir;
use crate::sym::{Id, Sym};

/// Symbols of the runtime design values.
pub struct DesignSyms {
    pub epsilon: Sym,
    pub tau: Sym,
    pub sum_rho: Sym,
    /// `c_m`, m = 1..r.
    pub c: Vec<Sym>,
    /// `P` and `Q`, symmetric: `p[i][j]` and `p[j][i]` are one symbol.
    pub p: Vec<Vec<Sym>>,
    pub q: Vec<Vec<Sym>>,
    pub phi: PhiSyms,
    /// Arguments of the emitted `storage`, `dissipation_bound` and φ helpers.
    pub d_arg: Sym,
    pub interconnection_arg: Sym,
    pub v0_arg: Sym,
}

pub enum PhiSyms {
    /// φ(V0) = φ'·V0 with a constant slope.
    Linear { phi_p: Sym },
    /// φ'(V0) = l + K ϖ(√(V0/λmax(P))), eq. (90).
    Sin { l: Sym, k: Sym, lambda_max: Sym },
}

/// A number the expansion computes once, in f64, instead of every call.
pub struct Constant {
    pub sym: Sym,
    /// The name of the emitted `const`.
    pub name: &'static str,
    pub value: f64,
    /// What the number is (the emitted `const`'s doc comment).
    pub doc: String,
}

/// One step of the recursion, kept for naming and documentation.
pub struct Step {
    /// ξ_m* (for m = r + 1: the control u).
    pub xi_star: Id,
    /// ξ̃_m = ξ_m − ξ_m* (absent for u).
    pub xi_tilde: Option<Id>,
    /// ∂ξ_m*/∂x_k for the states x_m = (z, ξ₁…ξ_{m−1}).
    pub grad: Vec<Id>,
    /// ϑ_m = (∂ξ_m*/∂x_m)·F_m.
    pub theta: Option<Id>,
    /// κᵈ_m, the disturbance coefficient in ξ̃_m'.
    pub kappa_d: Option<Id>,
    /// κ_{m,s}, the coefficient of Δ_s in ξ̃_m', per interconnection.
    pub kappa_s: Vec<Id>,
}

pub struct Synthesis {
    pub design: DesignSyms,
    /// `P z`, `s = Bᵀ P z` and `V0 = zᵀ P z`.
    pub pz: Vec<Id>,
    pub s: Id,
    pub v0: Id,
    /// `φ'(V0)`.
    pub phi_p: Id,
    /// Steps m = 1..r (virtual controls) and m = r + 1 (the control).
    pub steps: Vec<Step>,
    /// `n^d`: Young splits of the disturbance.
    pub n_d: usize,
    /// `n^Δ` per interconnection: Young splits of its bound.
    pub splits: Vec<usize>,
    /// `W = φ(V0) + Σ ξ̃_m²` and its gradient.
    pub storage: Id,
    pub storage_grad: Vec<Id>,
    /// `−φ' zᵀQz − 2 Σ c_m ξ̃_m² + n^d τ d² + I`, eq. (50)/(80)/(83).
    pub dissipation: Id,
    /// The φ helpers that the emitted code calls: `(k, φ^(k)(v0_arg))`.
    pub phi_helpers: Vec<(u8, Id)>,
    /// The calls `φ^(k)(V0)` in the recursion, `k ≥ 2`: `(k, node)`.
    pub phi_calls: Vec<(u8, Id)>,
    /// Numbers folded at expansion time.
    pub constants: Vec<Constant>,
}

impl Synthesis {
    pub fn control(&self) -> Id {
        self.steps.last().expect("r ≥ 1").xi_star
    }

    /// The recursion's names for its intermediate quantities (`s`, `v0`,
    /// `xi_tilde_1`, …), in priority order: when two name one node, the
    /// first wins.
    pub fn names(&self, states: &[String], interconnections: &[String]) -> Vec<(Id, String)> {
        let mut out = vec![(self.s, "s".to_owned()), (self.v0, "v0".to_owned())];
        if matches!(self.design.phi, PhiSyms::Sin { .. }) {
            out.push((self.phi_p, "phi_p".to_owned()));
        }
        for &(k, id) in &self.phi_calls {
            out.push((id, format!("phi_{}", "p".repeat(k as usize))));
        }
        let r = self.steps.len() - 1;
        for (i, st) in self.steps[..r].iter().enumerate() {
            let m = i + 1;
            out.push((st.xi_star, format!("xi_star_{m}")));
            out.extend(st.xi_tilde.map(|t| (t, format!("xi_tilde_{m}"))));
            out.extend(st.theta.map(|t| (t, format!("theta_{m}"))));
        }
        for (i, &p) in self.pz.iter().enumerate() {
            out.push((p, format!("pz_{}", i + 1)));
        }
        for (i, st) in self.steps[..r].iter().enumerate() {
            let m = i + 1;
            for (j, &g) in st.grad.iter().enumerate() {
                out.push((g, format!("dxi_star_{m}_d{}", states[j])));
            }
            out.extend(st.kappa_d.map(|k| (k, format!("kappa_d_{m}"))));
            for (s, &k) in st.kappa_s.iter().enumerate() {
                out.push((k, format!("kappa_{m}_{}", interconnections[s])));
            }
        }
        out
    }
}

/// The recursion, step by step: the design symbols, the z-block quantities,
/// ξ₁*, steps 1..r, the certificate, and the weighting helpers.
/// Stops at the step whose virtual control alone is over the budget
/// (`Budget::check_estimate`).
pub fn synthesize(ir: &mut Ir, weighting: WeightingKind, budget: &Budget) -> syn::Result<Synthesis> {
    let design = design::design_syms(ir, weighting);
    let z_block = recursion::z_block(ir, &design);
    let rec = recursion::recursion(ir, &design, &z_block, budget)?;
    let cert = certificate::certificate(ir, &design, &z_block, &rec);
    let weighting = weighting::helpers(ir, &design, &rec, &cert);
    Ok(Synthesis {
        design,
        pz: z_block.pz,
        s: z_block.s,
        v0: z_block.v0,
        phi_p: z_block.phi_p,
        steps: rec.steps,
        n_d: rec.n_d,
        splits: rec.splits,
        storage: cert.storage,
        storage_grad: cert.storage_grad,
        dissipation: cert.dissipation,
        phi_helpers: weighting.helpers,
        phi_calls: weighting.calls,
        constants: weighting.constants,
    })
}
