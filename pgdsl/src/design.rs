//! The design of one subsystem: its structure (from the macro), its design
//! constants (from the user), and the checked [`Plan`] that joins them.

use nalgebra::DMatrix;
use thiserror::Error;

use crate::riccati::RiccatiError;

/// Which K∞ weighting φ the synthesis assumed (docs/theory.md §2, last step).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WeightingKind {
    /// φ' constant: some bound term is linear, eq. (54).
    Linear,
    /// φ' = l + K ϖ(η(V0)): every bound term is sin-type, eq. (90).
    Sin,
}

/// Kind of one interconnection bound term.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TermKind {
    /// `coef[j] · |sin z_{j,l}|`
    Sin,
    /// `coef[j] · |z_{j,l}|`
    Linear,
}

/// One term of a declared bound: `coefficient[j] · |f(z_j[coordinate])|`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TermInfo {
    pub coefficient: &'static str,
    pub kind: TermKind,
    pub coordinate: usize,
}

/// A declared interconnection `Δ_s` with its bound `|Δ_s| ≤ Σ_j Σ_t …`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InterconnectionInfo {
    pub name: &'static str,
    /// 0 for the z-block, m for the chain state ξ_m.
    pub level: usize,
    /// `n_s`: how many Young splits of this bound the recursion made.
    pub splits: usize,
    pub terms: &'static [TermInfo],
}

/// The structure of a model, fixed at compile time by `backstepping!`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelInfo {
    pub name: &'static str,
    /// State names: the z-block, then the chain.
    pub states: &'static [&'static str],
    pub kappa: usize,
    pub r: usize,
    pub weighting: WeightingKind,
    /// `n^d`: Young splits of the disturbance.
    pub n_d: usize,
    pub interconnections: &'static [InterconnectionInfo],
}

/// Design constants of one subsystem (docs/theory.md §1): `Q = Qᵀ ≻ 0`, ε, ρ, τ,
/// l > 0 and `c_1 … c_r > 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    pub q: DMatrix<f64>,
    pub epsilon: f64,
    pub rho: f64,
    pub tau: f64,
    pub l: f64,
    pub c: Vec<f64>,
}

impl Design {
    /// `q·I` of size κ×κ, the paper's choice of `Q`.
    pub fn scaled_identity(kappa: usize, q: f64) -> DMatrix<f64> {
        DMatrix::identity(kappa, kappa) * q
    }
}

/// A bound term with its runtime coefficients, one per subsystem.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundTerm {
    pub info: TermInfo,
    pub values: Vec<f64>,
}

/// A declared interconnection with its runtime coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct InterconnectionBound {
    pub info: InterconnectionInfo,
    pub terms: Vec<BoundTerm>,
}

impl InterconnectionBound {
    /// `β(z) = Σ_t Σ_j coef_t[j] |f_t(z_j[l_t])|`, with `z[j]` the z-block of subsystem j.
    pub fn value(&self, z: &[&[f64]]) -> f64 {
        self.terms
            .iter()
            .map(|t| {
                t.values
                    .iter()
                    .zip(z)
                    .map(|(c, zj)| {
                        let v = zj[t.info.coordinate];
                        c * match t.info.kind {
                            TermKind::Sin => v.sin().abs(),
                            TermKind::Linear => v.abs(),
                        }
                    })
                    .sum::<f64>()
            })
            .sum()
    }
}

/// One subsystem ready for the domination step: structure, evaluated model
/// matrices and checked design constants.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub info: &'static ModelInfo,
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub chain_gains: Vec<f64>,
    pub output_row: Vec<f64>,
    pub design: Design,
    pub bounds: Vec<InterconnectionBound>,
}

impl Plan {
    /// `|C|²` of the output `y = C z`.
    pub fn output_gain_sq(&self) -> f64 {
        self.output_row.iter().map(|c| c * c).sum()
    }
}

/// Why a design could not be made. Subsystems are numbered from 1, as in the paper.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DesignError {
    #[error("{model}: design constant `{name}` must be finite and > 0, got {value}")]
    InvalidConstant {
        model: &'static str,
        name: &'static str,
        value: f64,
    },
    #[error("{model}: `c` has {got} entries, but the chain has r = {expected} states")]
    ChainConstants {
        model: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{model}: `Q` is {rows}×{cols}, but the z-block has κ = {kappa} states")]
    QShape {
        model: &'static str,
        rows: usize,
        cols: usize,
        kappa: usize,
    },
    #[error("{model}: `Q` must be symmetric positive definite: {reason}")]
    QNotPositiveDefinite { model: &'static str, reason: String },
    #[error("{model}: {what} = {value} is not finite: check the parameters")]
    NonFiniteModel {
        model: &'static str,
        what: String,
        value: f64,
    },
    #[error(
        "{model}: the gain b_{m} of `{state}` in the chain evaluates to {value}: it must be nonzero (ξ_m' = f_m + b_m ξ_(m+1) + …)"
    )]
    ZeroChainGain {
        model: &'static str,
        m: usize,
        state: &'static str,
        value: f64,
    },
    #[error("{model}: bound coefficient `{coefficient}[{index}]` = {value} must be finite and ≥ 0")]
    BadCoefficient {
        model: &'static str,
        coefficient: &'static str,
        index: usize,
        value: f64,
    },
    #[error(
        "subsystem {subsystem} ({model}): bound coefficient `{coefficient}` has {got} entries, but {expected} subsystems are interconnected"
    )]
    CoefficientLength {
        subsystem: usize,
        model: &'static str,
        coefficient: &'static str,
        expected: usize,
        got: usize,
    },
    #[error(
        "subsystem {subsystem} ({model}): the Riccati equation (39) has no admissible solution: {source}"
    )]
    Riccati {
        subsystem: usize,
        model: &'static str,
        #[source]
        source: RiccatiError,
    },
    #[error(
        "subsystem {target} ({target_model}) uses a sin-type weighting, but the bound of `{interconnection}` in subsystem {from} grows linearly in its state {coordinate} (`{coefficient}` = {value}): declare `weighting linear;`"
    )]
    LinearTermOnSinWeighting {
        target: usize,
        target_model: &'static str,
        from: usize,
        interconnection: &'static str,
        coefficient: &'static str,
        coordinate: usize,
        value: f64,
    },
    #[error(
        "subsystem {from}: the bound of `{interconnection}` refers to state {coordinate} of subsystem {target}, which has only κ = {kappa} z states"
    )]
    CoordinateOutOfRange {
        target: usize,
        from: usize,
        interconnection: &'static str,
        coordinate: usize,
        kappa: usize,
    },
    #[error("no subsystems to interconnect")]
    Empty,
    #[error("{model}: the solution has a {got:?} weighting, but the model was synthesized for {expected:?}")]
    WeightingMismatch {
        model: &'static str,
        expected: WeightingKind,
        got: WeightingKind,
    },
    #[error("{model}: the solution is for a z-block of {got} states, the model has κ = {expected}")]
    SolutionShape {
        model: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{model}: Σρ = {value} must be finite and > 0")]
    InvalidSumRho { model: &'static str, value: f64 },
    #[error("subsystem {subsystem} ({model}): the weighting constants are invalid: {reason}")]
    Weighting {
        subsystem: usize,
        model: &'static str,
        reason: String,
    },
    #[error("{model}: parameter `{param}` = {} must satisfy `{param} {op} {}`", number(*.value), number(*.bound))]
    ParamConstraint {
        model: &'static str,
        param: &'static str,
        value: f64,
        op: &'static str,
        bound: f64,
    },
    #[error(
        "subsystem {subsystem} ({model}): `{function}` is {value} at the equilibrium (all states 0): \
         the law is undefined there for these parameters"
    )]
    NotFiniteAtOrigin {
        subsystem: usize,
        model: &'static str,
        function: String,
        value: f64,
    },
}

/// A number for a message: plain where it reads well, `{:e}` where it is
/// extreme (`1e300`, `1e-12`), so that no message prints 300 digits.
pub fn number(x: f64) -> String {
    let a = x.abs();
    if x.is_finite() && a != 0.0 && !(1e-4..1e6).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}
