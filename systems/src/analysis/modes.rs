//! Small-signal modes of a scenario's closed loop at its steady state (`docs/analysis.md`,
//! "`pgdsl modes`: modes of the closed loop").
//!
//! The Jacobian `A = ∂f/∂x` of the whole closed loop (the plant's states and the field laws'
//! own states, every controller of the run as it drives the plant) is taken by central
//! differences at the steady state on the intact network, with the disturbance off. Its
//! eigenvalues are the modes; for each, the participation factor of state k is
//! `|v_k w_k| / Σ_j |v_j w_j|` with `v`, `w` the right and left eigenvectors (`A v = λ v`,
//! `wᵀ A = λ wᵀ`). A state whose own derivative is identically zero at the point (a frozen
//! exciter, a held turbine) is left out: its row of A is zero, so it only adds an eigenvalue 0
//! and moves no other mode.
//!
//! The laws are linearized as evaluated continuously: a sampled law's hold is not in the
//! Jacobian. Limits are the plant's at the steady state; a limit that binds there makes the
//! linearization one-sided, and the residual `|f(x0)|` is reported so that a point that is not
//! an equilibrium shows.

use faer::c64;
use faer::linalg::solvers::DenseSolveCore;
use nalgebra::DMatrix;
use serde::Serialize;

use super::AnalysisError;
use super::run::{Prepared, context, controls, run_setup};
use crate::cases::{Case, ControllerKind, LineReading};
use crate::design_file::DesignedLoop;
use crate::plant::{closed_loop_rhs, closed_loop_state, closed_loop_state_names};

/// Relative step of the central differences: `h_k = STEP · max(1, |x_k|)`. The truncation
/// error is of order `h² f'''` (1e-12 of the third derivative) and the round-off of order
/// `ε/h ≈ 2e-10` of the right-hand side.
const STEP: f64 = 1e-6;

/// A real part this small against `|λ|` is zero to the accuracy of the differences.
pub const MARGINAL: f64 = 1e-7;

/// An eigenvalue this small (1/s) is zero: a reference angle, a free integrator. A repeated
/// zero eigenvalue (the angle and speed of a network without an infinite bus or damping) is a
/// Jordan block, which the differences' round-off of about 1e-10 splits by
/// `√(1e-10 ‖A‖)`, up to 1e-4 s⁻¹ here; and a time constant of a thousand seconds is beyond any
/// transient study.
pub const ZERO: f64 = 1e-3;

/// How many states name a mode (its largest participation factors).
const PARTICIPANTS: usize = 3;

/// One state's share of a mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Participation {
    pub machine: String,
    /// The state's name in its model (`delta`, `psi_kd`, `exciter.vr`, `zeta`).
    pub state: String,
    /// The normalized participation factor (the mode's factors sum to 1).
    pub factor: f64,
}

/// One eigenvalue of the closed loop. Of a complex pair, only the one with `Im λ > 0` is
/// listed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// `Re λ` (1/s).
    pub real: f64,
    /// `Im λ` (rad/s).
    pub imag: f64,
    /// `Im λ / 2π` (Hz).
    pub frequency_hz: f64,
    /// `−Re λ / |λ|`: 1 for a real negative eigenvalue, negative for an unstable mode; `None`
    /// for `|λ| ≤` [`ZERO`] (a reference angle, two integrators on one quantity), where it is
    /// undefined.
    pub damping_ratio: Option<f64>,
    /// `Re λ > MARGINAL · max(|λ|, 1 s⁻¹)`, beyond the Jacobian's accuracy ([`MARGINAL`]),
    /// and `|λ| >` [`ZERO`]: an undamped swing of a lossless machine (`Re λ = 0`) or a reference
    /// angle is not unstable, whatever the sign of its round-off.
    pub unstable: bool,
    /// The states with the largest participation factors, largest first (empty for a mode
    /// beyond the `described` ones).
    pub participation: Vec<Participation>,
}

/// The modes of one controller's closed loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModalAnalysis {
    pub controller: ControllerKind,
    /// States in the Jacobian (the plant's and the laws' own, frozen ones left out).
    pub states: usize,
    /// States left out because their row of the Jacobian is exactly zero (frozen or held:
    /// their derivative does not move with any state).
    pub frozen_states: usize,
    /// `max_k |f_k(x0)|` at the linearization point (0 at an equilibrium, up to round-off).
    pub residual: f64,
    /// Every mode, the rightmost (least stable) first.
    pub modes: Vec<Mode>,
}

impl ModalAnalysis {
    /// The unstable modes ([`Mode::unstable`]).
    pub fn unstable(&self) -> impl Iterator<Item = &Mode> {
        self.modes.iter().filter(|m| m.unstable)
    }
}

/// The modes of every controller of `case`'s run list ([`modes`]), on the single reading.
pub fn case_modes(case: &Case, described: usize) -> Result<Vec<ModalAnalysis>, AnalysisError> {
    each_controller(case, |prepared, kind, design| {
        modes(case, prepared, kind, design, described)
    })
}

/// `analyse` of every controller of `case`'s run list, on the single reading, with the case's
/// design.
pub(super) fn each_controller<T>(
    case: &Case,
    analyse: impl Fn(&Prepared, ControllerKind, Option<&DesignedLoop>) -> Result<T, AnalysisError>,
) -> Result<Vec<T>, AnalysisError> {
    let design = super::run::design(case, &case.controller.run)?;
    let prepared = super::run::prepare(case, LineReading::Single)?;
    (case.controller.run.iter())
        .map(|&kind| analyse(&prepared, kind, design.as_ref()))
        .collect()
}

/// The modes of `kind`'s closed loop in `case` at its steady state (see the module's text),
/// with the participation factors of the `described` least stable ones (0: the eigenvalues
/// alone, without eigenvectors).
pub fn modes(
    case: &Case,
    prepared: &Prepared,
    kind: ControllerKind,
    design: Option<&DesignedLoop>,
    described: usize,
) -> Result<ModalAnalysis, AnalysisError> {
    let fail = failing(case, kind);
    let point = Point::new(case, prepared, kind, design, &fail)?;
    let n = point.x0.len();
    let f = |x: &[f64]| -> Result<Vec<f64>, AnalysisError> {
        let mut dx = vec![0.0; x.len()];
        closed_loop_rhs(
            &point.plant,
            &point.net,
            point.op,
            &point.controls,
            &point.d,
            point.t,
            x,
            &mut dx,
        )
        .map_err(|e| fail(e.to_string()))?;
        Ok(dx)
    };
    let f0 = f(&point.x0)?;
    let residual = f0.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let jacobian = differences(&f, &point.x0, n)?;
    // A state whose derivative is identically zero (exactly, not up to a tolerance: a held
    // input's state has no right-hand side at all) only adds an eigenvalue 0.
    let kept = moving_states(&[&jacobian]);
    let a = DMatrix::from_fn(kept.len(), kept.len(), |r, c| jacobian[(kept[r], kept[c])]);
    let names = point.names(&kept, &fail)?;
    let modes = decompose(a, described, |l| l)
        .map_err(fail)?
        .into_iter()
        .map(|(l, shares)| mode(l, shares, &names))
        .collect();
    Ok(ModalAnalysis {
        controller: kind,
        states: kept.len(),
        frozen_states: n - kept.len(),
        residual,
        modes,
    })
}

/// The linearization error of `kind`'s closed loop in `case`, with its `problem`.
pub(super) fn failing(case: &Case, kind: ControllerKind) -> impl Fn(String) -> AnalysisError + '_ {
    move |problem: String| AnalysisError::Linearization {
        file: case.source.clone(),
        context: context(LineReading::Single, kind),
        problem,
    }
}

/// A closed loop's linearization point: the steady state on the intact network, the
/// disturbance off, with everything its right-hand side needs.
pub(super) struct Point<'a> {
    pub plant: std::borrow::Cow<'a, crate::plant::Plant>,
    pub op: &'a crate::plant::OperatingPoint,
    pub controls: Vec<crate::plant::MachineControl>,
    pub net: crate::plant::ReducedNetwork,
    pub t: f64,
    pub d: Vec<f64>,
    /// The closed loop's state ([`closed_loop_state`]) at the steady state.
    pub x0: Vec<f64>,
}

impl<'a> Point<'a> {
    /// `kind`'s closed loop of `case` at its steady state; `fail` words an error.
    pub fn new(
        case: &Case,
        prepared: &'a Prepared,
        kind: ControllerKind,
        design: Option<&DesignedLoop>,
        fail: &dyn Fn(String) -> AnalysisError,
    ) -> Result<Self, AnalysisError> {
        let (plant, _) = run_setup(case, prepared, kind)?;
        let op = &prepared.op;
        let controls = controls(case, prepared, kind, design)?;
        let net = plant
            .reduce_intact()
            .map_err(|e| fail(format!("the intact network: {e}")))?;
        let t = prepared.study.scenario.t_start;
        let x0 =
            closed_loop_state(&plant, &net, op, &controls, t, &op.state).map_err(|e| fail(e.to_string()))?;
        let d = vec![0.0; plant.n_machines()];
        Ok(Self {
            plant,
            op,
            controls,
            net,
            t,
            d,
            x0,
        })
    }

    /// Each `kept` state's machine and name.
    pub fn names(
        &self,
        kept: &[usize],
        fail: &dyn Fn(String) -> AnalysisError,
    ) -> Result<Vec<(String, String)>, AnalysisError> {
        let all_names = closed_loop_state_names(&self.plant, &self.controls);
        (kept.iter())
            .map(|&k| match all_names.get(k) {
                Some(Some((i, name))) => Ok((self.plant.machines()[*i].name.clone(), name.clone())),
                _ => Err(fail(format!("state #{k} of the closed loop has no name"))),
            })
            .collect()
    }
}

/// A function of the closed loop's state (or of the held commands) whose Jacobian is taken.
pub(super) type Evaluated<'f> = &'f dyn Fn(&[f64]) -> Result<Vec<f64>, AnalysisError>;

/// `∂f/∂x` at `x0` by central differences (`rows` outputs), step `STEP · max(1, |x_k|)`.
pub(super) fn differences(f: Evaluated<'_>, x0: &[f64], rows: usize) -> Result<DMatrix<f64>, AnalysisError> {
    let mut jacobian = DMatrix::<f64>::zeros(rows, x0.len());
    let mut x = x0.to_vec();
    for k in 0..x0.len() {
        let h = STEP * x0[k].abs().max(1.0);
        x[k] = x0[k] + h;
        let up = f(&x)?;
        x[k] = x0[k] - h;
        let down = f(&x)?;
        x[k] = x0[k];
        for (r, (a, b)) in up.iter().zip(&down).enumerate() {
            jacobian[(r, k)] = (a - b) / (2.0 * h);
        }
    }
    Ok(jacobian)
}

/// The states whose row is not exactly zero in every one of `matrices` (each with a row per
/// state): the others never move.
pub(super) fn moving_states(matrices: &[&DMatrix<f64>]) -> Vec<usize> {
    let n = matrices.first().map_or(0, |m| m.nrows());
    (0..n)
        .filter(|&r| matrices.iter().any(|m| m.row(r).iter().any(|&v| v != 0.0)))
        .collect()
}

/// The [`Mode`] of the eigenvalue `l` (1/s) with its largest participation factors `shares`
/// (indices into `names`).
pub(super) fn mode(l: c64, shares: Shares, names: &[(String, String)]) -> Mode {
    let norm = l.re.hypot(l.im);
    Mode {
        real: l.re,
        imag: l.im,
        frequency_hz: l.im / std::f64::consts::TAU,
        damping_ratio: (norm > ZERO).then(|| -l.re / norm),
        unstable: norm > ZERO && l.re > MARGINAL * norm.max(1.0),
        participation: (shares.into_iter())
            .map(|(k, factor)| Participation {
                machine: names[k].0.clone(),
                state: names[k].1.clone(),
                factor,
            })
            .collect(),
    }
}

/// Scales `a` in place by a diagonal similarity `D⁻¹ a D` (powers of 2, exact) until each
/// state's row and column have comparable norms (Parlett and Reinsch's balancing, as LAPACK's
/// `gebal` without its permutations).
fn balance(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    for _sweep in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let off = |entry: &dyn Fn(usize) -> f64| -> f64 {
                (0..n).filter(|&k| k != i).map(|k| entry(k).abs()).sum()
            };
            let (mut c, r) = (off(&|k| a[(k, i)]), off(&|k| a[(i, k)]));
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            while c < r / 2.0 {
                f *= 2.0;
                c *= 4.0;
            }
            while c >= r * 2.0 {
                f /= 2.0;
                c /= 4.0;
            }
            if (c + r) / f < 0.95 * s {
                converged = false;
                a.row_mut(i).iter_mut().for_each(|x| *x /= f);
                a.column_mut(i).iter_mut().for_each(|x| *x *= f);
            }
        }
        if converged {
            return;
        }
    }
}

/// A mode's largest participation factors: `(state, factor)`, largest first.
pub(super) type Shares = Vec<(usize, f64)>;

/// The eigenvalues of `a` with `Im λ ≥ 0`, each mapped to a continuous-time eigenvalue by
/// `lambda` (the identity for a Jacobian, `ln z / h` for a sampled loop's map), the rightmost
/// `lambda` first, each with its largest participation factors (for the `described` first
/// ones; empty for the others).
pub(super) fn decompose(
    mut a: DMatrix<f64>,
    described: usize,
    lambda: impl Fn(c64) -> c64,
) -> Result<Vec<(c64, Shares)>, String> {
    // Balanced, the matrix's rows and columns are of one size, though its modes span five
    // orders of magnitude; the eigenvalues are the same, and so are the participation factors
    // (`v_k w_k` is invariant under a diagonal similarity).
    balance(&mut a);
    let m = a.nrows();
    let matrix = faer::Mat::<f64>::from_fn(m, m, |r, c| a[(r, c)]);
    let failed = |e| format!("the eigenvalues of the {m}×{m} matrix: {e:?}");
    // The eigenvectors only when some mode is to be described.
    let (values, vectors): (Vec<c64>, _) = if described == 0 {
        (matrix.eigenvalues().map_err(failed)?, None)
    } else {
        let eigen = matrix.eigen().map_err(failed)?;
        let values = (0..m).map(|k| eigen.S()[k]).collect();
        // The left eigenvectors are the rows of V⁻¹ (`V⁻¹ A = Λ V⁻¹`).
        let left = eigen.U().partial_piv_lu().inverse();
        (values, Some((eigen.U().to_owned(), left)))
    };
    if let Some(l) = values.iter().find(|l| !(l.re.is_finite() && l.im.is_finite())) {
        return Err(format!("the matrix has a non-finite eigenvalue {l:?}"));
    }
    let mapped: Vec<c64> = values.iter().map(|&v| lambda(v)).collect();
    let mut order: Vec<usize> = (0..m).filter(|&k| values[k].im >= 0.0).collect();
    order.sort_by(|&p, &q| {
        (mapped[q].re.total_cmp(&mapped[p].re)).then(mapped[q].im.total_cmp(&mapped[p].im))
    });
    Ok(order
        .into_iter()
        .enumerate()
        .map(|(rank, k)| {
            let shares = match &vectors {
                Some((right, left)) if rank < described => {
                    let factors: Vec<f64> = (0..m).map(|s| (right[(s, k)] * left[(k, s)]).norm()).collect();
                    largest_shares(&factors)
                }
                _ => Vec::new(),
            };
            (mapped[k], shares)
        })
        .collect())
}

/// The [`PARTICIPANTS`] largest of a mode's participation factors `|v_k w_k|`, normalized to
/// sum to 1 over all states, largest first; empty if they do not sum to a positive number.
fn largest_shares(factors: &[f64]) -> Shares {
    let total: f64 = factors.iter().sum();
    if !(total.is_finite() && total > 0.0) {
        return Vec::new();
    }
    let mut ranked: Vec<(usize, f64)> = factors.iter().map(|v| v / total).enumerate().collect();
    ranked.sort_by(|x, y| y.1.total_cmp(&x.1).then(x.0.cmp(&y.0)));
    ranked.truncate(PARTICIPANTS);
    ranked
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each eigenvalue of a triangular matrix belongs to its own state alone, couplings or
    /// not: its right eigenvector vanishes below the state, its left one above. They come
    /// rightmost first.
    #[test]
    fn a_triangular_matrixs_modes_belong_to_their_own_states() {
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 2.0, 0.5, 0.0, -5.0, 3.0, 0.0, 0.0, -20.0]);
        let modes = decompose(a, 3, |l| l).unwrap();
        for (k, (l, shares)) in modes.iter().enumerate() {
            assert!(
                (l.re - [-1.0, -5.0, -20.0][k]).abs() < 1e-12 && l.im == 0.0,
                "{l:?}"
            );
            assert_eq!(shares[0].0, k, "{shares:?}");
            assert!((shares[0].1 - 1.0).abs() < 1e-12, "{shares:?}");
        }
    }

    /// An oscillator `x'' = −ω² x − 2ζω x'` is one mode whose two states share it equally,
    /// listed once (`Im λ > 0`), with its damping.
    #[test]
    fn an_oscillators_states_share_its_mode() {
        let (w, zeta) = (7.0, 0.1);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * zeta * w]);
        let modes = decompose(a, 1, |l| l).unwrap();
        assert_eq!(modes.len(), 1);
        let (l, shares) = &modes[0];
        assert!((l.re + zeta * w).abs() < 1e-12, "{l:?}");
        assert!((l.im - w * (1.0 - zeta * zeta).sqrt()).abs() < 1e-12, "{l:?}");
        assert!(shares.iter().all(|(_, f)| (f - 0.5).abs() < 1e-12), "{shares:?}");
    }

    /// Balancing brings a badly scaled matrix's rows and columns to one size each and keeps its
    /// eigenvalues (against faer's on the matrix as it is); the participation factors of a
    /// matrix and of a diagonal similarity of it are the same.
    #[test]
    fn balancing_and_scaling_change_neither_eigenvalues_nor_participation() {
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                -1.0, 1e6, 0.0, 2.0, 1e-6, -2.0, 3e5, 0.0, 0.0, 1e-5, -3.0, 1.0, 0.5, 0.0, 1.0, -4.0,
            ],
        );
        let mut b = a.clone();
        balance(&mut b);
        // Each state's off-diagonal row and column are within a factor of a few of each other
        // (they were 1e11 apart).
        for i in 0..4 {
            let off = |v: Vec<f64>| -> f64 { (0..4).filter(|&k| k != i).map(|k| v[k].abs()).sum() };
            let (c, r) = (
                off(b.column(i).iter().copied().collect()),
                off(b.row(i).iter().copied().collect()),
            );
            assert!(
                (0.2..5.0).contains(&(c / r)),
                "state {i}: column {c}, row {r}\n{b}"
            );
        }
        let raw = faer::Mat::<f64>::from_fn(4, 4, |r, c| a[(r, c)])
            .eigenvalues()
            .unwrap();
        let ours = decompose(a.clone(), 0, |l| l).unwrap();
        for (l, _) in &ours {
            let nearest = raw.iter().map(|r| (r - l).norm()).fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-9 * l.norm().max(1.0), "{l:?} not among {raw:?}");
        }
        let d = [1.0, 1e3, 1e-2, 7.0];
        let scaled = DMatrix::from_fn(4, 4, |r, c| a[(r, c)] * d[c] / d[r]);
        for ((l, p), (m, q)) in decompose(a, 4, |l| l)
            .unwrap()
            .iter()
            .zip(&decompose(scaled, 4, |l| l).unwrap())
        {
            assert!((l - m).norm() < 1e-9 * l.norm().max(1.0), "{l:?} {m:?}");
            for ((i, f), (j, g)) in p.iter().zip(q) {
                assert!(i == j && (f - g).abs() < 1e-9, "{p:?} {q:?}");
            }
        }
    }
}
