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

use crate::ast::WeightingKind;
use crate::lower::Ir;
use crate::sym::{Callee, Cmp, Id, Rational, Sym};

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
}

pub struct Synthesis {
    pub design: DesignSyms,
    /// `s = Bᵀ P z` and `V0 = zᵀ P z`.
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
}

impl Synthesis {
    pub fn control(&self) -> Id {
        self.steps.last().expect("r ≥ 1").xi_star
    }
}

/// Terms kept of the series of `F(x) = ϖ(√x) = sin²√x / x` and of its
/// integral. On the whole first piece `x ≤ π²/4` the eighteenth term is below
/// 1e-27 of the sum, and the series' derivatives stay within an ulp or two —
/// unlike the closed form, whose derivatives cancel catastrophically near 0
/// (measured: up to 4·10⁸ ulp) and still lose ~15 ulp at the knee.
const SERIES_TERMS: i128 = 18;

/// `F(x) = Σ_{k≥0} (−1)^k 2^{2k+1} x^k / (2k+2)!`, by the exact recurrence
/// `c_{k+1} = −4 c_k / ((2k+3)(2k+4))` (factorials overflow i128; the
/// reduced coefficients do not).
fn f_series() -> Vec<Rational> {
    let mut c = Rational::ONE;
    let mut out = Vec::new();
    for k in 0..SERIES_TERMS {
        out.push(c);
        let den = Rational::int((2 * k + 3) * (2 * k + 4));
        c = c
            .mul(Rational::int(-4))
            .and_then(|v| v.div(den))
            .expect("series coefficient fits");
    }
    out
}

/// `G(x) = ∫₀ˣ F = Cin(2√x) = Σ_{k≥1} (−1)^{k+1} 4^k x^k / (2k (2k)!)`, an
/// entire series, by `g_{k+1} = −8k g_k / ((2k+1)(2k+2)²)`.
fn g_series() -> Vec<Rational> {
    let mut g = Rational::ONE;
    let mut out = vec![Rational::ZERO];
    for k in 1..=SERIES_TERMS {
        out.push(g);
        let den = Rational::int((2 * k + 1) * (2 * k + 2) * (2 * k + 2));
        g = g
            .mul(Rational::int(-8 * k))
            .and_then(|v| v.div(den))
            .expect("series coefficient fits");
    }
    out
}

pub fn synthesize(ir: &mut Ir, weighting: WeightingKind) -> Synthesis {
    let kappa = ir.kappa;
    let r = ir.r;
    let n = kappa + r;
    let a = &mut ir.arena;

    let epsilon = a.symbol("epsilon");
    let tau = a.symbol("tau");
    let sum_rho = a.symbol("sum_rho");
    let c: Vec<Sym> = (1..=r).map(|m| a.symbol(&format!("c{m}"))).collect();
    let sym_matrix = |a: &mut crate::sym::Arena, letter: &str| {
        // Upper triangle first (p11, p12, …, p22, …), then mirrored: P = Pᵀ.
        let mut upper = std::collections::BTreeMap::new();
        for i in 0..kappa {
            for j in i..kappa {
                upper.insert((i, j), a.symbol(&format!("{letter}{}{}", i + 1, j + 1)));
            }
        }
        (0..kappa)
            .map(|i| (0..kappa).map(|j| upper[&(i.min(j), i.max(j))]).collect())
            .collect::<Vec<Vec<Sym>>>()
    };
    let p = sym_matrix(a, "p");
    let q = sym_matrix(a, "q");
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
    let d_arg = ir.syms.disturbance.unwrap_or_else(|| a.symbol("d"));
    let interconnection_arg = a.symbol("interconnection");
    let v0_arg = a.symbol("v0");
    let design = DesignSyms {
        epsilon,
        tau,
        sum_rho,
        c,
        p,
        q,
        phi,
        d_arg,
        interconnection_arg,
        v0_arg,
    };

    let x: Vec<Id> = ir.syms.states.iter().map(|&s| a.var(s)).collect();
    let z = &x[..kappa];

    // s = Bᵀ P z, V0 = zᵀ P z.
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

    let eps = a.var(epsilon);
    let tau_v = a.var(tau);
    let sum_rho_v = a.var(sum_rho);
    let half = a.num(Rational::HALF);
    let inv_2tau = {
        let two_tau = a.scale(Rational::int(2), tau_v);
        a.pow(two_tau, Rational::MINUS_ONE)
    };

    // Step 0: ξ₁* = −[ε s + φ' s (k₀²/(2τ) + ½ Σρ Σ g_s²)]   (42), (72).
    let k0_sq = a.powi(ir.k0, 2);
    let d_term = a.mul2(k0_sq, inv_2tau);
    let z_level: Vec<Id> = ir.z_coupling.iter().map(|&g| a.powi(g, 2)).collect();
    let z_level_sq = a.add(z_level);
    let delta_term = a.mul(vec![half, sum_rho_v, z_level_sq]);
    let bracket = a.add2(d_term, delta_term);
    let es = a.mul2(eps, s);
    let phis = a.mul(vec![phi_p, s, bracket]);
    let sum = a.add2(es, phis);
    let mut xi_star = a.neg(sum);

    let mut n_d = usize::from(!a.is_zero(ir.k0));
    let mut splits: Vec<usize> = ir.level.iter().map(|&l| usize::from(l == 0)).collect();
    let mut steps: Vec<Step> = Vec::new();
    let mut prev_tilde: Option<Id> = None;

    for m in 1..=r {
        let k = kappa + m - 1; // index of ξ_m
        let xi_tilde = a.sub(x[k], xi_star);
        let grad: Vec<Id> = (0..k).map(|j| a.diff(xi_star, ir.syms.states[j])).collect();
        // ϑ_m = Σ_j ∂ξ_m*/∂x_j · F_j
        let theta_terms: Vec<Id> = (0..k).map(|j| a.mul2(grad[j], ir.drift[j])).collect();
        let theta = a.add(theta_terms);
        // κᵈ_m = h_m − Σ_j ∂ξ_m*/∂x_j · E_j
        let kd_terms: Vec<Id> = (0..k)
            .map(|j| {
                let t = a.mul2(grad[j], ir.dist[j]);
                a.neg(t)
            })
            .chain([ir.dist[k]])
            .collect();
        let kappa_d = a.add(kd_terms);
        // κ_{m,s} = G_{k,s} − Σ_j ∂ξ_m*/∂x_j · G_{j,s}
        let kappa_s: Vec<Id> = (0..ir.syms.interconnections.len())
            .map(|si| {
                let terms: Vec<Id> = (0..k)
                    .map(|j| {
                        let t = a.mul2(grad[j], ir.coupling[j][si]);
                        a.neg(t)
                    })
                    .chain([ir.coupling[k][si]])
                    .collect();
                a.add(terms)
            })
            .collect();
        n_d += usize::from(!a.is_zero(kappa_d));
        for (si, &ks) in kappa_s.iter().enumerate() {
            splits[si] += usize::from(!a.is_zero(ks));
        }
        // X_1 = φ' s; X_m = b_{m−1} ξ̃_{m−1}: cancels the previous step's cross term.
        let cross = match prev_tilde {
            None => a.mul2(phi_p, s),
            Some(t) => a.mul2(ir.gain[m - 2], t),
        };
        let cm = a.var(design.c[m - 1]);
        let kappa_sq: Vec<Id> = kappa_s.iter().map(|&ks| a.powi(ks, 2)).collect();
        let kappa_sq = a.add(kappa_sq);
        let kd_sq = a.powi(kappa_d, 2);
        let terms = vec![
            {
                let t = a.mul2(cm, xi_tilde);
                a.neg(t)
            },
            a.neg(cross),
            a.neg(ir.f[m - 1]),
            theta,
            {
                let t = a.mul(vec![half, xi_tilde, sum_rho_v, kappa_sq]);
                a.neg(t)
            },
            {
                let t = a.mul(vec![xi_tilde, kd_sq, inv_2tau]);
                a.neg(t)
            },
        ];
        let rhs = a.add(terms);
        let next = a.div(rhs, ir.gain[m - 1]);
        steps.push(Step {
            xi_star,
            xi_tilde: Some(xi_tilde),
            grad,
            theta: Some(theta),
        });
        prev_tilde = Some(xi_tilde);
        xi_star = next;
    }
    steps.push(Step {
        xi_star,
        xi_tilde: None,
        grad: Vec::new(),
        theta: None,
    });

    // W = φ(V0) + Σ ξ̃_m².
    let phi_v0 = match design.phi {
        PhiSyms::Linear { phi_p: sp } => {
            let v = a.var(sp);
            a.mul2(v, v0)
        }
        PhiSyms::Sin { .. } => a.call(Callee::Phi(0), v0),
    };
    let mut w_terms = vec![phi_v0];
    for st in &steps[..r] {
        let t = st.xi_tilde.expect("virtual step");
        w_terms.push(a.powi(t, 2));
    }
    let storage = a.add(w_terms);
    let storage_grad: Vec<Id> = (0..n).map(|j| a.diff(storage, ir.syms.states[j])).collect();

    // −φ' zᵀQz − 2 Σ c_m ξ̃_m² + n^d τ d² + I.
    let mut zqz_terms = Vec::new();
    for i in 0..kappa {
        for j in 0..kappa {
            let qij = a.var(design.q[i][j]);
            zqz_terms.push(a.mul(vec![qij, z[i], z[j]]));
        }
    }
    let zqz = a.add(zqz_terms);
    let mut dis = vec![{
        let t = a.mul2(phi_p, zqz);
        a.neg(t)
    }];
    for (m, st) in steps[..r].iter().enumerate() {
        let cm = a.var(design.c[m]);
        let t2 = a.powi(st.xi_tilde.expect("virtual step"), 2);
        let m2 = a.int(-2);
        dis.push(a.mul(vec![m2, cm, t2]));
    }
    let dv = a.var(d_arg);
    let d2 = a.powi(dv, 2);
    let nd = a.int(n_d as i128);
    dis.push(a.mul(vec![nd, tau_v, d2]));
    dis.push(a.var(interconnection_arg));
    let dissipation = a.add(dis);

    // φ helpers: φ^(k)(v0) for every k the expressions call.
    let mut phi_helpers = Vec::new();
    if let PhiSyms::Sin { l, k, lambda_max } = design.phi {
        let mut orders: Vec<u8> = Vec::new();
        let mut roots: Vec<Id> = steps.iter().map(|s| s.xi_star).collect();
        roots.extend(steps.iter().flat_map(|s| s.grad.clone()));
        roots.push(storage);
        roots.extend(storage_grad.iter().copied());
        roots.push(dissipation);
        collect_phi_orders(a, &roots, &mut orders);
        orders.sort();
        let v = a.var(v0_arg);
        let lm = a.var(lambda_max);
        let x_arg = a.div(v, lm);
        let l_v = a.var(l);
        let k_v = a.var(k);
        // F(x) = ϖ(√x) of (87): sin²√x / x (by its series) up to the knee
        // x = π²/4, i.e. η = π/2; 1/x beyond. C¹ at the knee; F'' jumps there.
        let series = a.poly(x_arg, &f_series());
        let inv = a.pow(x_arg, Rational::MINUS_ONE);
        let pi = a.pi();
        let pi2 = a.powi(pi, 2);
        let switch = a.scale(Rational::new(1, 4).expect("1/4"), pi2);
        let f_of_x = a.select(Cmp::Le, x_arg, switch, series, inv);
        // φ'(V0) = l + K F(V0/λmax)   (90)
        let kf = a.mul2(k_v, f_of_x);
        let phi1 = a.add2(l_v, kf);
        let mut derivs = vec![phi1];
        let max_order = orders.iter().copied().max().unwrap_or(1);
        for _ in 2..=max_order {
            let last = *derivs.last().expect("nonempty");
            derivs.push(a.diff(last, v0_arg));
        }
        for &ord in &orders {
            let e = if ord == 0 {
                // φ(V0) = l V0 + K λmax G(V0/λmax), G = ∫F: the series up to
                // π²/4, then G(π²/4) + ln(4x/π²).
                let gs = g_series();
                let g_low = a.poly(x_arg, &gs);
                let g_at = a.poly(switch, &gs);
                let ratio = a.div(x_arg, switch);
                let lg = a.func(crate::sym::Func::Ln, ratio);
                let g_high = a.add2(g_at, lg);
                let g = a.select(Cmp::Le, x_arg, switch, g_low, g_high);
                let lv = a.mul2(l_v, v);
                let kg = a.mul(vec![k_v, lm, g]);
                a.add2(lv, kg)
            } else {
                derivs[ord as usize - 1]
            };
            phi_helpers.push((ord, e));
        }
    }

    Synthesis {
        design,
        s,
        v0,
        phi_p,
        steps,
        n_d,
        splits,
        storage,
        storage_grad,
        dissipation,
        phi_helpers,
    }
}

fn collect_phi_orders(a: &crate::sym::Arena, roots: &[Id], out: &mut Vec<u8>) {
    let mut seen = std::collections::HashSet::new();
    let mut stack: Vec<Id> = roots.to_vec();
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        if let crate::sym::Node::Call(Callee::Phi(k), _) = a.node(id)
            && !out.contains(k)
        {
            out.push(*k);
        }
        stack.extend(a.node(id).children());
    }
}
