//! The interconnection bounds (16)–(25) of a network's machines (`docs/networks.md`, "The
//! interconnection bounds").
//!
//! Machine i's interconnection in the excitation loop is (16),
//! `γ_i = E'_qi Σ_{j≠i} Ė'_qj B_ij sin δ_ij − E'_qi Σ_j E'_qj B_ij cos δ_ij ω_j`, and in the
//! steam-valve loop (23) `g_i = P_ei − P_mi0`. Both are bounded through three assumptions,
//! each an explicit parameter here ([`BoundAssumptions`]):
//!
//! - (18) the power a pair exchanges, `|E'_qi E'_qj Y_ij| ≤ P_ij` (`j ≠ i`, the first sum of
//!   (16)) and `≤ Q_ij` (every j, i included, the second): either stated per machine as the
//!   paper does, `P_ij = |P_ei|max`, `Q_ij = |Q_ei|max` for every j, or computed per pair from
//!   the reduced network as `P_ij = Q_ij = E'_qi,max E'_qj,max max_topologies |Y_ij|`
//!   ([`Coupling`]), which is (18) for each pair instead of one constant for all of them;
//!   `|Y_ij|` rather than `|B_ij|` so that a lossy network's conductances are covered too.
//!   `|P_ei|max`, `|Q_ei|max` are then the largest `P_ij`, `Q_ij` of the row, printed;
//! - (19) the field rises at most to `ceiling × E_q`, so `|Ė'_qj| ≤ (ceiling − 1) |E_qj| /
//!   |T'd0j|min`, with `|T'd0j|min = (1 − u) T'd0j` for a relative uncertainty u;
//! - (20) `|sin δ_ij| ≤ |sin δ_i| + |sin δ_j|`.
//!
//! Then (21) and (25):
//!
//! ```text
//! γ_i1j = (ceiling − 1) p_ij P_ij / |T'd0j|min   (j ≠ i),    γ_i1i = Σ_{j≠i} γ_i1j
//! γ_i2j = p_ij Q_ij                              (every j, p_ii = 1)
//! g_ij  = p_ij P_ij                              (j ≠ i),    g_ii  = Σ_{j≠i} g_ij
//! ```
//!
//! with `p_ij ∈ {0, 1}`: machines i and j are coupled (`Y_ij ≠ 0`) in some topology. With the
//! paper's assumptions (`|P_e|max = |Q_e|max` = 1.4 and 1.5 stated, ceiling 5, u = 10 %) these
//! are the printed constants (93) and (101).
//!
//! The own-speed term `γ_i2i = Q_ii ≥ E'_qi² |Y_ii|` is what (17) leaves of `dP_ei/dt`: (17)
//! cancels `−Q_ei ω_i`, and `Q_ei` includes the machine's own `−E'_qi² B_ii`. On a large
//! network's system base `|Y_ii| ≈ 1/x'_d` is tens of p.u., so this one term sets the weighting
//! φ_i' (54) and the gains.
//!
//! Only the designed machines (the subsystems) appear: an infinite bus has `ω = 0`, `Ė' = 0`
//! and adds nothing; an uncontrolled machine's speed still enters the true γ_i but no bound
//! term covers it, and the certificate along a trajectory reports where that matters.

use nalgebra::DMatrix;
use serde::Serialize;
use thiserror::Error;

use crate::number::Num;
use crate::plant::{Fault, LineId, NetworkError, Plant, Topology};

/// What the computed `|P_ei|max`, `|Q_ei|max` are taken over (besides the intact network).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Topologies {
    /// The intact network only.
    Intact,
    /// The intact network and every single circuit out of service (N−1).
    LineOutages,
    /// N−1 without the outages that island part of the network (a step-up transformer, a
    /// radial line): the post-fault networks a screening studies. An outage that cuts a
    /// machine off changes its `Y_ii` by all of it, so no cancellation could cover it.
    ConnectedLineOutages,
    /// N−1 and a bolted three-phase fault at every bus with every circuit in service: the
    /// fault-on networks of a screening study.
    LineOutagesAndBusFaults,
}

impl Topologies {
    pub const ALL: [Topologies; 4] = [
        Topologies::Intact,
        Topologies::LineOutages,
        Topologies::ConnectedLineOutages,
        Topologies::LineOutagesAndBusFaults,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Topologies::Intact => "intact",
            Topologies::LineOutages => "n-1",
            Topologies::ConnectedLineOutages => "n-1-connected",
            Topologies::LineOutagesAndBusFaults => "n-1+faults",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// The largest `E'_q` a machine reaches, for the computed exchange bounds (18).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "value")]
pub enum EqMax {
    /// `factor × E'_q0`, the operating point's EMF with a margin.
    OperatingPointTimes(f64),
    /// The same value (p.u.) for every machine.
    Absolute(f64),
}

/// The exchange bounds (18) of every subsystem.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Exchange {
    /// Computed from the network over [`Topologies`] with `E'_q` at [`EqMax`].
    Network { e_q_max: EqMax, topologies: Topologies },
    /// Stated per subsystem (the paper's way: 1.4 and 1.5).
    Stated { p_max: Vec<f64>, q_max: Vec<f64> },
}

/// What becomes of the own-speed term `−E'_qi² B_ii ω_i` that (17) leaves in γ_i.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OwnSpeed {
    /// The paper's: it stays in γ_i and `Q_ii ≥ E'_qi,max² |Y_ii|` bounds it.
    #[default]
    Bounded,
    /// The practical method's: the adapter cancels it with the intact network's `B_ii`, and
    /// `Q_ii = E'_qi,max² max_topologies |Y_ii − Y_ii,intact|` bounds what is left.
    Cancelled,
}

/// Everything the bounds (18)–(25) assume, printed with every design made from them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundAssumptions {
    pub exchange: Exchange,
    /// The own-speed term: bounded (the paper) or cancelled (computed exchange only).
    pub own_speed: OwnSpeed,
    /// (19): the field voltage rises at most to `field_ceiling × E_q` (the paper: 5).
    pub field_ceiling: f64,
    /// (19): `|T'd0|min = (1 − t_d0_uncertainty) T'd0` (the paper's constants: 0.1).
    pub t_d0_uncertainty: f64,
}

impl Default for BoundAssumptions {
    /// The paper's (19) with `E'_q` up to 1.2 × its operating value, over N−1 and every bus
    /// fault.
    fn default() -> Self {
        Self {
            exchange: Exchange::Network {
                e_q_max: EqMax::OperatingPointTimes(1.2),
                topologies: Topologies::LineOutagesAndBusFaults,
            },
            field_ceiling: 5.0,
            t_d0_uncertainty: 0.1,
            own_speed: OwnSpeed::Bounded,
        }
    }
}

/// Why the bounds cannot be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BoundError {
    #[error("{what} must be {need}, got {}", Num(*value))]
    Assumption {
        what: &'static str,
        need: &'static str,
        value: f64,
    },
    #[error(
        "the stated |P_e|max and |Q_e|max have {p} and {q} entries, the design {subsystems} subsystem(s)"
    )]
    StatedCount { p: usize, q: usize, subsystems: usize },
    #[error(
        "E'_q,max = {} p.u. of subsystem {subsystem} lies below its operating point's E'_q0 = {} p.u.: the bound (18) would be false at t = 0 (use a factor ≥ 1, e.g. --e-q-max 1.2x, or a value ≥ the largest E'_q0)",
        Num(*e_q_max), Num(*e_q0)
    )]
    BelowOperatingPoint {
        subsystem: usize,
        e_q0: f64,
        e_q_max: f64,
    },
    #[error(
        "the own-speed term can only be cancelled with the network's B_ii (computed exchange bounds), not with stated |P_e|max, |Q_e|max"
    )]
    CancelledStated,
    #[error("the intact network cannot be reduced onto the machines: {0}")]
    Intact(NetworkError),
    #[error("subsystem {subsystem}: plant machine #{machine} does not exist (the plant has {machines})")]
    Machine {
        subsystem: usize,
        machine: usize,
        machines: usize,
    },
}

/// The largest `|Y_ij|` of the reduced network between the subsystems, over the topologies of
/// a study: the connectivity p_ij of (21) and the network's part of (18).
#[derive(Debug, Clone, PartialEq)]
pub struct Coupling {
    /// Plant machine index of each subsystem.
    pub machines: Vec<usize>,
    /// `max_topologies |Y_red,ij|` between subsystems i and j (the diagonal: `|Y_ii|`).
    pub y_max: DMatrix<f64>,
    /// `B_ii` of the intact network: the design topology's driving-point susceptance, whose
    /// own-speed term the practical method cancels.
    pub b_own: Vec<f64>,
    /// `max_topologies |Y_ii − Y_ii,intact|`: what is left of the own-speed term once it is
    /// cancelled with the intact `B_ii` (with the conductance's change, so that a lossy
    /// network is covered too).
    pub own_change_max: Vec<f64>,
    /// Topologies reduced.
    pub topologies: usize,
    /// Topologies that could not be reduced (an island without a source), described.
    pub skipped: Vec<String>,
}

/// Below this fraction of the largest coupling, two machines count as uncoupled (`p_ij = 0`):
/// a Kron-reduced network is dense wherever a path exists, so only round-off is cut.
const UNCOUPLED: f64 = 1e-12;

impl Coupling {
    /// `|Y_red|` between the subsystems `machines` (plant indices) over `topologies`.
    pub fn of(plant: &Plant, machines: &[usize], topologies: Topologies) -> Result<Self, BoundError> {
        let n = plant.n_machines();
        if let Some((subsystem, &machine)) = machines.iter().enumerate().find(|(_, m)| **m >= n) {
            return Err(BoundError::Machine {
                subsystem,
                machine,
                machines: n,
            });
        }
        let network = plant.network();
        let mut cases: Vec<(String, Topology, Vec<Fault>)> =
            vec![("intact".into(), Topology::intact(), vec![])];
        let mut islanding = Vec::new();
        if topologies != Topologies::Intact {
            for (k, line) in network.lines().iter().enumerate() {
                if topologies == Topologies::ConnectedLineOutages
                    && let Some(cut) = crate::plant::islanding(network, plant.machines(), LineId(k))
                {
                    islanding.push(format!(
                        "line {} out: islands bus(es) {}",
                        line.name,
                        cut.cut_off.join(", ")
                    ));
                    continue;
                }
                let mut t = Topology::intact();
                t.open(LineId(k));
                cases.push((format!("line {} out", line.name), t, vec![]));
            }
        }
        if topologies == Topologies::LineOutagesAndBusFaults {
            for (k, bus) in network.buses().iter().enumerate() {
                if matches!(bus.kind, crate::plant::BusKind::Transfer) {
                    let mut t = Topology::intact();
                    t.fault_on(crate::plant::FaultId(0));
                    let fault = Fault::at_bus(crate::plant::BusId(k));
                    cases.push((format!("fault at bus {}", bus.name), t, vec![fault]));
                }
            }
        }
        let m = machines.len();
        let mut y_max = DMatrix::zeros(m, m);
        let mut own_intact = vec![(0.0, 0.0); m];
        let mut own_change_max = vec![0.0f64; m];
        let mut skipped = islanding;
        let mut reduced = 0;
        for (k, (what, topology, faults)) in cases.iter().enumerate() {
            // Each topology once: past the plant's cache of reductions, which it would only churn.
            let net =
                match crate::plant::network::reduce(plant.network(), plant.attachments(), topology, faults) {
                    Ok(net) => net,
                    Err(e) if k == 0 => return Err(BoundError::Intact(e)),
                    Err(e) => {
                        skipped.push(format!("{what}: {e}"));
                        continue;
                    }
                };
            reduced += 1;
            for (a, &i) in machines.iter().enumerate() {
                let own = (net.g[(i, i)], net.b[(i, i)]);
                if k == 0 {
                    own_intact[a] = own;
                }
                let change = (own.0 - own_intact[a].0).hypot(own.1 - own_intact[a].1);
                own_change_max[a] = own_change_max[a].max(change);
                for (b, &j) in machines.iter().enumerate() {
                    let y = net.g[(i, j)].hypot(net.b[(i, j)]);
                    if y > y_max[(a, b)] {
                        y_max[(a, b)] = y;
                    }
                }
            }
        }
        Ok(Coupling {
            machines: machines.to_vec(),
            y_max,
            b_own: own_intact.iter().map(|o| o.1).collect(),
            own_change_max,
            topologies: reduced,
            skipped,
        })
    }

    /// `p_ij` of (21): subsystems i and j are coupled in some topology (`p_ii = 1`).
    pub fn coupled(&self, i: usize, j: usize) -> bool {
        i == j || self.y_max[(i, j)] > UNCOUPLED * self.y_max.amax()
    }
}

/// The bound constants of one subsystem, with the exchange bounds (18) they come from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SubsystemBounds {
    /// `|P_ei|max` of (18).
    pub p_max: f64,
    /// `|Q_ei|max` of (18).
    pub q_max: f64,
    /// (21): `γ_i1j`, one per subsystem j (excitation).
    pub gamma1: Vec<f64>,
    /// (21): `γ_i2j` (excitation).
    pub gamma2: Vec<f64>,
    /// (25): `g_ij` (steam valve).
    pub g_sin: Vec<f64>,
}

impl SubsystemBounds {
    /// The bound of the valve loop in accelerating-power coordinates (`docs/theory.md` §9),
    /// `(h_sin, h_lin)`, for subsystem `i` with turbine time constant `t_m`. Its
    /// interconnection is `h_i = −(P_ei − P_mi0)/T_mi − P_ei'`, and with E'_q held
    ///
    /// ```text
    /// P_ei' = −(Q_ei + E'_qi² B_ii) ω_i + Σ_{j≠i} E'_qi E'_qj (G_ij sin δ_ij − B_ij cos δ_ij) ω_j
    /// ```
    ///
    /// - `OwnSpeed::Bounded`: the first part is (25) over `T_mi`, and `|∂P_ei/∂δ_ij| ≤ P_ij`
    ///   (18) puts the coefficients of (25) on the speeds: `h_sin_j = g_ij / T_mi`,
    ///   `h_lin_j = g_ij` (`g_ii = Σ_{j≠i} g_ij`).
    /// - `OwnSpeed::Cancelled`: the adapter cancels both local parts, `(P_ei − P_mi0)/T_mi`
    ///   and `(Q_ei + E'_qi² B_ii,intact) ω_i`, measured at the machine. What is left is
    ///   `E'_qi² (B_ii − B_ii,intact) ω_i` and the other machines' speeds: `h_sin = 0`,
    ///   `h_lin_i = Q_ii` (the change of the driving point over the topologies, as in the
    ///   excitation loop), `h_lin_j = g_ij` (j ≠ i).
    pub fn accelerating_power(&self, i: usize, t_m: f64, own_speed: OwnSpeed) -> (Vec<f64>, Vec<f64>) {
        match own_speed {
            OwnSpeed::Bounded => (self.g_sin.iter().map(|g| g / t_m).collect(), self.g_sin.clone()),
            OwnSpeed::Cancelled => {
                let mut h_lin = self.g_sin.clone();
                h_lin[i] = self.gamma2[i];
                (vec![0.0; h_lin.len()], h_lin)
            }
        }
    }
}

/// The exchange bounds (18) of every pair: `(P_ij, Q_ij)`, row i for subsystem i. Stated: the
/// row's `|P_ei|max`, `|Q_ei|max` for every j; computed: `E'_qi,max E'_qj,max |Y_ij|` from
/// `coupling` with `E'_q` at its maximum (`e_q0[i]`: subsystem i's operating-point `E'_q0`).
pub fn exchange_bounds(
    exchange: &Exchange,
    own_speed: OwnSpeed,
    coupling: Option<&Coupling>,
    e_q0: &[f64],
) -> Result<PairBounds, BoundError> {
    let n = e_q0.len();
    match exchange {
        Exchange::Stated { p_max, q_max } => {
            if own_speed == OwnSpeed::Cancelled {
                return Err(BoundError::CancelledStated);
            }
            if p_max.len() != n || q_max.len() != n {
                return Err(BoundError::StatedCount {
                    p: p_max.len(),
                    q: q_max.len(),
                    subsystems: n,
                });
            }
            for &v in p_max.iter().chain(q_max) {
                positive("a stated |P_e|max or |Q_e|max", v)?;
            }
            Ok(PairBounds {
                p: DMatrix::from_fn(n, n, |i, _| p_max[i]),
                q: DMatrix::from_fn(n, n, |i, _| q_max[i]),
            })
        }
        Exchange::Network { e_q_max, .. } => {
            let e_max: Vec<f64> = match *e_q_max {
                EqMax::OperatingPointTimes(f) => {
                    positive("the E'_q margin factor", f)?;
                    e_q0.iter().map(|e| f * e.abs()).collect()
                }
                EqMax::Absolute(e) => vec![positive("E'_q,max", e)?; n],
            };
            // The bound must hold from the start: E'_q,max ≥ |E'_q0| for every subsystem.
            if let Some((k, (&e_q_max, &e0))) = e_max
                .iter()
                .zip(e_q0)
                .enumerate()
                .find(|(_, (m, e))| **m < e.abs())
            {
                return Err(BoundError::BelowOperatingPoint {
                    subsystem: k,
                    e_q0: e0,
                    e_q_max,
                });
            }
            let pair = |i: usize, j: usize| coupling.map_or(0.0, |c| e_max[i] * e_max[j] * c.y_max[(i, j)]);
            let p = DMatrix::from_fn(n, n, pair);
            let mut q = p.clone();
            if own_speed == OwnSpeed::Cancelled {
                for i in 0..n {
                    q[(i, i)] = coupling.map_or(0.0, |c| e_max[i] * e_max[i] * c.own_change_max[i]);
                }
            }
            Ok(PairBounds { p, q })
        }
    }
}

/// The exchange bounds (18) pair by pair.
#[derive(Debug, Clone, PartialEq)]
pub struct PairBounds {
    /// `P_ij` bounds `|E'_qi E'_qj Y_ij|` in the first sum of (16) (`j ≠ i`; the diagonal is
    /// not used).
    pub p: DMatrix<f64>,
    /// `Q_ij` bounds `|E'_qi E'_qj Y_ij cos δ_ij|` in the second sum (every j).
    pub q: DMatrix<f64>,
}

impl PairBounds {
    /// `(|P_ei|max, |Q_ei|max)`: the largest bound of row i.
    pub fn row_max(&self, i: usize) -> (f64, f64) {
        let n = self.p.ncols();
        let p = (0..n)
            .filter(|&j| j != i)
            .map(|j| self.p[(i, j)])
            .fold(0.0, f64::max);
        let q = (0..n).map(|j| self.q[(i, j)]).fold(0.0, f64::max);
        (p, q)
    }
}

/// (21) and (25) for every subsystem from the pair bounds (18), the subsystems' `T'd0` and
/// the connectivity `coupled(i, j)`.
pub fn bound_constants(
    assumptions: &BoundAssumptions,
    pairs: &PairBounds,
    t_d0: &[f64],
    coupled: impl Fn(usize, usize) -> bool,
) -> Result<Vec<SubsystemBounds>, BoundError> {
    let ceiling = assumptions.field_ceiling;
    if !(ceiling.is_finite() && ceiling > 1.0) {
        return Err(BoundError::Assumption {
            what: "the field ceiling (× E_q)",
            need: "finite and > 1",
            value: ceiling,
        });
    }
    let u = assumptions.t_d0_uncertainty;
    if !(u.is_finite() && (0.0..1.0).contains(&u)) {
        return Err(BoundError::Assumption {
            what: "the T'd0 uncertainty",
            need: "in [0, 1)",
            value: u,
        });
    }
    let n = t_d0.len();
    Ok((0..n)
        .map(|i| {
            let (p_max, q_max) = pairs.row_max(i);
            let p = |j: usize| if coupled(i, j) { 1.0 } else { 0.0 };
            // (19) with (18): |E'_qi Ė'_qj B_ij| ≤ (ceiling − 1) P_ij / |T'd0j|min.
            let mut gamma1: Vec<f64> = (0..n)
                .map(|j| (ceiling - 1.0) * p(j) * pairs.p[(i, j)] / ((1.0 - u) * t_d0[j]))
                .collect();
            let mut g_sin: Vec<f64> = (0..n).map(|j| p(j) * pairs.p[(i, j)]).collect();
            // (20) puts every pair's |sin δ_i| part on machine i's own angle.
            gamma1[i] = (0..n).filter(|&j| j != i).map(|j| gamma1[j]).sum();
            g_sin[i] = (0..n).filter(|&j| j != i).map(|j| g_sin[j]).sum();
            SubsystemBounds {
                p_max,
                q_max,
                gamma1,
                gamma2: (0..n).map(|j| p(j) * pairs.q[(i, j)]).collect(),
                g_sin,
            }
        })
        .collect())
}

fn positive(what: &'static str, v: f64) -> Result<f64, BoundError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(BoundError::Assumption {
            what,
            need: "positive and finite",
            value: v,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's assumptions give (93) and (101) to the printed digits.
    #[test]
    fn the_paper_assumptions_give_93_and_101() {
        let a = BoundAssumptions {
            exchange: Exchange::Stated {
                p_max: vec![1.4, 1.5],
                q_max: vec![1.4, 1.5],
            },
            field_ceiling: 5.0,
            t_d0_uncertainty: 0.1,
            own_speed: OwnSpeed::Bounded,
        };
        let pq = exchange_bounds(&a.exchange, OwnSpeed::Bounded, None, &[1.0, 1.0]).unwrap();
        let b = bound_constants(&a, &pq, &[6.9, 7.96], |_, _| true).unwrap();
        assert_eq!((b[0].p_max, b[1].q_max), (1.4, 1.5));
        let round = |v: f64, d: i32| (v * 10f64.powi(d)).round() / 10f64.powi(d);
        assert_eq!(
            b[0].gamma1.iter().map(|&v| round(v, 4)).collect::<Vec<_>>(),
            [0.7817, 0.7817]
        );
        assert_eq!(
            b[1].gamma1.iter().map(|&v| round(v, 4)).collect::<Vec<_>>(),
            [0.9662, 0.9662]
        );
        assert_eq!(b[0].gamma2, [1.4, 1.4]);
        assert_eq!(b[1].gamma2, [1.5, 1.5]);
        assert_eq!(b[0].g_sin, [1.4, 1.4]);
        assert_eq!(b[1].g_sin, [1.5, 1.5]);
    }

    /// (21) with three machines: γ_i1i sums the other machines' terms, an uncoupled pair adds
    /// nothing.
    #[test]
    fn the_own_angle_term_sums_the_coupled_machines() {
        let a = BoundAssumptions {
            exchange: Exchange::Stated {
                p_max: vec![1.0, 2.0, 3.0],
                q_max: vec![1.0, 2.0, 3.0],
            },
            field_ceiling: 3.0,
            t_d0_uncertainty: 0.0,
            own_speed: OwnSpeed::Bounded,
        };
        let pq = exchange_bounds(&a.exchange, OwnSpeed::Bounded, None, &[1.0; 3]).unwrap();
        let coupled = |i: usize, j: usize| !matches!((i, j), (0, 2) | (2, 0));
        // Stated: every pair of row i has the row's bounds.
        let b = bound_constants(&a, &pq, &[1.0, 2.0, 4.0], coupled).unwrap();
        assert_eq!(b[0].gamma1, [2.0 * 1.0 / 2.0, 1.0, 0.0]);
        assert_eq!(b[0].gamma2, [1.0, 1.0, 0.0]);
        assert_eq!(b[1].gamma1, [4.0, 4.0 + 1.0, 1.0]);
        assert_eq!(b[1].g_sin, [2.0, 4.0, 2.0]);
    }

    /// Computed per pair: `E'_qi,max E'_qj,max |Y_ij|`, the row maxima printed.
    #[test]
    fn computed_bounds_are_per_pair() {
        let coupling = Coupling {
            machines: vec![0, 1],
            y_max: DMatrix::from_row_slice(2, 2, &[10.0, 2.0, 2.0, 8.0]),
            b_own: vec![-10.0, -8.0],
            own_change_max: vec![0.5, 0.25],
            topologies: 1,
            skipped: vec![],
        };
        let exchange = Exchange::Network {
            e_q_max: EqMax::OperatingPointTimes(2.0),
            topologies: Topologies::Intact,
        };
        let pairs = exchange_bounds(&exchange, OwnSpeed::Bounded, Some(&coupling), &[0.5, 1.0]).unwrap();
        assert_eq!(pairs.q, DMatrix::from_row_slice(2, 2, &[10.0, 4.0, 4.0, 32.0]));
        assert_eq!(pairs.row_max(0), (4.0, 10.0));
        let a = BoundAssumptions {
            exchange,
            field_ceiling: 5.0,
            t_d0_uncertainty: 0.0,
            own_speed: OwnSpeed::Bounded,
        };
        let b = bound_constants(&a, &pairs, &[2.0, 4.0], |_, _| true).unwrap();
        assert_eq!(b[0].gamma1, [4.0 * 4.0 / 4.0, 4.0 * 4.0 / 4.0]);
        assert_eq!(b[1].gamma1, [4.0 * 4.0 / 2.0, 4.0 * 4.0 / 2.0]);
        assert_eq!(b[1].gamma2, [4.0, 32.0]);
        assert_eq!(b[0].g_sin, [4.0, 4.0]);
        // Cancelled: the own-speed bound is E'_qi,max² times the change of Y_ii alone; the
        // couplings stay.
        let cancelled =
            exchange_bounds(&a.exchange, OwnSpeed::Cancelled, Some(&coupling), &[0.5, 1.0]).unwrap();
        assert_eq!(cancelled.q, DMatrix::from_row_slice(2, 2, &[0.5, 4.0, 4.0, 1.0]));
        assert_eq!(cancelled.p, pairs.p);
        let stated = Exchange::Stated {
            p_max: vec![1.0; 2],
            q_max: vec![1.0; 2],
        };
        assert_eq!(
            exchange_bounds(&stated, OwnSpeed::Cancelled, None, &[1.0; 2]),
            Err(BoundError::CancelledStated)
        );
    }

    #[test]
    fn bad_assumptions_are_refused() {
        let a = BoundAssumptions {
            field_ceiling: 1.0,
            ..Default::default()
        };
        let one = PairBounds {
            p: DMatrix::from_element(1, 1, 1.0),
            q: DMatrix::from_element(1, 1, 1.0),
        };
        let err = bound_constants(&a, &one, &[1.0], |_, _| true).unwrap_err();
        assert!(err.to_string().contains("field ceiling"), "{err}");
        let stated = Exchange::Stated {
            p_max: vec![1.0],
            q_max: vec![1.0, 2.0],
        };
        assert!(matches!(
            exchange_bounds(&stated, OwnSpeed::Bounded, None, &[1.0]),
            Err(BoundError::StatedCount { .. })
        ));
        let nan = Exchange::Network {
            e_q_max: EqMax::Absolute(f64::NAN),
            topologies: Topologies::Intact,
        };
        assert!(exchange_bounds(&nan, OwnSpeed::Bounded, None, &[1.0]).is_err());
    }
}
