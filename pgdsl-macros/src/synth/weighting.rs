//! The weighting φ of docs/theory.md §2, step r+1: for a sin-type bound,
//! `φ'(V0) = l + K ϖ(√(V0/λmax))` with ϖ of (87), φ itself for the storage
//! function, and exactly the derivatives of φ that the recursion calls.

use std::collections::HashSet;

use super::certificate::Certificate;
use super::recursion::Recursion;
use super::{Constant, DesignSyms, PhiSyms};
use crate::lower::Ir;
use crate::sym::{Arena, Callee, Cmp, Func, Id, Node, Rational};

/// Terms kept of the series of `F(x) = ϖ(√x) = sin²√x / x` and of its
/// integral. On the whole first piece `x ≤ π²/4` the eighteenth term is below
/// 1e-27 of the sum, and the series' derivatives stay within an ulp or two —
/// unlike the closed form, whose derivatives cancel catastrophically near 0
/// (measured: up to 4·10⁸ ulp) and still lose ~15 ulp at the knee.
const SERIES_TERMS: i128 = 18;

pub(super) struct Helpers {
    /// `(k, φ^(k)(v0))` for every order the expressions call.
    pub helpers: Vec<(u8, Id)>,
    /// The calls `φ^(k)(V0)`, k ≥ 2, in the recursion.
    pub calls: Vec<(u8, Id)>,
    pub constants: Vec<Constant>,
}

/// The φ helpers the synthesized expressions call (none for a linear φ).
pub(super) fn helpers(ir: &mut Ir, design: &DesignSyms, rec: &Recursion, cert: &Certificate) -> Helpers {
    let PhiSyms::Sin { l, k, lambda_max } = design.phi else {
        return Helpers {
            helpers: Vec::new(),
            calls: Vec::new(),
            constants: Vec::new(),
        };
    };
    let a = &mut ir.arena;
    let mut roots: Vec<Id> = rec.steps.iter().map(|s| s.xi_star).collect();
    roots.extend(rec.steps.iter().flat_map(|s| s.grad.clone()));
    roots.push(cert.storage);
    roots.extend(cert.storage_grad.iter().copied());
    roots.push(cert.dissipation);
    let calls = phi_calls(a, &roots);
    let mut orders: Vec<u8> = calls.iter().map(|&(k, _)| k).collect();
    orders.sort();
    orders.dedup();

    let v = a.var(design.v0_arg);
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
    let knee_exact = a.scale(Rational::new(1, 4).expect("1/4"), pi2);
    let mut constants = Vec::new();
    let knee = constant(
        a,
        &mut constants,
        "KNEE",
        knee_exact,
        "π²/4 = (π/2)²: the knee of ϖ in x = η² = V0/λmax (the series below, 1/x above), in f64.".into(),
    );
    let f_of_x = a.select(Cmp::Le, x_arg, knee, series, inv);
    // φ'(V0) = l + K F(V0/λmax)   (90)
    let kf = a.mul2(k_v, f_of_x);
    let phi1 = a.add2(l_v, kf);
    let mut derivs = vec![phi1];
    let max_order = orders.iter().copied().max().unwrap_or(1);
    for _ in 2..=max_order {
        let last = *derivs.last().expect("nonempty");
        derivs.push(a.diff(last, design.v0_arg));
    }
    let mut helpers = Vec::new();
    for &ord in &orders {
        let e = if ord == 0 {
            // φ(V0) = l V0 + K λmax G(V0/λmax), G = ∫F: the series up to
            // π²/4, then G(π²/4) + ln(4x/π²).
            let gs = g_series();
            let g_low = a.poly(x_arg, &gs);
            let g_at_exact = a.poly(knee_exact, &gs);
            let doc = format!(
                "G(π²/4) = Cin(π): the {}-term series of G summed at the knee when the macro expanded (in f64, as a call would).",
                gs.len()
            );
            let g_at = constant(a, &mut constants, "G_KNEE", g_at_exact, doc);
            let ratio = a.div(x_arg, knee);
            let lg = a.func(Func::Ln, ratio);
            let g_high = a.add2(g_at, lg);
            let g = a.select(Cmp::Le, x_arg, knee, g_low, g_high);
            let lv = a.mul2(l_v, v);
            let kg = a.mul(vec![k_v, lm, g]);
            a.add2(lv, kg)
        } else {
            derivs[ord as usize - 1]
        };
        helpers.push((ord, e));
    }
    Helpers {
        helpers,
        calls: calls.into_iter().filter(|&(k, _)| k >= 2).collect(),
        constants,
    }
}

/// A symbol standing for the constant expression `exact`, whose value the
/// expansion computes once (in f64, in the order a call would) instead of
/// every call evaluating it.
fn constant(a: &mut Arena, out: &mut Vec<Constant>, name: &'static str, exact: Id, doc: String) -> Id {
    let no_symbols = |s| panic!("constant expression reads symbol {s:?}");
    let value = a.eval(exact, &no_symbols);
    let sym = a.symbol(name);
    out.push(Constant {
        sym,
        name,
        value,
        doc,
    });
    a.var(sym)
}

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

/// The calls `φ^(k)(…)` reachable from `roots`, one per order, in the
/// order first met.
fn phi_calls(a: &Arena, roots: &[Id]) -> Vec<(u8, Id)> {
    let mut seen = HashSet::new();
    let mut out: Vec<(u8, Id)> = Vec::new();
    let mut stack: Vec<Id> = roots.to_vec();
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        if let Node::Call(Callee::Phi(k), _) = a.node(id)
            && !out.iter().any(|(o, _)| o == k)
        {
            out.push((*k, id));
        }
        stack.extend(a.node(id).children());
    }
    out
}
