//! The recursion proper (docs/theory.md §2): the z-block quantities, the
//! first virtual control ξ₁*, and steps m = 1..r up to the control u.

use super::{DesignSyms, PhiSyms, Step};
use crate::check::Budget;
use crate::lower::Ir;
use crate::sym::{Arena, Callee, Id, Rational};

/// The quantities every step reads: the states, `Pz`, `s`, `V0`, `φ'` and
/// the design values as expressions.
pub(super) struct ZBlock {
    /// `z₁…z_κ, ξ₁…ξ_r` as expressions.
    pub x: Vec<Id>,
    pub pz: Vec<Id>,
    /// `s = Bᵀ P z`.
    pub s: Id,
    /// `V0 = zᵀ P z`.
    pub v0: Id,
    /// `φ'(V0)`: a constant, or the call `φ'(V0)`.
    pub phi_p: Id,
    pub tau: Id,
    pub sum_rho: Id,
    pub half: Id,
    /// `1/(2τ)`, the weight of every disturbance split.
    pub inv_2tau: Id,
    epsilon: Id,
}

/// `Pz`, `s = BᵀPz`, `V0 = zᵀPz`, `φ'(V0)`.
pub(super) fn z_block(ir: &mut Ir, design: &DesignSyms) -> ZBlock {
    let kappa = ir.kappa;
    let a = &mut ir.arena;
    let x: Vec<Id> = ir.syms.states.iter().map(|&s| a.var(s)).collect();
    let z = &x[..kappa];
    let pz: Vec<Id> = (0..kappa)
        .map(|i| {
            let terms = (0..kappa)
                .map(|j| {
                    let pij = a.var(design.p[i][j]);
                    a.mul2(pij, z[j])
                })
                .collect();
            a.add(terms)
        })
        .collect();
    let s_terms: Vec<Id> = (0..kappa).map(|i| a.mul2(ir.b[i], pz[i])).collect();
    let s = a.add(s_terms);
    let v0_terms: Vec<Id> = (0..kappa).map(|i| a.mul2(z[i], pz[i])).collect();
    let v0 = a.add(v0_terms);
    let phi_p = match design.phi {
        PhiSyms::Linear { phi_p } => a.var(phi_p),
        PhiSyms::Sin { .. } => a.call(Callee::Phi(1), v0),
    };
    let epsilon = a.var(design.epsilon);
    let tau = a.var(design.tau);
    let sum_rho = a.var(design.sum_rho);
    let half = a.num(Rational::HALF);
    let two_tau = a.scale(Rational::int(2), tau);
    let inv_2tau = a.pow(two_tau, Rational::MINUS_ONE);
    ZBlock {
        x,
        pz,
        s,
        v0,
        phi_p,
        tau,
        sum_rho,
        half,
        inv_2tau,
        epsilon,
    }
}

/// The steps and the Young splits they count.
pub(super) struct Recursion {
    /// m = 1..r, then the control (m = r + 1).
    pub steps: Vec<Step>,
    pub n_d: usize,
    pub splits: Vec<usize>,
}

/// ξ₁*, then each step's `ξ_{m+1}*` from `ξ_m*`; the last is the control.
///
/// Each `ξ_{m+1}*` and each gradient `∂ξ_m*/∂x` is an emitted function of
/// its own (`xi_star_{m+1}` or `control`, `grad_xi_star_m`), so their sizes
/// summed so far are a lower bound of the expansion's estimate: held
/// against the budget after every step, they stop a runaway chain at the
/// step that overruns the budget, not after the last one.
pub(super) fn recursion(
    ir: &mut Ir,
    design: &DesignSyms,
    zb: &ZBlock,
    budget: &Budget,
) -> syn::Result<Recursion> {
    let mut xi_star = first_virtual_control(ir, zb);
    let mut n_d = usize::from(!ir.arena.is_zero(ir.k0));
    let mut splits: Vec<usize> = ir.level.iter().map(|&l| usize::from(l == 0)).collect();
    let mut steps: Vec<Step> = Vec::new();
    let mut emitted_so_far = 0;
    for m in 1..=ir.r {
        let prev_tilde = steps.last().and_then(|s: &Step| s.xi_tilde);
        let (step, next) = step(ir, design, zb, m, xi_star, prev_tilde);
        n_d += usize::from(step.kappa_d.is_some());
        for (si, &ks) in step.kappa_s.iter().enumerate() {
            splits[si] += usize::from(!ir.arena.is_zero(ks));
        }
        steps.push(step);
        xi_star = next;
        emitted_so_far += ir.arena.distinct_ops(&steps[m - 1].grad) + ir.arena.distinct_ops(&[xi_star]);
        budget.check_estimate(emitted_so_far)?;
    }
    steps.push(Step {
        xi_star,
        xi_tilde: None,
        grad: Vec::new(),
        theta: None,
        kappa_d: None,
        kappa_s: Vec::new(),
    });
    Ok(Recursion { steps, n_d, splits })
}

/// Step 0: `ξ₁* = −[ε s + φ' s (k₀²/(2τ) + ½ Σρ Σ g_s²)]`, eqs. (42), (72).
fn first_virtual_control(ir: &mut Ir, zb: &ZBlock) -> Id {
    let a = &mut ir.arena;
    let k0_sq = a.powi(ir.k0, 2);
    let d_term = a.mul2(k0_sq, zb.inv_2tau);
    let z_level: Vec<Id> = ir.z_coupling.iter().map(|&g| a.powi(g, 2)).collect();
    let z_level_sq = a.add(z_level);
    let delta_term = a.mul(vec![zb.half, zb.sum_rho, z_level_sq]);
    let bracket = a.add2(d_term, delta_term);
    let es = a.mul2(zb.epsilon, zb.s);
    let phis = a.mul(vec![zb.phi_p, zb.s, bracket]);
    let sum = a.add2(es, phis);
    a.neg(sum)
}

/// Step m: from `ξ_m*`, the step's quantities and `ξ_{m+1}*`:
/// `b_m ξ_{m+1}* = −c_m ξ̃_m − X_m − f_m + ϑ_m − ½ ξ̃_m Σρ Σ_ℓ κ²_{m,ℓ} − ξ̃_m (κᵈ_m)²/(2τ)`,
/// eqs. (49), (79), (84).
fn step(
    ir: &mut Ir,
    design: &DesignSyms,
    zb: &ZBlock,
    m: usize,
    xi_star: Id,
    prev_tilde: Option<Id>,
) -> (Step, Id) {
    let k = ir.kappa + m - 1; // index of ξ_m
    let a = &mut ir.arena;
    let xi_tilde = a.sub(zb.x[k], xi_star);
    let grad: Vec<Id> = (0..k).map(|j| a.diff(xi_star, ir.syms.states[j])).collect();
    // ϑ_m = Σ_j ∂ξ_m*/∂x_j · F_j
    let theta_terms: Vec<Id> = (0..k).map(|j| a.mul2(grad[j], ir.drift[j])).collect();
    let theta = a.add(theta_terms);
    // κᵈ_m = h_m − Σ_j ∂ξ_m*/∂x_j · E_j
    let kappa_d = through_step(a, &grad, &ir.dist[..k], ir.dist[k]);
    // κ_{m,s} = G_{k,s} − Σ_j ∂ξ_m*/∂x_j · G_{j,s}
    let kappa_s: Vec<Id> = (0..ir.syms.interconnections.len())
        .map(|si| {
            let column: Vec<Id> = (0..k).map(|j| ir.coupling[j][si]).collect();
            through_step(a, &grad, &column, ir.coupling[k][si])
        })
        .collect();
    // X_1 = φ' s; X_m = b_{m−1} ξ̃_{m−1}: cancels the previous step's cross term.
    let cross = match prev_tilde {
        None => a.mul2(zb.phi_p, zb.s),
        Some(t) => a.mul2(ir.gain[m - 2], t),
    };
    let cm = a.var(design.c[m - 1]);
    let kappa_sq: Vec<Id> = kappa_s.iter().map(|&ks| a.powi(ks, 2)).collect();
    let kappa_sq = a.add(kappa_sq);
    let kd_sq = a.powi(kappa_d, 2);
    let terms = vec![
        neg_mul(a, vec![cm, xi_tilde]),
        a.neg(cross),
        a.neg(ir.f[m - 1]),
        theta,
        neg_mul(a, vec![zb.half, xi_tilde, zb.sum_rho, kappa_sq]),
        neg_mul(a, vec![xi_tilde, kd_sq, zb.inv_2tau]),
    ];
    let rhs = a.add(terms);
    let next = a.div(rhs, ir.gain[m - 1]);
    let step = Step {
        xi_star,
        xi_tilde: Some(xi_tilde),
        grad,
        theta: Some(theta),
        kappa_d: (!a.is_zero(kappa_d)).then_some(kappa_d),
        kappa_s,
    };
    (step, next)
}

/// The coefficient of an exogenous input in ξ̃_m': its own coefficient
/// `own` less what reaches ξ_m* through the lower states, `Σ_j ∂ξ_m*/∂x_j · col_j`.
fn through_step(a: &mut Arena, grad: &[Id], column: &[Id], own: Id) -> Id {
    let terms: Vec<Id> = grad
        .iter()
        .zip(column)
        .map(|(&g, &c)| {
            let t = a.mul2(g, c);
            a.neg(t)
        })
        .chain([own])
        .collect();
    a.add(terms)
}

/// `−Π factors`.
fn neg_mul(a: &mut Arena, factors: Vec<Id>) -> Id {
    let t = a.mul(factors);
    a.neg(t)
}
