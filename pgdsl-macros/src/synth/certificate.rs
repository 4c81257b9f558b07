//! What certifies the recursion: the storage function
//! `W = φ(V0) + Σ ξ̃_m²` with its gradient, and the right-hand side of the
//! dissipation inequality `W' ≤ −φ' zᵀQz − 2 Σ c_m ξ̃_m² + n^d τ d² + I`.

use super::recursion::{Recursion, ZBlock};
use super::{DesignSyms, PhiSyms};
use crate::lower::Ir;
use crate::sym::{Callee, Id};

pub(super) struct Certificate {
    pub storage: Id,
    pub storage_grad: Vec<Id>,
    pub dissipation: Id,
}

pub(super) fn certificate(ir: &mut Ir, design: &DesignSyms, zb: &ZBlock, rec: &Recursion) -> Certificate {
    let (storage, storage_grad) = storage(ir, design, zb, rec);
    let dissipation = dissipation(ir, design, zb, rec);
    Certificate {
        storage,
        storage_grad,
        dissipation,
    }
}

/// `W = φ(V0) + Σ ξ̃_m²`, eqs. (44), (51), (85), and `∂W/∂x`.
fn storage(ir: &mut Ir, design: &DesignSyms, zb: &ZBlock, rec: &Recursion) -> (Id, Vec<Id>) {
    let a = &mut ir.arena;
    let phi_v0 = match design.phi {
        PhiSyms::Linear { phi_p } => {
            let v = a.var(phi_p);
            a.mul2(v, zb.v0)
        }
        PhiSyms::Sin { .. } => a.call(Callee::Phi(0), zb.v0),
    };
    let mut w_terms = vec![phi_v0];
    for st in &rec.steps[..ir.r] {
        let t = st.xi_tilde.expect("virtual step");
        w_terms.push(a.powi(t, 2));
    }
    let storage = a.add(w_terms);
    let grad = ir.syms.states.iter().map(|&x| a.diff(storage, x)).collect();
    (storage, grad)
}

/// `−φ' zᵀQz − 2 Σ c_m ξ̃_m² + n^d τ d² + I`, eqs. (50), (80), (83).
fn dissipation(ir: &mut Ir, design: &DesignSyms, zb: &ZBlock, rec: &Recursion) -> Id {
    let kappa = ir.kappa;
    let a = &mut ir.arena;
    let z = &zb.x[..kappa];
    let mut zqz_terms = Vec::new();
    for i in 0..kappa {
        for j in 0..kappa {
            let qij = a.var(design.q[i][j]);
            zqz_terms.push(a.mul(vec![qij, z[i], z[j]]));
        }
    }
    let zqz = a.add(zqz_terms);
    let t = a.mul2(zb.phi_p, zqz);
    let mut dis = vec![a.neg(t)];
    for (m, st) in rec.steps[..ir.r].iter().enumerate() {
        let cm = a.var(design.c[m]);
        let t2 = a.powi(st.xi_tilde.expect("virtual step"), 2);
        let m2 = a.int(-2);
        dis.push(a.mul(vec![m2, cm, t2]));
    }
    let dv = a.var(design.d_arg);
    let d2 = a.powi(dv, 2);
    let nd = a.int(rec.n_d as i128);
    dis.push(a.mul(vec![nd, zb.tau, d2]));
    dis.push(a.var(design.interconnection_arg));
    a.add(dis)
}
