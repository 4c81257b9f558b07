//! The design report: P_i, φ_i, μ and the excitation gains from a design file.
//!
//! [`DesignReport::new`] runs the design of a [`DesignFile`] and collects, per subsystem, the
//! Riccati solution P_i of (39) beside the printed one, λmin(Q_i), λmax(P_i), the residual, the
//! weighting φ_i' ((54) or (90)), the emitted operation count and either the gains of a linear
//! law or |∂u/∂x| at the origin of a nonlinear one; and μ in both conventions of (60). Its
//! [`Display`](fmt::Display) is the human report of `pgdsl design`, its [`Serialize`] the
//! `--json` object.
//!
//! For the excitation loop the derived gains of (49) are shown beside the file's printed gains
//! (the paper's (94)), with the structural constants (K1, C, M, S) of the law both as the design
//! gives them and as the printed numbers imply them — numbers computed from the file; the
//! argument about (94) is in `docs/theory.md` §6.

use std::f64::consts::PI;
use std::fmt;
use std::path::PathBuf;

use pgdsl::{Plan, Subsystem, SubsystemSolution, Weighting};
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};
use systems::cases::ControlLoop;
use systems::design_file::{DesignFile, DesignFileError, Machine, loop_name};
use systems::models::Excitation;

/// Relative step of the central differences for ∂u/∂x at the origin: `h_k = step·max(|x_k|, 1)`.
pub const JACOBIAN_RELATIVE_STEP: f64 = 1e-6;

/// Values with names, serialized as a JSON object in this order.
#[derive(Clone, Debug, PartialEq)]
pub struct Named(pub Vec<(&'static str, f64)>);

impl Serialize for Named {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// The structural constants of the linear excitation law (docs/theory.md §3):
/// `ξ* = −K1 s`, `v_f = S{−C ξ~ − M s + ξ/T'd0 + (∂ξ*/∂z)(Az + Bξ)}`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Structure {
    #[serde(rename = "K1")]
    pub k1: f64,
    #[serde(rename = "C")]
    pub c: f64,
    #[serde(rename = "M")]
    pub m: f64,
    #[serde(rename = "S")]
    pub s: f64,
}

/// The excitation law (49) beside the printed (94).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PrintedGains {
    pub printed_gains_94: Named,
    /// derived / printed, per gain.
    pub gain_ratios: Named,
    /// K1 = ε + φ'k0²/(2τ), C = c + ½Σρ + σ²/(2τ), M = φ', S = T'd0.
    pub structure_derived: Structure,
    /// What the printed gains force with S = 1: K1 from g_ω/g_δ, then (with K1 = ε) C from
    /// g_P and M from g_δ.
    pub structure_implied_by_94: Structure,
    /// c + ½Σρ: C without the σ²/(2τ) term.
    pub c_without_sigma: f64,
}

/// ∂u/∂x at the origin by central differences.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Jacobian {
    pub components: Named,
    pub norm: f64,
    pub relative_step: f64,
    /// |J(step) − J(step/10)| / |J(step)|: the difference approximation's own error estimate.
    pub relative_change_at_tenth_step: f64,
}

/// One subsystem of the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SubsystemReport {
    pub name: String,
    #[serde(rename = "P")]
    pub p: Vec<Vec<f64>>,
    #[serde(rename = "P_printed", skip_serializing_if = "Option::is_none")]
    pub p_printed: Option<Vec<Vec<f64>>>,
    pub lambda_min_q: f64,
    pub lambda_max_p: f64,
    pub riccati_residual: f64,
    /// Linear weighting: the constant φ' of (54). Sin weighting: φ'(0) = l + K of (90).
    pub phi_prime: f64,
    pub l: f64,
    /// K of `φ' = l + K ϖ(η)` (sin weighting only).
    #[serde(rename = "K", skip_serializing_if = "Option::is_none")]
    pub k: Option<f64>,
    /// Operations in the model's emitted code (all generated functions).
    pub ops: usize,
    /// A linear law's gains: the control at the unit states.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gains: Option<Named>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub printed: Option<PrintedGains>,
    /// A nonlinear law's gradient at the origin.
    #[serde(rename = "du_dx_origin", skip_serializing_if = "Option::is_none")]
    pub jacobian: Option<Jacobian>,
    /// `steam_valve_accel`: the valve command's gains, `∂P_c/∂(δ, ω, P_a, X_e, P_e)` at the
    /// steady state (docs/theory.md §9); the law's `gains` are the opening's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub valve_command: Option<Named>,
}

/// The gains of the valve command `P_c` of a `steam_valve_accel` machine, from the opening
/// law's `gains` (δ, ω, P_a) and the valve stage (`plant::AcceleratingValveAdapter`):
/// `P_c = P_c0 + ΔX_e + K_e ω/(R ω0) + (T_e/T_f)(x_e* − ΔX_e)`, `x_e*` the law plus, with the
/// own-speed cancellation, `(P_e − P_m0)/K_m − (T_m/K_m)(Q_e + E'_q² B_ii) ω`. The last
/// term's gain on ω depends on the operating point's `Q_e0`, `E'_q0` and is left out (it is
/// `+(T_e/T_f)(T_m/K_m)` times the machine's synchronizing power `∂P_e/∂δ = −(Q_e + E'_q²
/// B_ii)`, at most `Σ_j P_ij` in size); `None` for another loop or a row without the data.
fn valve_command_gains(m: &Machine, omega0: f64, gains: &Named) -> Option<Named> {
    let t = &m.table1;
    let (t_f, t_e, k_e, r, k_m) = (m.valve_lag?, t.t_e?, t.k_e?, t.r?, t.k_m?);
    let f = t_e / t_f;
    let g = |state: &str| gains.0.iter().find(|(k, _)| *k == state).map(|(_, v)| *v);
    let mut named = vec![
        ("delta", f * g("delta")?),
        ("omega", f * g("omega")? + k_e / (r * omega0)),
        ("p_a", f * g("p_a")?),
        ("x_e", 1.0 - f),
    ];
    if m.own_susceptance.is_some() {
        named.push(("p_e", f / k_m));
    }
    Some(Named(named))
}

/// μ of (59)–(60) in both conventions.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MuReport {
    /// The paper's (60), dividing by 2π.
    pub paper: f64,
    /// The level the dissipation inequality proves, with |C|² = 1/(4π²).
    pub l2: f64,
    pub paper_times_2pi: f64,
    pub l2_times_4pi2: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub printed_times_2pi: Option<f64>,
}

/// The report of one design file.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignReport {
    #[serde(rename = "loop")]
    pub control_loop: ControlLoop,
    pub file: PathBuf,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    pub model: &'static str,
    pub omega0: f64,
    pub sum_rho: f64,
    pub n_d: usize,
    pub subsystems: Vec<SubsystemReport>,
    pub mu: MuReport,
    /// Why derived and printed excitation gains differ (when the file has printed gains).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub explanation_94: Option<String>,
}

/// The paper's equation numbers for one loop.
struct Equations {
    model: &'static str,
    /// The model's states in the paper's notation.
    states: &'static str,
    p: &'static str,
    phi: &'static str,
    law: &'static str,
}

fn equations(control_loop: ControlLoop) -> Equations {
    match control_loop {
        ControlLoop::Excitation => Equations {
            model: "(33)",
            states: "delta = δ − δ0 (rad), omega = ω (rad/s), p_e = P_e − P_m0 (p.u.); u = v_f",
            p: "(93)",
            phi: "(54)",
            law: "(49)",
        },
        ControlLoop::SteamValve => Equations {
            model: "(63)",
            states: "delta = δ − δ0 (rad), omega = ω (rad/s), p_m = P_m − P_m0, x_e = X_e − X_e0 (p.u.); \
                     u = P_c − P_c0",
            p: "(101)",
            phi: "(90)",
            law: "(84)",
        },
        ControlLoop::SteamValveAccel => Equations {
            model: "(63) in accelerating-power coordinates, docs/theory.md §9",
            states: "delta = δ − δ0 (rad), omega = ω (rad/s), p_a = P_m − P_e (p.u.); \
                     u = x_e, the valve opening X_e − X_e0 (the valve stage gives P_c)",
            p: "(39)",
            phi: "(54)",
            law: "§9",
        },
    }
}

impl DesignReport {
    /// Runs the design of `file` and collects the report.
    pub fn new(file: &DesignFile) -> Result<Self, DesignFileError> {
        let designed = file.design()?;
        let solution = designed.solution();
        let controllers = designed.controllers();
        let info = controllers[0].info();
        let mut subsystems: Vec<SubsystemReport> = file
            .machines
            .iter()
            .zip(&solution.subsystems)
            .zip(&controllers)
            .map(|((m, s), c)| subsystem(m, s, *c, designed.ops()))
            .collect();
        if file.control_loop == ControlLoop::SteamValveAccel {
            for (m, sub) in file.machines.iter().zip(&mut subsystems) {
                sub.valve_command = sub
                    .gains
                    .as_ref()
                    .and_then(|g| valve_command_gains(m, file.omega0, g));
            }
        }
        let mut explanation_94 = None;
        if let Some(d) = designed.excitation() {
            for (k, sub) in subsystems.iter_mut().enumerate() {
                sub.printed = printed_gains(&file.machines[k], &d.plans[k], &d.controllers[k], sub);
            }
            let printed: Vec<&PrintedGains> = subsystems.iter().filter_map(|s| s.printed.as_ref()).collect();
            if !printed.is_empty() {
                explanation_94 = Some(explain_94(&printed, &d.controllers));
            }
        }
        let mu = solution.mu;
        Ok(DesignReport {
            control_loop: file.control_loop,
            file: file.source.clone(),
            title: file.title.clone(),
            model: info.name,
            omega0: file.omega0,
            sum_rho: solution.sum_rho,
            n_d: info.n_d,
            subsystems,
            mu: MuReport {
                paper: mu.paper,
                l2: mu.l2,
                paper_times_2pi: mu.paper * 2.0 * PI,
                l2_times_4pi2: mu.l2 * 4.0 * PI * PI,
                printed_times_2pi: file.printed_mu_times_2pi,
            },
            explanation_94,
        })
    }
}

fn subsystem(m: &Machine, s: &SubsystemSolution, c: &dyn Subsystem, ops: usize) -> SubsystemReport {
    let info = c.info();
    let n = info.states.len();
    let (l, k, gains, jacobian) = match s.weighting {
        // φ' constant: the law is linear in the state, its gains are u at the unit states.
        Weighting::Linear { .. } => {
            let gains = (0..n).map(|j| (info.states[j], c.control(&unit(n, j)))).collect();
            (m.design.l, None, Some(Named(gains)), None)
        }
        Weighting::Sin { l, k, .. } => (l, Some(k), None, Some(jacobian_at_origin(c))),
    };
    SubsystemReport {
        name: m.name.clone(),
        p: s.p.row_iter().map(|r| r.iter().copied().collect()).collect(),
        p_printed: (m.printed.p.as_ref())
            .map(|p| p.row_iter().map(|r| r.iter().copied().collect()).collect()),
        lambda_min_q: s.lambda_min_q,
        lambda_max_p: s.lambda_max_p,
        riccati_residual: s.riccati_residual,
        phi_prime: s.weighting.derivative(1, 0.0),
        l,
        k,
        ops,
        gains,
        printed: None,
        jacobian,
        valve_command: None,
    }
}

fn unit(n: usize, j: usize) -> Vec<f64> {
    (0..n).map(|i| if i == j { 1.0 } else { 0.0 }).collect()
}

/// `∂u/∂x_k ≈ (u(x + h_k e_k) − u(x − h_k e_k)) / 2h_k` with `h_k = step·max(|x_k|, 1)`.
fn gradient(c: &dyn Subsystem, x: &[f64], step: f64) -> Vec<f64> {
    (0..x.len())
        .map(|k| {
            let h = step * x[k].abs().max(1.0);
            let shifted = |sign: f64| {
                let mut y = x.to_vec();
                y[k] += sign * h;
                c.control(&y)
            };
            (shifted(1.0) - shifted(-1.0)) / (2.0 * h)
        })
        .collect()
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn jacobian_at_origin(c: &dyn Subsystem) -> Jacobian {
    let origin = vec![0.0; c.info().states.len()];
    let g = gradient(c, &origin, JACOBIAN_RELATIVE_STEP);
    let g10 = gradient(c, &origin, JACOBIAN_RELATIVE_STEP / 10.0);
    let diff: Vec<f64> = g.iter().zip(&g10).map(|(a, b)| a - b).collect();
    Jacobian {
        components: Named(c.info().states.iter().copied().zip(g.iter().copied()).collect()),
        norm: norm(&g),
        relative_step: JACOBIAN_RELATIVE_STEP,
        relative_change_at_tenth_step: norm(&diff) / norm(&g),
    }
}

/// The excitation law's structure, derived and as implied by the printed (94).
///
/// With `b = ω0/(2H)`, `a = D/(2H)` (`B = [0, −b]`, `A₂₂ = −a`), `k0 = 1/B₂` and σ = ∂ξ*/∂ω
/// (because B k0 = [0, 1]ᵀ), the closed form of docs/theory.md §3 is
/// `g_δ = S b p12 (C K1 + M)`, `g_ω = S [b p22 (C K1 + M) + K1 b (p12 − a p22)]`,
/// `g_P = S [−C + 1/T'd0 − K1 b² p22]`.
fn printed_gains(m: &Machine, plan: &Plan, c: &Excitation, sub: &SubsystemReport) -> Option<PrintedGains> {
    let printed = m.printed.gains.as_ref()?;
    let derived = sub.gains.as_ref()?;
    let g = &c.gains;
    let (b, a, k0) = (-plan.b[1], -plan.a[(1, 1)], 1.0 / plan.b[1]);
    let (p12, p22) = (g.p[0][1], g.p[1][1]);
    let inv_t_d0 = plan.chain_gains[0];
    let sigma = c.grad_xi_star_1(&[0.0; 3])[1];
    let structure_derived = Structure {
        k1: g.epsilon + c.phi_p * k0 * k0 / (2.0 * g.tau),
        c: g.c[0] + 0.5 * g.sum_rho + sigma * sigma / (2.0 * g.tau),
        m: c.phi_p,
        s: c.params.t_d0,
    };
    let (gd, gw, gp) = (printed[0], printed[1], printed[2]);
    let ckm = gd / (b * p12);
    let k1 = (gw - b * p22 * ckm) / (b * (p12 - a * p22));
    // The closed form solved for (K1, C, M) given S = 1: g_ω/g_δ gives K1, then g_P gives C,
    // then g_δ gives M.
    let c_implied = -gp + inv_t_d0 - k1 * b * b * p22;
    let structure_implied_by_94 = Structure {
        k1,
        c: c_implied,
        m: ckm - c_implied * k1,
        s: 1.0,
    };
    let names = c.info().states;
    Some(PrintedGains {
        printed_gains_94: Named(names.iter().copied().zip(printed.iter().copied()).collect()),
        gain_ratios: Named(
            derived
                .0
                .iter()
                .zip(printed)
                .map(|((k, d), p)| (*k, d / p))
                .collect(),
        ),
        structure_derived,
        structure_implied_by_94,
        c_without_sigma: g.c[0] + 0.5 * g.sum_rho,
    })
}

/// `a` or `a–b` over the machines, to `decimals`.
fn span(values: impl Iterator<Item = f64>, decimals: usize) -> String {
    let v: Vec<f64> = values.collect();
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = (format!("{lo:.decimals$}"), format!("{hi:.decimals$}"));
    if lo == hi { lo } else { format!("{lo}–{hi}") }
}

/// The printed linear gains beside the derived law, with this file's numbers only: the
/// structural constants of both and how far apart they are. The argument that no design
/// constants reproduce the paper's (94) is in `docs/theory.md` §6; the report states only what
/// it computed from the file.
fn explain_94(printed: &[&PrintedGains], controllers: &[Excitation]) -> String {
    let implied =
        |f: fn(&Structure) -> f64, d| span(printed.iter().map(|p| f(&p.structure_implied_by_94)), d);
    let derived = |f: fn(&Structure) -> f64, d| span(printed.iter().map(|p| f(&p.structure_derived)), d);
    let eps = span(controllers.iter().map(|c| c.gains.epsilon), 2);
    let phi = span(controllers.iter().map(|c| c.phi_p), 2);
    let c0 = span(printed.iter().map(|p| p.c_without_sigma), 2);
    let ratios: Vec<f64> = printed
        .iter()
        .flat_map(|p| p.gain_ratios.0.iter().map(|(_, r)| *r))
        .collect();
    let (lo, hi) = ratios
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(*r), hi.max(*r))
        });
    // Printed to four decimals: within that, the printed gains are the derived law's.
    let verdict = if ratios.iter().all(|r| (r - 1.0).abs() < 1e-3) {
        "The printed gains are those of the derived law (every ratio within 1e-3 of 1).".to_string()
    } else {
        format!("The printed gains are not those of the derived law: derived/printed = {lo:.3} … {hi:.3}.")
    };
    format!(
        "The derived law beside the printed gains of this file (docs/theory.md §3, §6):\n  \
         With φ' constant the law (49) is linear in the state,\n    \
         v_f = S·{{−C ξ~ − M s + ξ/T'd0 + (∂ξ*/∂z)(Az + Bξ)}},  ξ* = −K1 s,  s = BᵀPz,\n  \
         with K1 = ε + φ'k0²/(2τ), C = c + ½Σρ + σ²/(2τ), M = φ' and S = T'd0 (v_f enters (33) as v_f/T'd0).\n  \
         Derived:                     K1 = {k1d}, C = {cd}, M = {md}, S = {sd}   (ε = {eps}, c + ½Σρ = {c0}, φ' = {phi}).\n  \
         Implied by the printed gains: K1 = {k1i}, C = {ci}, M = {mi}, S = 1 (read back with S = 1).\n  \
         {verdict}\n",
        k1d = derived(|s| s.k1, 4),
        cd = derived(|s| s.c, 4),
        md = derived(|s| s.m, 2),
        sd = derived(|s| s.s, 2),
        k1i = implied(|s| s.k1, 2),
        ci = implied(|s| s.c, 2),
        mi = implied(|s| s.m, 1),
    )
}

/// `[[a, b], [c, d]]` with `decimals` (None: shortest round-trip representation).
fn matrix(m: &[Vec<f64>], decimals: Option<usize>) -> String {
    let row = |r: &Vec<f64>| {
        let v: Vec<String> = r
            .iter()
            .map(|x| match decimals {
                Some(d) => format!("{x:.d$}"),
                None => format!("{x}"),
            })
            .collect();
        format!("[{}]", v.join(", "))
    };
    format!("[{}]", m.iter().map(row).collect::<Vec<_>>().join(", "))
}

/// Whether `computed` rounds to `printed` at 4 decimals (half a unit of the last digit).
fn agrees_to_4_decimals(computed: &[Vec<f64>], printed: &[Vec<f64>]) -> bool {
    computed
        .iter()
        .flatten()
        .zip(printed.iter().flatten())
        .all(|(c, p)| (c - p).abs() <= 0.5e-4 * (1.0 + 1e-9))
}

impl fmt::Display for DesignReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let eq = equations(self.control_loop);
        writeln!(f, "pgdsl design: {}", self.file.display())?;
        if let Some(title) = &self.title {
            writeln!(f, "  {title}")?;
        }
        writeln!(
            f,
            "  loop {} (model {}, eq. {}): {} machines, ω0 = {} rad/s, Σρ = {}, n^d = {} disturbance splits",
            loop_name(self.control_loop),
            self.model,
            eq.model,
            self.subsystems.len(),
            self.omega0,
            self.sum_rho,
            self.n_d
        )?;
        writeln!(f, "  states: {}", eq.states)?;
        for (i, s) in self.subsystems.iter().enumerate() {
            let i = i + 1;
            writeln!(f, "\nmachine {i}: {}", s.name)?;
            writeln!(
                f,
                "  P_{i} (stabilizing solution of (39)) = {}",
                matrix(&s.p, Some(4))
            )?;
            if let Some(printed) = &s.p_printed {
                let verdict = if agrees_to_4_decimals(&s.p, printed) {
                    "agrees to the printed 4 decimals"
                } else {
                    "DIFFERS from the print"
                };
                writeln!(
                    f,
                    "    printed {}: {}  ({verdict})",
                    eq.p,
                    matrix(printed, Some(4))
                )?;
            }
            writeln!(f, "    full precision: {}", matrix(&s.p, None))?;
            writeln!(
                f,
                "  λmin(Q_{i}) = {}, λmax(P_{i}) = {}, Riccati residual = {:.1e}",
                s.lambda_min_q, s.lambda_max_p, s.riccati_residual
            )?;
            match s.k {
                None => writeln!(
                    f,
                    "  φ_{i}' = {:.4} ({}; linear weighting, constant slope, eq. {})",
                    s.phi_prime, s.phi_prime, eq.phi
                )?,
                Some(k) => writeln!(
                    f,
                    "  φ_{i}'(V0) = l + K_{i} ϖ(η(V0)) (eq. {}): l = {}, K_{i} = {k:.4} ({k}), \
                     φ_{i}'(0) = l + K_{i} = {:.4}",
                    eq.phi, s.l, s.phi_prime
                )?,
            }
            writeln!(
                f,
                "  emitted code: {} arithmetic operations ({}::OPS, all generated functions)",
                s.ops, self.model
            )?;
            if let Some(g) = &s.gains {
                write_gains(f, i, g, s.printed.as_ref(), eq.law)?;
            }
            if let Some(v) = &s.valve_command {
                let parts: Vec<String> = v.0.iter().map(|(k, g)| format!("∂P_c/∂{k} = {g:.4e}")).collect();
                writeln!(
                    f,
                    "  valve command through the valve stage (docs/theory.md §9): {}",
                    parts.join(", ")
                )?;
            }
            if let Some(j) = &s.jacobian {
                writeln!(
                    f,
                    "  ∂u/∂x at the origin (central differences, relative step {:e}; change at step/10: {:.1e}):",
                    j.relative_step, j.relative_change_at_tenth_step
                )?;
                let parts: Vec<String> = j
                    .components
                    .0
                    .iter()
                    .map(|(k, v)| format!("∂u/∂{k} = {v:.6e}"))
                    .collect();
                writeln!(f, "    {}", parts.join(", "))?;
                writeln!(
                    f,
                    "    |∂u/∂x| = {:.4e} (the law is very high-gain near the origin)",
                    j.norm
                )?;
            }
        }
        let m = &self.mu;
        writeln!(f, "\nL2-gain level μ from d to y = ω/(2π), eqs. (59)–(60):")?;
        write!(
            f,
            "  paper convention (60), divides by 2π:  μ = {:.6} = {:.4}/(2π)",
            m.paper, m.paper_times_2pi
        )?;
        match m.printed_times_2pi {
            Some(p) => writeln!(f, "   printed: {p}/(2π)")?,
            None => writeln!(f)?,
        }
        writeln!(
            f,
            "  dimensionally correct, |C|² = 1/(4π²):  μ = {:.6} = {:.4}/(4π²)",
            m.l2, m.l2_times_4pi2
        )?;
        if let Some(e) = &self.explanation_94 {
            writeln!(f)?;
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

fn write_gains(
    f: &mut fmt::Formatter<'_>,
    i: usize,
    g: &Named,
    p: Option<&PrintedGains>,
    law: &str,
) -> fmt::Result {
    let terms: Vec<String> = g.0.iter().map(|(k, _)| format!("g_{k}·{k}")).collect();
    writeln!(f, "  linear law {law}: u_{i} = {}", terms.join(" + "))?;
    let header: String =
        g.0.iter()
            .map(|(k, _)| format!("{:>14}", format!("g_{k}")))
            .collect();
    writeln!(f, "    {:<18}{header}", "")?;
    let line = |values: &mut dyn Iterator<Item = f64>, d: usize| -> String {
        values.map(|v| format!("{v:>14.d$}")).collect()
    };
    writeln!(
        f,
        "    {:<18}{}",
        format!("derived {law}"),
        line(&mut g.0.iter().map(|(_, v)| *v), 4)
    )?;
    if let Some(p) = p {
        writeln!(
            f,
            "    {:<18}{}",
            "printed (94)",
            line(&mut p.printed_gains_94.0.iter().map(|(_, v)| *v), 2)
        )?;
        writeln!(
            f,
            "    {:<18}{}",
            "derived/printed",
            line(&mut p.gain_ratios.0.iter().map(|(_, v)| *v), 3)
        )?;
        writeln!(
            f,
            "    structural constants     K1          C          M          S"
        )?;
        for (label, s) in [
            ("derived (49)", &p.structure_derived),
            ("implied by (94)", &p.structure_implied_by_94),
        ] {
            writeln!(
                f,
                "      {label:<18}{:>10.4} {:>10.4} {:>10.2} {:>10.2}",
                s.k1, s.c, s.m, s.s
            )?;
        }
    }
    Ok(())
}
