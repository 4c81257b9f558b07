//! Design constants chosen, not fixed: the practical method's search (`docs/theory.md` §7).
//!
//! The recursion of §2 is correct for any positive constants `Q, ε, ρ, τ, l, c`; the paper
//! picks one set by hand for its two machines. On a network the same set gives gains of
//! 1e5–1e12, because φ_i' of (54) grows as `1/ρ_i` times the squared bounds and the law's
//! gains grow roughly as the cube of `K1 = ε + φ' k_0²/(2τ)` (the closed form of §3). Which
//! constants are free, and what each costs:
//!
//! - `τ` sets the L2 level: `μ = n^d max_i τ_i / (4π² min_i l_i λmin Q_i)` of (59) is linear
//!   in a shared τ. The search starts every machine at the largest τ that meets the level `μ*`
//!   asked for and may lower a machine's τ (never raise it above that).
//! - `ρ_i` divides φ_i' but adds `½ Σρ` to every machine's `C`; `ε_i` and `c_i` trade the
//!   z-block's and the chain's own gains. These three per machine are searched.
//! - `Q` and `l` are kept: μ scales as `τ / (l λmin Q)`, so scaling them only rescales τ.
//!
//! The objective is the largest gain of the law at the origin, `max_k |∂u_i/∂x_k|` over every
//! machine i. Its surrogate `log Σ_i G_i^p` (p = 8) is dominated by the largest machine yet
//! still rewards lowering the others, so that a coordinate search does not stall. The search
//! is a compass search in `log` of each constant: steps of ×10 first, then halved in the
//! exponent down to ×10^(1/16); deterministic, so that a design file it writes regenerates
//! byte for byte.

use pgdsl::Subsystem;
use serde::Serialize;

use crate::design_file::{DesignFile, DesignFileError, DesignedLoop};

/// The exponent of the surrogate `Σ_i G_i^p` of the largest gain.
const SURROGATE_POWER: f64 = 8.0;
/// The search's first and last step in `log10` of a constant.
const FIRST_STEP: f64 = 1.0;
const LAST_STEP: f64 = 1.0 / 16.0;
/// The range each searched constant stays in (in the constant's own units).
const EPSILON_RANGE: (f64, f64) = (1e-2, 1e4);
const RHO_RANGE: (f64, f64) = (1e-3, 1e3);
const C_RANGE: (f64, f64) = (1e-3, 1e3);
/// `τ` stays within `[TAU_FLOOR, 1] × τ_max`: below the level's τ a machine attenuates more
/// than asked, which may lower its gains (a smaller `σ²/(2τ)` is not always a larger one).
const TAU_FLOOR: f64 = 1e-4;
/// Relative step of the central differences of the gains at the origin (exact for a linear
/// law up to round-off).
const GRADIENT_STEP: f64 = 1e-6;

/// A design whose constants were chosen for an L2 level.
#[derive(Debug, Clone)]
pub struct ChosenConstants {
    /// The design file with every machine's chosen constants.
    pub file: DesignFile,
    pub designed: DesignedLoop,
    /// The L2 level asked for and the largest `τ` that meets it (each machine's is at most
    /// this).
    pub mu_l2: f64,
    pub tau: f64,
    /// Every machine's largest gain at the origin, in subsystem order.
    pub largest_gains: Vec<f64>,
    /// The largest gain of the starting constants at the same level (τ likewise set).
    pub largest_gain_start: f64,
    /// Designs evaluated by the search.
    pub evaluations: usize,
}

impl ChosenConstants {
    /// The largest gain of any machine.
    pub fn largest_gain(&self) -> f64 {
        self.largest_gains.iter().copied().fold(0.0, f64::max)
    }
}

/// One point of the trade-off between the L2 level and the largest gain.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TradeOff {
    pub mu_l2: f64,
    pub largest_gain: f64,
}

/// `max_k |∂u/∂x_k|` at the origin: the law's largest gain (a linear law's largest
/// coefficient; the steam valve's largest gradient entry).
pub fn largest_gain(c: &dyn Subsystem) -> f64 {
    let n = c.info().states.len();
    (0..n).map(|k| gain(c, k).abs()).fold(0.0, f64::max)
}

/// `∂u/∂x_k` at the origin, by a central difference (exact for a linear law).
pub fn gain(c: &dyn Subsystem, k: usize) -> f64 {
    let n = c.info().states.len();
    let at = |sign: f64| {
        let mut x = vec![0.0; n];
        x[k] = sign * GRADIENT_STEP;
        c.control(&x)
    };
    (at(1.0) - at(-1.0)) / (2.0 * GRADIENT_STEP)
}

/// Every machine's largest gain.
pub fn largest_gains(designed: &DesignedLoop) -> Vec<f64> {
    designed.controllers().into_iter().map(largest_gain).collect()
}

/// Which constant of a machine the search moves.
#[derive(Debug, Clone, Copy)]
enum Constant {
    Epsilon,
    Rho,
    C,
    Tau,
}

impl Constant {
    const ALL: [Constant; 4] = [Constant::Epsilon, Constant::Rho, Constant::C, Constant::Tau];

    /// The range of the constant; `τ` up to `tau_max`, the level's.
    fn range(self, tau_max: f64) -> (f64, f64) {
        match self {
            Constant::Epsilon => EPSILON_RANGE,
            Constant::Rho => RHO_RANGE,
            Constant::C => C_RANGE,
            Constant::Tau => (tau_max * TAU_FLOOR, tau_max),
        }
    }

    /// Multiplies the constant by `factor` (every chain level's `c` alike); `false` when that
    /// leaves its range.
    fn scale(self, d: &mut pgdsl::Design, factor: f64, tau_max: f64) -> bool {
        let (lo, hi) = self.range(tau_max);
        // τ may sit exactly on the level's τ; round-off of the product must not exclude it.
        let inside = |v: f64| lo * (1.0 - 1e-12) <= v && v <= hi * (1.0 + 1e-12);
        match self {
            Constant::Tau => {
                d.tau = (d.tau * factor).min(tau_max);
                inside(d.tau)
            }
            Constant::Epsilon => {
                d.epsilon *= factor;
                inside(d.epsilon)
            }
            Constant::Rho => {
                d.rho *= factor;
                inside(d.rho)
            }
            Constant::C => {
                d.c.iter_mut().for_each(|c| *c *= factor);
                d.c.iter().all(|&c| inside(c))
            }
        }
    }
}

/// `log Σ_i G_i^p`, computed without overflow; `+∞` when a design fails or a gain is not
/// finite.
fn surrogate(gains: &[f64]) -> f64 {
    if gains.iter().any(|g| !g.is_finite()) {
        return f64::INFINITY;
    }
    let logs: Vec<f64> = gains.iter().map(|g| SURROGATE_POWER * g.ln()).collect();
    let top = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !top.is_finite() {
        return f64::INFINITY;
    }
    top + logs.iter().map(|l| (l - top).exp()).sum::<f64>().ln()
}

/// The design of `file` with every machine's `τ` set to `tau`.
fn with_tau(file: &DesignFile, tau: f64) -> DesignFile {
    let mut f = file.clone();
    f.machines.iter_mut().for_each(|m| m.design.tau = tau);
    f
}

/// Chooses every machine's `ε, ρ, c, τ` to minimize the largest gain of the design of `file`
/// at an L2 level at most `mu_l2` (`Mu::l2`, eq. (59)), starting from the file's own constants
/// with `τ` the largest that meets the level; `Q` and `l` stay as the file has them.
pub fn choose_constants(file: &DesignFile, mu_l2: f64) -> Result<ChosenConstants, DesignFileError> {
    search(file, mu_l2, None)
}

/// The largest gain the search reaches at each L2 level of `levels`: the price of attenuation.
/// Each level's search also starts from the tighter level's result (which meets the looser
/// level too), so that the curve never rises as the level loosens.
pub fn trade_off(file: &DesignFile, levels: &[f64]) -> Result<Vec<TradeOff>, DesignFileError> {
    let mut order: Vec<usize> = (0..levels.len()).collect();
    order.sort_by(|&a, &b| levels[a].total_cmp(&levels[b]));
    let mut points = vec![None; levels.len()];
    let mut previous: Option<DesignFile> = None;
    for k in order {
        let chosen = search(file, levels[k], previous.as_ref())?;
        points[k] = Some(TradeOff {
            mu_l2: levels[k],
            largest_gain: chosen.largest_gain(),
        });
        previous = Some(chosen.file);
    }
    Ok(points.into_iter().flatten().collect())
}

/// The compass search at the level `mu_l2`, from `file`'s constants with τ at the level's, or
/// from `warm` (constants that meet the level) when that starts lower.
fn search(
    file: &DesignFile,
    mu_l2: f64,
    warm: Option<&DesignFile>,
) -> Result<ChosenConstants, DesignFileError> {
    if !(mu_l2.is_finite() && mu_l2 > 0.0) {
        return Err(DesignFileError::Invalid {
            file: file.source.clone(),
            key: "mu".into(),
            problem: format!("the L2 level must be positive and finite, got {mu_l2}"),
        });
    }
    // μ is linear in a shared τ: one design at τ = 1 gives the τ of the level.
    let unit = with_tau(file, 1.0).design()?;
    let tau = mu_l2 / unit.solution().mu.l2;
    let mut current = with_tau(file, tau);
    // The starting constants must give a design: its error says why they do not.
    let largest_gain_start = largest_gains(&current.design()?).into_iter().fold(0.0, f64::max);
    let mut evaluations = 1;
    let mut evaluate = |f: &DesignFile| -> f64 {
        evaluations += 1;
        f.design()
            .map_or(f64::INFINITY, |d| surrogate(&largest_gains(&d)))
    };
    let mut best = evaluate(&current);
    if let Some(warm) = warm {
        let value = evaluate(warm);
        if value < best {
            (best, current) = (value, warm.clone());
        }
    }
    let mut step = FIRST_STEP;
    while step >= LAST_STEP {
        let factor = 10f64.powf(step);
        let mut improved = true;
        while improved {
            improved = false;
            for k in 0..current.machines.len() {
                for constant in Constant::ALL {
                    for f in [factor, 1.0 / factor] {
                        let mut trial = current.clone();
                        if !constant.scale(&mut trial.machines[k].design, f, tau) {
                            continue;
                        }
                        let value = evaluate(&trial);
                        if value < best {
                            (best, current, improved) = (value, trial, true);
                        }
                    }
                }
            }
        }
        step /= 2.0;
    }
    let designed = current.design()?;
    Ok(ChosenConstants {
        largest_gains: largest_gains(&designed),
        file: current,
        designed,
        mu_l2,
        tau,
        largest_gain_start,
        evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design_file::PAPER_EXCITATION;

    #[test]
    fn the_surrogate_is_led_by_the_largest_gain_and_refuses_non_finite_ones() {
        let s = surrogate(&[1e3, 1.0]);
        assert!((s - 8.0 * 1e3f64.ln()).abs() < 1e-9, "{s}");
        assert!(surrogate(&[1e3, 2e3]) > surrogate(&[1e3, 1e3]));
        assert_eq!(surrogate(&[1.0, f64::INFINITY]), f64::INFINITY);
        assert_eq!(surrogate(&[1.0, f64::NAN]), f64::INFINITY);
    }

    /// The paper's two machines: the chosen constants meet the level asked for, and
    /// lower the largest gain below the paper's own constants at the same level.
    #[test]
    fn the_chosen_constants_meet_the_level_and_lower_the_largest_gain() {
        let file = PAPER_EXCITATION.load().unwrap();
        let paper = file.design().unwrap();
        let mu = paper.solution().mu.l2;
        let chosen = choose_constants(&file, mu).unwrap();
        let reached = chosen.designed.solution().mu.l2;
        assert!(reached <= mu * (1.0 + 1e-12), "{reached} vs {mu}");
        let before = largest_gains(&paper).into_iter().fold(0.0, f64::max);
        assert!(
            chosen.largest_gain() < before,
            "{} vs {before}",
            chosen.largest_gain()
        );
        // A looser level buys gains no higher.
        let curve = trade_off(&file, &[mu, 4.0 * mu]).unwrap();
        assert!(curve[1].largest_gain <= curve[0].largest_gain, "{curve:?}");
    }

    #[test]
    fn a_level_that_is_not_positive_is_refused() {
        let file = PAPER_EXCITATION.load().unwrap();
        for mu in [0.0, -1.0, f64::NAN] {
            let err = choose_constants(&file, mu).unwrap_err().to_string();
            assert!(err.contains("L2 level"), "{err}");
        }
    }

    /// A linear law's largest gain is its largest coefficient.
    #[test]
    fn the_largest_gain_of_a_linear_law_is_its_largest_coefficient() {
        let file = PAPER_EXCITATION.load().unwrap();
        let d = file.design().unwrap();
        let c = &d.excitation().unwrap().controllers[0];
        let by_units = (0..3)
            .map(|k| {
                let mut x = [0.0; 3];
                x[k] = 1.0;
                c.control(&x).abs()
            })
            .fold(0.0, f64::max);
        let g = largest_gain(c);
        assert!((g - by_units).abs() <= 1e-6 * by_units, "{g} vs {by_units}");
    }
}
