//! The closed loop with its laws sampled: the modes of the sampled-data loop at a period, and
//! the longest period that keeps it stable (`docs/analysis.md`, "`pgdsl modes --period`: the
//! sampled loop").
//!
//! A sampled law reads the machine at `t_k = k h` and holds its command (the field's `E_f`, the
//! valve's `P_c`) until the next sample; everything else, its own states included, runs
//! continuously (`plant::sampled_inputs`). Linearized at the steady state, the loop between two
//! samples is `x' = A x + B u` with `u` the held commands, and a sample sets `u = K x`. Over one
//! period, then,
//!
//! ```text
//! x_{k+1} = (Φ + Γ K) x_k,    [Φ Γ; 0 I] = exp([A B; 0 0] h)
//! ```
//!
//! (the zero-order hold's exact discretization). The loop is stable when every multiplier z of
//! `Φ + Γ K` lies inside the unit circle; `λ = ln z / h` is its mode in continuous time, and as
//! `h → 0` these tend to the eigenvalues of `A + B K`, the continuous law's Jacobian
//! (`super::modes`). A negative real multiplier is a period-two oscillation: the command
//! alternating from one sample to the next, at `f = 1/(2h)`.
//!
//! `A`, `B` and `K` are taken by the central differences of `super::modes`, once; only the
//! exponential depends on `h`.

use nalgebra::DMatrix;
use serde::Serialize;

use super::AnalysisError;
use super::modes::{Mode, Point, decompose, differences, each_controller, failing, mode, moving_states};
use super::run::Prepared;
use crate::cases::{Case, ControllerKind};
use crate::design_file::DesignedLoop;
use crate::plant::{Evaluation, SampleKind, closed_loop_rhs_held, sampled_commands, sampled_inputs};

/// The periods the bound's search tries first: `SHORTEST · 2^k`, then [`LONGEST`] itself (s).
pub const SHORTEST: f64 = 1e-4;
pub const LONGEST: f64 = 1.0;
/// The shortest period [`sampled_modes`] takes (s): below it `ln z / h` is the round-off of
/// `z` (about 1e-16) divided by `h`, and a mode at rest could read as unstable.
pub const MIN_PERIOD: f64 = 1e-6;
/// The bound's bracket is refined until its ends are within this ratio.
const BRACKET: f64 = 1.01;

/// One held command of the sampled loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeldInput {
    pub machine: String,
    pub kind: SampleKind,
}

/// The sampled loop's modes at one period.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledModes {
    pub controller: ControllerKind,
    /// The sampling period `h` (s).
    pub period: f64,
    /// The commands the laws hold between samples.
    pub inputs: Vec<HeldInput>,
    /// States in the map (the plant's and the laws' own, frozen ones left out).
    pub states: usize,
    pub frozen_states: usize,
    /// The largest `|z|` of the map. Stability is judged mode by mode ([`Mode::unstable`],
    /// with its tolerances): a reference angle or two integrators on one quantity give
    /// `|z| = 1` up to round-off in a stable loop.
    pub spectral_radius: f64,
    /// Every mode as `λ = ln z / h`, the rightmost first; `Im λ` is at most `π/h`, which a
    /// negative real multiplier reaches (`frequency_hz = 1/(2h)`). A continuous mode faster
    /// than that is aliased: its `Re λ` is right, its frequency is known only modulo `1/h`.
    pub modes: Vec<Mode>,
}

impl SampledModes {
    /// The unstable modes (`|z| > 1` beyond the differences' accuracy, [`Mode::unstable`]).
    pub fn unstable(&self) -> impl Iterator<Item = &Mode> {
        self.modes.iter().filter(|m| m.unstable)
    }
}

/// The longest period the sampled loop stays stable at.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SamplingBound {
    pub controller: ControllerKind,
    /// The commands the laws hold between samples (empty: nothing is sampled, there is no
    /// bound, and `pgdsl modes` without a period gives the loop's modes).
    pub inputs: Vec<HeldInput>,
    /// The longest period (s) found stable, with every shorter period the search tried
    /// stable too; `None` if the loop is unstable at the shortest, [`SHORTEST`].
    pub stable_up_to: Option<f64>,
    /// The shortest period (s) found unstable, within 1 % above `stable_up_to`; `None` if the
    /// loop is stable at every period tried, up to [`LONGEST`].
    pub unstable_from: Option<f64>,
    /// The sampled loop's least stable unstable mode at `unstable_from`, with its
    /// participation factors.
    pub failing_mode: Option<Mode>,
}

/// A closed loop linearized for sampling: `x' = A x + B u` between samples, `u = K x` at them,
/// over the moving states only.
struct Linearized {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    k: DMatrix<f64>,
    names: Vec<(String, String)>,
    inputs: Vec<HeldInput>,
    frozen: usize,
}

impl Linearized {
    /// `kind`'s closed loop of `case`, its laws sampled (at any period: `A`, `B`, `K` do not
    /// depend on it).
    fn new(
        case: &Case,
        prepared: &Prepared,
        kind: ControllerKind,
        design: Option<&DesignedLoop>,
    ) -> Result<Self, AnalysisError> {
        let fail = failing(case, kind);
        let mut sampled = case.clone();
        sampled.controller.evaluation = Evaluation::Sampled { period: 1e-3 };
        let point = Point::new(&sampled, prepared, kind, design, &fail)?;
        let held = sampled_inputs(&point.controls);
        let (plant, net, op, controls) = (&*point.plant, &point.net, point.op, &point.controls);
        let commands = |x: &[f64]| {
            sampled_commands(plant, net, op, controls, point.t, x).map_err(|e| fail(e.to_string()))
        };
        let u0 = commands(&point.x0)?;
        let rhs = |x: &[f64], u: &[f64]| {
            let mut dx = vec![0.0; x.len()];
            closed_loop_rhs_held(plant, net, op, controls, &point.d, point.t, x, u, &mut dx)
                .map_err(|e| fail(e.to_string()))?;
            Ok(dx)
        };
        let n = point.x0.len();
        let a = differences(&|x| rhs(x, &u0), &point.x0, n)?;
        let b = differences(&|u| rhs(&point.x0, u), &u0, n)?;
        let k = differences(&commands, &point.x0, held.len())?;
        // A state that neither the state nor a command moves stays put: a multiplier 1 of its
        // own (its row of Φ + ΓK is a unit row), which leaving it out changes nothing else.
        let kept = moving_states(&[&a, &b]);
        let pick = |m: &DMatrix<f64>, rows: &[usize], cols: &[usize]| {
            DMatrix::from_fn(rows.len(), cols.len(), |r, c| m[(rows[r], cols[c])])
        };
        let all_inputs: Vec<usize> = (0..held.len()).collect();
        let inputs = (held.iter())
            .map(|&(i, kind)| HeldInput {
                machine: plant.machines()[i].name.clone(),
                kind,
            })
            .collect();
        Ok(Self {
            a: pick(&a, &kept, &kept),
            b: pick(&b, &kept, &all_inputs),
            k: pick(&k, &all_inputs, &kept),
            names: point.names(&kept, &fail)?,
            inputs,
            frozen: n - kept.len(),
        })
    }

    /// The map `Φ + Γ K` of one period `h`.
    fn map(&self, h: f64) -> DMatrix<f64> {
        one_period(&self.a, &self.b, &self.k, h)
    }

    /// The modes `ln z / h` of the map at `h`, the `described` least stable with their
    /// participation factors, and the largest `|z|`.
    fn modes(&self, h: f64, described: usize) -> Result<(f64, Vec<Mode>), String> {
        let map = self.map(h);
        let found = decompose(map, described, |z| continuous(z, h))?;
        let radius = (found.iter())
            .map(|(l, _)| (l.re * h).exp())
            .fold(0.0_f64, f64::max);
        let modes = (found.into_iter())
            .map(|(l, shares)| mode(l, shares, &self.names))
            .collect();
        Ok((radius, modes))
    }

    /// Whether the sampled loop is stable at `h`: no mode unstable (the flag is not monotone
    /// in `Re λ`: a zero mode's round-off may lead the list, unflagged).
    fn stable_at(&self, h: f64) -> Result<bool, String> {
        let (_, modes) = self.modes(h, 0)?;
        Ok(!modes.iter().any(|m| m.unstable))
    }

    /// The least stable of the unstable modes at `h`, with its participation factors.
    fn failing_mode(&self, h: f64) -> Result<Option<Mode>, String> {
        let (_, modes) = self.modes(h, self.a.nrows())?;
        Ok(modes.into_iter().find(|m| m.unstable))
    }
}

/// `λ = ln z / h` on the principal branch with `Im λ ≥ 0` (a multiplier on the negative real
/// axis gives `π/h` whatever the sign of its zero imaginary part); a multiplier of exactly 0 (a
/// dead-beat state) is taken as the smallest positive normal number, so that `λ` stays finite.
fn continuous(z: faer::c64, h: f64) -> faer::c64 {
    let modulus = z.norm().max(f64::MIN_POSITIVE);
    faer::c64::new(modulus.ln() / h, z.im.abs().atan2(z.re) / h)
}

/// `Φ + Γ K` for the period `h`, from `exp([A B; 0 0] h)`.
fn one_period(a: &DMatrix<f64>, b: &DMatrix<f64>, k: &DMatrix<f64>, h: f64) -> DMatrix<f64> {
    let (n, m) = (a.nrows(), b.ncols());
    let mut augmented = DMatrix::<f64>::zeros(n + m, n + m);
    augmented.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    augmented.view_mut((0, n), (n, m)).copy_from(&(b * h));
    let e = augmented.exp();
    let phi = e.view((0, 0), (n, n)).into_owned();
    let gamma = e.view((0, n), (n, m)).into_owned();
    phi + gamma * k
}

/// A period must be finite and at least [`MIN_PERIOD`].
fn check_period(h: f64) -> Result<(), AnalysisError> {
    if h.is_finite() && h >= MIN_PERIOD {
        Ok(())
    } else {
        Err(AnalysisError::SamplingPeriod {
            period: h,
            problem: format!("must be finite and at least {MIN_PERIOD:e} s"),
        })
    }
}

/// The modes of `kind`'s closed loop in `case` at its steady state with its laws sampled every
/// `period` s (see the module's text), the `described` least stable with their participation
/// factors.
pub fn sampled_modes(
    case: &Case,
    prepared: &Prepared,
    kind: ControllerKind,
    design: Option<&DesignedLoop>,
    period: f64,
    described: usize,
) -> Result<SampledModes, AnalysisError> {
    check_period(period)?;
    let loop_ = Linearized::new(case, prepared, kind, design)?;
    let (spectral_radius, modes) = loop_.modes(period, described).map_err(failing(case, kind))?;
    Ok(SampledModes {
        controller: kind,
        period,
        inputs: loop_.inputs.clone(),
        states: loop_.a.nrows(),
        frozen_states: loop_.frozen,
        spectral_radius,
        modes,
    })
}

/// The longest period at which `kind`'s sampled loop in `case` is stable: periods
/// [`SHORTEST`]`· 2^k`, then [`LONGEST`], until the first unstable one, then the bracket halved
/// (in the logarithm) to 1 %. Only these periods are tried: a loop stable at some longer
/// period beyond an unstable one, or unstable in a narrow band between two stable ones, is not
/// looked for.
pub fn sampling_bound(
    case: &Case,
    prepared: &Prepared,
    kind: ControllerKind,
    design: Option<&DesignedLoop>,
) -> Result<SamplingBound, AnalysisError> {
    let fail = failing(case, kind);
    let loop_ = Linearized::new(case, prepared, kind, design)?;
    let bound = |stable_up_to, unstable_from, failing_mode| SamplingBound {
        controller: kind,
        inputs: loop_.inputs.clone(),
        stable_up_to,
        unstable_from,
        failing_mode,
    };
    // Nothing held: the period changes nothing, and the continuous modes say it all.
    if loop_.inputs.is_empty() {
        return Ok(bound(None, None, None));
    }
    let mut stable: Option<f64> = None;
    let mut h = SHORTEST;
    let mut unstable = loop {
        if !loop_.stable_at(h).map_err(&fail)? {
            break h;
        }
        stable = Some(h);
        if h >= LONGEST {
            return Ok(bound(stable, None, None));
        }
        h = (2.0 * h).min(LONGEST);
    };
    if let Some(mut lo) = stable {
        while unstable / lo > BRACKET {
            let mid = (lo * unstable).sqrt();
            if loop_.stable_at(mid).map_err(&fail)? {
                lo = mid;
            } else {
                unstable = mid;
            }
        }
        stable = Some(lo);
    }
    let worst = loop_.failing_mode(unstable).map_err(&fail)?;
    Ok(bound(stable, Some(unstable), worst))
}

/// [`sampled_modes`] of every controller of `case`'s run list at `period`.
pub fn case_sampled_modes(
    case: &Case,
    period: f64,
    described: usize,
) -> Result<Vec<SampledModes>, AnalysisError> {
    check_period(period)?;
    each_controller(case, |prepared, kind, design| {
        sampled_modes(case, prepared, kind, design, period, described)
    })
}

/// [`sampling_bound`] of every controller of `case`'s run list.
pub fn case_sampling_bounds(case: &Case) -> Result<Vec<SamplingBound>, AnalysisError> {
    each_controller(case, |prepared, kind, design| {
        sampling_bound(case, prepared, kind, design)
    })
}

#[cfg(test)]
mod tests {
    use faer::c64;

    use super::*;

    /// A scalar loop `x' = a x + b u`, `u = −k x` held: one period multiplies by
    /// `e^{ah} − (bk/a)(e^{ah} − 1)`, which leaves the unit circle through −1 at
    /// `h = ln((bk + a)/(bk − a))/a`.
    #[test]
    fn one_period_of_a_scalar_loop_is_its_closed_form() {
        let (a, b, k) = (-2.0, 3.0, 5.0);
        let m = |h: f64| (a * h).exp() - (b * k / a) * ((a * h).exp() - 1.0);
        for h in [1e-3, 0.05, 0.2, 1.0] {
            let map = one_period(
                &DMatrix::from_element(1, 1, a),
                &DMatrix::from_element(1, 1, b),
                &DMatrix::from_element(1, 1, -k),
                h,
            );
            assert!(
                (map[(0, 0)] - m(h)).abs() < 1e-13,
                "h = {h}: {} vs {}",
                map[(0, 0)],
                m(h)
            );
        }
        let critical = ((b * k + a) / (b * k - a)).ln() / a;
        assert!((m(critical) + 1.0).abs() < 1e-12, "{}", m(critical));
    }

    /// `ln z / h` keeps `Im λ ≥ 0` on the negative real axis whatever the sign of the zero
    /// imaginary part, and stays finite for a multiplier of 0.
    #[test]
    fn the_continuous_mode_of_a_multiplier() {
        let h = 0.01;
        for im in [0.0, -0.0] {
            let l = continuous(c64::new(-0.5, im), h);
            assert!(
                (l.re - 0.5_f64.ln() / h).abs() < 1e-12 && (l.im - std::f64::consts::PI / h).abs() < 1e-9
            );
        }
        let dead = continuous(c64::new(0.0, 0.0), h);
        assert!(
            dead.re.is_finite() && dead.re < -7e4 && dead.im == 0.0,
            "{dead:?}"
        );
        let pair = continuous(c64::from_polar(0.9, 0.3), h);
        assert!((pair.re - 0.9_f64.ln() / h).abs() < 1e-12 && (pair.im - 30.0).abs() < 1e-12);
    }

    /// A double integrator `x'' = u` under a sampled PD law `u = −4 x − 2 x'` is stable at short
    /// periods with modes near the continuous `A + BK`'s, marginal at h = 1 s and unstable
    /// beyond.
    #[test]
    fn a_sampled_pd_loop_tends_to_its_continuous_modes_and_fails_when_slow() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let k = DMatrix::from_row_slice(1, 2, &[-4.0, -2.0]);
        let eigenvalues = faer::Mat::<f64>::from_fn(2, 2, |r, c| (&a + &b * &k)[(r, c)])
            .eigenvalues()
            .unwrap();
        let h = 1e-5;
        let sampled = decompose(one_period(&a, &b, &k, h), 0, |z| continuous(z, h)).unwrap();
        let top = eigenvalues.iter().find(|l| l.im >= 0.0).unwrap();
        assert!(
            (sampled[0].0 - top).norm() < 1e-3,
            "{:?} vs {top:?}",
            sampled[0].0
        );
        let radius = |h: f64| {
            let map = one_period(&a, &b, &k, h);
            faer::Mat::<f64>::from_fn(2, 2, |r, c| map[(r, c)])
                .eigenvalues()
                .unwrap()
                .iter()
                .map(|z: &c64| z.norm())
                .fold(0.0, f64::max)
        };
        // `Φ + ΓK = [1 − 2h², h − h²; −4h, 1 − 2h]`: at h = 1 a double multiplier at −1.
        assert!(radius(0.1) < 1.0, "{}", radius(0.1));
        assert!((radius(1.0) - 1.0).abs() < 1e-6, "{}", radius(1.0));
        assert!(radius(1.2) > 1.0, "{}", radius(1.2));
    }
}
