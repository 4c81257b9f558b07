//! Certificate checks along simulated trajectories.
//!
//! The design promises, for each subsystem, the dissipation inequality
//! `W_i' ≤ −φ_i' zᵢᵀQᵢzᵢ − 2Σ c ξ̃² + n^d τ d² + I_i` (eqs. (50), (83)) and, after
//! the domination step, the L2-gain bound `∫|y|² ≤ μ ∫|d|² + W(0)/(4π² min lλ)`
//! (eqs. (56)–(61)). It promises them under assumptions: the plant's true
//! interconnection term obeys the declared bound, and no input limit or
//! unmodelled dynamics (saturation) acts. This module takes a recorded
//! trajectory of the full plant (1)–(13) and checks the promise at every
//! recorded instant, reporting *separately* where an assumption fails — an
//! assumption failure is never hidden inside a pass.
//!
//! At each instant the true unmodelled term of the chain equation is computed
//! from the plant's own quantities: for the excitation loop
//! `Δ_true = γ_i − S(E'_q) I_q / T'd0` (the interconnection (16) plus the
//! saturation the design ignores), with the input applied after limits,
//! `v_f = E_f I_q − (x_d − x'_d) I_q I_d − P_m0 − T'd0 Q_e ω` (the inverse of (62));
//! for the steam-valve loop `Δ_true = g_i = P_ei − P_m0` and `u = P_c − P_c0` as
//! applied. Then `W_i' = ∇W_i · x'` along the declared dynamics with these
//! values — exactly the derivative of W along the plant's trajectory where the
//! model holds — is compared with the bound.

use serde::Serialize;
use thiserror::Error;

use pgdsl::{Designed, Plan, Solution, Subsystem};

use crate::models::{Excitation, SteamValve};
use crate::plant::{Disturbance, OperatingPoint, Plant, Trace};

/// A time interval `[start, end]` over which a condition held (recorded instants).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    pub start: f64,
    pub end: f64,
}

/// The certificate along one machine's trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MachineCertificate {
    /// Recorded instants checked.
    pub samples: usize,
    /// Smallest `(bound − W')/scale` over the instants where every assumption
    /// holds (≥ 0 up to rounding when the certificate holds there).
    pub worst_slack: f64,
    /// Instants where the assumptions hold and the inequality fails beyond rounding.
    pub violations: usize,
    /// Smallest relative slack over all instants, assumptions or not.
    pub worst_slack_all: f64,
    /// Instants where the inequality fails, whatever the assumptions.
    pub violations_all: usize,
    /// Instants where it fails only within the round-off of the recorded state (a
    /// perturbation of a few ulps of one coordinate restores it): near the operating point
    /// the terms are round-off times the law's gains, and no verdict is possible there.
    pub within_round_off: usize,
    /// Where `|Δ_true| > β(z)`: the declared interconnection bound is exceeded.
    pub bound_exceeded: Vec<Interval>,
    /// Why, instant by instant ([`ExceededBy`]).
    pub bound_exceeded_by: ExceededBy,
    /// Where an input limit binds (field voltage, valve position, rate or command).
    pub limits_binding: Vec<Interval>,
    /// Where the applied input differs from the law at the recorded state: a limit, or the
    /// hold of a sampled controller between its samples (the inequality is derived for
    /// `u = u(x)` in continuous time).
    pub input_deviates: Vec<Interval>,
    /// `W_i(t)` at every recorded instant.
    pub storage: Vec<f64>,
}

/// Why the true unmodelled term left its bound, in recorded instants (`docs/networks.md`,
/// "Where the argument is an assumption").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct ExceededBy {
    /// The interconnection alone (γ_i of (16), g_i of (23)) exceeds the bound: an assumption
    /// of (18)–(20) fails there — the exchange bound, the field rate (19) of another machine,
    /// or the coordinates of (20) (near the operating point the bound vanishes while γ_i does
    /// not as long as E'_q moves).
    pub interconnection: usize,
    /// The interconnection is within the bound, and the saturation term (96) that the design
    /// ignores takes the total over it (at the prefault steady state too).
    pub saturation: usize,
    /// Over by less than [`ROUND_OFF`]: at a steady state, where the bound is zero and the
    /// recorded term is round-off.
    pub round_off: usize,
}

/// An excess over the bound this small (absolute, the terms are of order 1) is round-off.
pub const ROUND_OFF: f64 = 1e-12;

/// The empirical L2 ratio beside the design level (μ, L2 convention).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct L2Estimate {
    /// `∫ Σ_i |y_i|² dt`.
    pub output_energy: f64,
    /// `∫ Σ_i |d_i|² dt`.
    pub disturbance_energy: f64,
    /// `W(0)/(4π² min_i l_i λmin(Q_i))`, the initial-condition term of (59).
    pub initial_term: f64,
    /// `(output_energy − initial_term) / disturbance_energy` (NaN without disturbance).
    pub ratio: f64,
    /// The design level μ (L2 convention) the ratio must not exceed.
    pub mu: f64,
}

/// The certificate of a whole run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Certificate {
    pub machines: Vec<MachineCertificate>,
    pub l2: L2Estimate,
}

impl Certificate {
    /// Whether the inequality held at every instant where its assumptions held.
    pub fn holds_where_assumed(&self) -> bool {
        self.machines.iter().all(|m| m.violations == 0)
    }
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum CertificateError {
    #[error("the design has {design} subsystems placed on {placed} of the plant's {plant} machines")]
    MachineCount {
        design: usize,
        placed: usize,
        plant: usize,
    },
    #[error("the trace is empty")]
    EmptyTrace,
    #[error("machine {machine}: I_q = {i_q} at t = {t} s; the excitation input (62) is undefined there")]
    ZeroCurrent { machine: usize, t: f64, i_q: f64 },
    #[error(
        "machine `{name}` is a library machine ({model}): the certificate checks the design model's inequality (50)/(83) with its interconnection γ_i of (16), which only the paper's machine records; run the scenario with `machines = \"paper\"` for the certificate"
    )]
    LibraryMachine { name: String, model: String },
    #[error(
        "the scenario's voltage loop ([controller.voltage_loop]) or frequency reference ([controller.frequency_reference]) moves the law's angle reference, and the certificate checks (50)/(83) about the fixed steady state (docs/theory.md §8); remove them for the certificate"
    )]
    MovingReference,
    #[error(
        "the certificate of the valve loop in accelerating-power coordinates needs the rate of each machine's electrical power along the run, which the trace does not record; it is not implemented (docs/theory.md §9)"
    )]
    AcceleratingPowerLoop,
}

/// Relative tolerance of the inequality check: the terms are evaluated in
/// floating point from a recorded (not exact) trajectory.
const TOLERANCE: f64 = 1e-9;

/// Round-off of a recorded state coordinate, in ulps of `max(1, |x_k|)` (the deviation
/// coordinates are differences of absolute quantities of order 1).
const STATE_ULPS: f64 = 8.0;

/// One machine at one instant, in design coordinates.
struct Point {
    x: Vec<f64>,
    u: f64,
    delta: f64,
    /// The interconnection part of `delta` alone (without the saturation the design ignores).
    interconnection: f64,
    d: f64,
    limited: bool,
}

/// The excitation loop's certificate along `trace` (closed loop with the
/// derived controllers `designed`); subsystem k is plant machine `placement[k]`
/// ([`crate::controllers::placement`]). `own_susceptance[k]`: the `B_ii` with which subsystem
/// k's adapter cancels its own-speed term (the practical method, `docs/theory.md` §7), whose
/// share of the applied `v_f` and of γ_i the design model does not see.
pub fn excitation(
    plant: &Plant,
    op: &OperatingPoint,
    designed: &Designed<Excitation>,
    placement: &[usize],
    own_susceptance: &[Option<f64>],
    trace: &Trace,
    disturbance: &Disturbance,
) -> Result<Certificate, CertificateError> {
    let n = check_counts(plant, designed.controllers.len(), placement, trace)?;
    // A library machine records no γ_i (NaN): a comparison with NaN is false, and the report
    // would say "never exceeded" of a bound it never checked.
    if let Some(&i) = placement
        .iter()
        .find(|&&i| !matches!(plant.generators()[i], crate::plant::Generator::Paper))
    {
        return Err(CertificateError::LibraryMachine {
            name: plant.machines()[i].name.clone(),
            model: plant.generators()[i].describe(),
        });
    }
    let mut points = Vec::with_capacity(trace.len());
    for (k, &t) in trace.t.iter().enumerate() {
        let d = disturbance.values(n, t);
        let mut row = Vec::with_capacity(placement.len());
        for (k_sub, &i) in placement.iter().enumerate() {
            let m = &trace.machines[i];
            let data = &plant.machines()[i];
            let o = &op.machines[i];
            let (i_q, i_d, q_e, omega) = (m.i_q[k], m.i_d[k], m.q_e[k], m.omega[k]);
            if i_q == 0.0 {
                return Err(CertificateError::ZeroCurrent {
                    machine: i + 1,
                    t,
                    i_q,
                });
            }
            // The applied field voltage seen through the inverse transform (62).
            let v_f =
                m.e_f[k] * i_q - (data.x_d - data.x_d_prime) * i_q * i_d - o.p_m0 - data.t_d0 * q_e * omega;
            // The cancelled own-speed term: part of the applied input, not of the law's v_f,
            // and taken out of γ_i: the design model sees γ_i + E'_q² B_ii ω.
            let own = own_susceptance.get(k_sub).copied().flatten().map_or(0.0, |b| {
                crate::plant::own_speed_term(data.t_d0, b, m.e_q_prime[k], omega)
            });
            let gamma = m.gamma[k] + own / data.t_d0;
            let saturation = data.saturation_value(m.e_q_prime[k], plant.saturation_enabled());
            row.push(Point {
                x: vec![m.delta_deg[k].to_radians() - o.delta0, omega, m.p_e[k] - o.p_m0],
                u: v_f - own,
                delta: gamma - saturation * i_q / data.t_d0,
                interconnection: gamma,
                d: d[i],
                limited: m.limits[k].any(),
            });
        }
        points.push(row);
    }
    Ok(check(
        &designed.controllers,
        &designed.plans,
        &designed.solution,
        &trace.t,
        &points,
    ))
}

/// The steam-valve loop's certificate along `trace`; subsystem k is plant machine
/// `placement[k]`.
pub fn steam_valve(
    plant: &Plant,
    op: &OperatingPoint,
    designed: &Designed<SteamValve>,
    placement: &[usize],
    trace: &Trace,
    disturbance: &Disturbance,
) -> Result<Certificate, CertificateError> {
    let n = check_counts(plant, designed.controllers.len(), placement, trace)?;
    let points = trace
        .t
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            let d = disturbance.values(n, t);
            placement
                .iter()
                .map(|&i| {
                    let m = &trace.machines[i];
                    let o = &op.machines[i];
                    Point {
                        x: vec![
                            m.delta_deg[k].to_radians() - o.delta0,
                            m.omega[k],
                            m.p_m[k] - o.p_m0,
                            m.x_e[k] - o.x_e0,
                        ],
                        u: m.p_c[k] - o.p_c0,
                        delta: m.g[k],
                        interconnection: m.g[k],
                        d: d[i],
                        limited: m.limits[k].any(),
                    }
                })
                .collect()
        })
        .collect::<Vec<Vec<Point>>>();
    Ok(check(
        &designed.controllers,
        &designed.plans,
        &designed.solution,
        &trace.t,
        &points,
    ))
}

/// The plant's machine count, once the placement fits the design, the plant and the trace.
fn check_counts(
    plant: &Plant,
    design: usize,
    placement: &[usize],
    trace: &Trace,
) -> Result<usize, CertificateError> {
    let n = plant.n_machines();
    if design != placement.len() || placement.iter().any(|&i| i >= n) || trace.machines.len() != n {
        return Err(CertificateError::MachineCount {
            design,
            placed: placement.len(),
            plant: n,
        });
    }
    if trace.is_empty() {
        return Err(CertificateError::EmptyTrace);
    }
    Ok(n)
}

/// Intervals of consecutive instants where `flags` is true.
fn intervals(t: &[f64], flags: &[bool]) -> Vec<Interval> {
    let mut out: Vec<Interval> = Vec::new();
    let mut open: Option<f64> = None;
    for (k, &f) in flags.iter().enumerate() {
        match (f, open) {
            (true, None) => open = Some(t[k]),
            (false, Some(start)) => {
                out.push(Interval { start, end: t[k - 1] });
                open = None;
            }
            _ => {}
        }
    }
    if let Some(start) = open {
        out.push(Interval {
            start,
            end: t[t.len() - 1],
        });
    }
    out
}

fn trapezoid(t: &[f64], v: &[f64]) -> f64 {
    t.windows(2)
        .zip(v.windows(2))
        .map(|(tt, vv)| 0.5 * (tt[1] - tt[0]) * (vv[0] + vv[1]))
        .sum()
}

/// `(bound − W')/scale` of subsystem `i` at its state `x` (the other subsystems at `states`),
/// with the recorded input, true unmodelled term and disturbance of `p`.
fn relative_slack<S: Subsystem>(
    c: &S,
    plans: &[Plan],
    i: usize,
    states: &[Vec<f64>],
    x: &[f64],
    p: &Point,
) -> f64 {
    let grad = c.storage_gradient(x);
    let f = c.dynamics(x, p.u, &[p.delta], p.d);
    let w_dot: f64 = grad.iter().zip(&f).map(|(g, v)| g * v).sum();
    let residue = pgdsl::verify::interconnection_residue(plans, i, states);
    let bound = c.dissipation_bound(x, p.d, residue);
    let scale = grad.iter().zip(&f).map(|(g, v)| (g * v).abs()).sum::<f64>() + bound.abs() + residue;
    if scale > 0.0 { (bound - w_dot) / scale } else { 0.0 }
}

fn check<S: Subsystem>(
    controllers: &[S],
    plans: &[Plan],
    solution: &Solution,
    t: &[f64],
    points: &[Vec<Point>],
) -> Certificate {
    let n = controllers.len();
    let mut machines: Vec<MachineCertificate> = (0..n)
        .map(|_| MachineCertificate {
            samples: points.len(),
            worst_slack: f64::INFINITY,
            violations: 0,
            worst_slack_all: f64::INFINITY,
            violations_all: 0,
            within_round_off: 0,
            bound_exceeded: Vec::new(),
            bound_exceeded_by: ExceededBy::default(),
            limits_binding: Vec::new(),
            input_deviates: Vec::new(),
            storage: Vec::with_capacity(points.len()),
        })
        .collect();
    let mut exceeded = vec![Vec::with_capacity(points.len()); n];
    let mut limited = vec![Vec::with_capacity(points.len()); n];
    let mut deviates = vec![Vec::with_capacity(points.len()); n];
    let mut y2 = Vec::with_capacity(points.len());
    let mut d2 = Vec::with_capacity(points.len());
    for row in points {
        let z: Vec<&[f64]> = row
            .iter()
            .zip(plans)
            .map(|(p, plan)| &p.x[..plan.info.kappa])
            .collect();
        let states: Vec<Vec<f64>> = row.iter().map(|p| p.x.clone()).collect();
        let mut y_sq = 0.0;
        let mut d_sq = 0.0;
        for (i, (c, p)) in controllers.iter().zip(row).enumerate() {
            let plan = &plans[i];
            let beta = plan.bounds.first().map_or(0.0, |b| b.value(&z));
            let over = p.delta.abs() > beta * (1.0 + 1e-12) + 1e-15;
            let slack = relative_slack(c, plans, i, &states, &p.x, p);
            let mut fails = slack < -TOLERANCE;
            let mut round_off = false;
            if fails {
                // A verdict must survive the round-off of the recorded state.
                // A coordinate within that round-off of zero (δ − δ0 at rest) may be zero.
                round_off = (0..p.x.len()).any(|k| {
                    let h = STATE_ULPS * f64::EPSILON * p.x[k].abs().max(1.0);
                    let zero = (p.x[k].abs() <= h).then_some(0.0);
                    [p.x[k] - h, p.x[k] + h].into_iter().chain(zero).any(|value| {
                        let mut x = p.x.clone();
                        x[k] = value;
                        let mut perturbed = states.clone();
                        perturbed[i] = x.clone();
                        relative_slack(c, plans, i, &perturbed, &x, p) >= -TOLERANCE
                    })
                });
                fails = !round_off;
            }
            let m = &mut machines[i];
            if over {
                let by = &mut m.bound_exceeded_by;
                if p.delta.abs() - beta <= ROUND_OFF {
                    by.round_off += 1;
                } else if p.interconnection.abs() - beta > ROUND_OFF {
                    by.interconnection += 1;
                } else {
                    by.saturation += 1;
                }
            }
            // Instants within round-off carry no verdict and no slack.
            let counted = if round_off { f64::INFINITY } else { slack };
            m.worst_slack_all = m.worst_slack_all.min(counted);
            m.violations_all += usize::from(fails);
            m.within_round_off += usize::from(round_off);
            let law = c.control(&p.x);
            let off = (p.u - law).abs() > 1e-9 * law.abs().max(p.u.abs()).max(1.0);
            if !over && !p.limited && !off {
                m.worst_slack = m.worst_slack.min(counted);
                m.violations += usize::from(fails);
            }
            deviates[i].push(off);
            m.storage.push(c.storage(&p.x));
            exceeded[i].push(over);
            limited[i].push(p.limited);
            let row_c = &plan.output_row;
            let y: f64 = row_c.iter().zip(&p.x).map(|(c, x)| c * x).sum();
            y_sq += y * y;
            d_sq += p.d * p.d;
        }
        y2.push(y_sq);
        d2.push(d_sq);
    }
    for (i, m) in machines.iter_mut().enumerate() {
        m.bound_exceeded = intervals(t, &exceeded[i]);
        m.limits_binding = intervals(t, &limited[i]);
        m.input_deviates = intervals(t, &deviates[i]);
    }
    let margin = plans
        .iter()
        .zip(&solution.subsystems)
        .map(|(p, s)| p.design.l * s.lambda_min_q)
        .fold(f64::INFINITY, f64::min);
    let w0: f64 = machines.iter().map(|m| m.storage[0]).sum();
    let c2 = plans.iter().map(Plan::output_gain_sq).fold(0.0, f64::max);
    let output_energy = trapezoid(t, &y2);
    let disturbance_energy = trapezoid(t, &d2);
    // W(0)/(min lλ) bounds ∫|z|²; the output adds the factor |C|² (1/4π² here).
    let initial_term = c2 * w0 / margin;
    let ratio = if disturbance_energy > 0.0 {
        (output_energy - initial_term) / disturbance_energy
    } else {
        f64::NAN
    };
    Certificate {
        machines,
        l2: L2Estimate {
            output_energy,
            disturbance_energy,
            initial_term,
            ratio,
            mu: solution.mu.l2,
        },
    }
}
