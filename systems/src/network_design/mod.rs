//! The decentralized design of a whole network (`pgdsl design --network`): every machine that
//! can carry the loop becomes a subsystem, its interconnection bounds (21)/(25) come from the
//! network ([`bounds`]), and the result is one design file that `pgdsl simulate` runs
//! (`docs/networks.md`, "Designing a network's controllers").
//!
//! - **Which machines.** The excitation loop needs a field: every one-axis machine
//!   (GENROU/GENSAL) is designed, a classical one (GENCLS, `E'_q` held) is not. The steam-valve
//!   loop needs a turbine model: every machine with a governor record (TGOV1/IEEEG1). A
//!   machine left out runs open loop, and the design names it with the reason.
//! - **Design constants** (`Q, ε, ρ, τ, l, c`) are shared by every subsystem; by default the
//!   paper's of the loop (Section 5.1 or 5.2, `data/design/`).

pub mod bounds;
pub mod constants;
pub mod valve_stage;

use std::collections::BTreeMap;
use std::path::PathBuf;

use grid::machines::MachineModel;
use pgdsl::Design;
use serde::Serialize;
use thiserror::Error;

use crate::design_file::{
    ControlLoop, DesignFile, DesignFileError, DesignMethod, DesignedLoop, Machine, Table1, loop_name,
};
use crate::imported::{ImportError, Imported};
use bounds::{BoundAssumptions, BoundError, Coupling, Exchange, SubsystemBounds};

/// What to design.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkDesignOptions {
    pub control_loop: ControlLoop,
    pub assumptions: BoundAssumptions,
    /// Shared design constants; `None`: the paper's of the loop.
    pub constants: Option<Design>,
    /// Machines to design, by name (`"30_1"`); `None`: every machine that can carry the loop.
    pub machines: Option<Vec<String>>,
    pub method: Method,
    /// The valve stage's time constant `T_f` (s) of a `steam_valve_accel` design
    /// (`docs/theory.md` §9), required there and refused by the other loops. No default:
    /// the law's loop is unstable with a valve slower than its own decay rate (on NPCC the
    /// machines' own 0.5 s servos are too slow, 0.035 s is not), so the choice is the user's;
    /// `design_network` refuses a lag with which a machine's own loop is unstable
    /// ([`valve_stage`]).
    pub valve_lag: Option<f64>,
}

/// How the design constants are set (`docs/theory.md` §7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Method {
    /// The paper's: the shared constants as given, the same for every machine.
    Paper,
    /// Every machine's `ε, ρ, c` chosen to minimize the largest gain at the L2 level `mu_l2`
    /// ([`constants::choose_constants`]); `None`: the level of the starting constants.
    Practical { mu_l2: Option<f64> },
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::Practical { .. } => "practical",
        }
    }

    /// What the design does with the own-speed term: the practical method cancels it in the
    /// excitation loop and, with the electrical power's deviation, in the valve loop in
    /// accelerating-power coordinates (the paper's steam-valve loop has none).
    pub fn own_speed(self, control_loop: ControlLoop) -> bounds::OwnSpeed {
        match (self, control_loop) {
            (Method::Practical { .. }, ControlLoop::Excitation | ControlLoop::SteamValveAccel) => {
                bounds::OwnSpeed::Cancelled
            }
            _ => bounds::OwnSpeed::Bounded,
        }
    }

    /// The topologies the bounds cover unless told otherwise: the paper's method every
    /// network a screening passes through (fault-on ones included), the practical method
    /// the post-fault ones (`docs/theory.md` §7).
    pub fn default_topologies(self) -> bounds::Topologies {
        match self {
            Method::Paper => bounds::Topologies::LineOutagesAndBusFaults,
            Method::Practical { .. } => bounds::Topologies::ConnectedLineOutages,
        }
    }
}

impl NetworkDesignOptions {
    pub fn new(control_loop: ControlLoop) -> Self {
        Self {
            control_loop,
            assumptions: BoundAssumptions::default(),
            constants: None,
            machines: None,
            method: Method::Paper,
            valve_lag: None,
        }
    }
}

/// A machine of the network that is not designed, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Excluded {
    pub machine: String,
    pub reason: &'static str,
}

/// One designed machine: its bounds and where they come from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignedMachine {
    pub name: String,
    /// Index of the machine in the plant.
    pub plant_index: usize,
    /// `E'_q0` at the operating point (the computed exchange bounds scale it).
    pub e_q_prime0: f64,
    pub bounds: SubsystemBounds,
}

/// The decentralized design of a network.
#[derive(Debug, Clone)]
pub struct NetworkDesign {
    pub assumptions: BoundAssumptions,
    pub machines: Vec<DesignedMachine>,
    pub excluded: Vec<Excluded>,
    /// The reduced network's couplings between the designed machines (computed exchange).
    pub coupling: Option<Coupling>,
    /// The design file the design is (what `to_toml` writes and `simulate` reads).
    pub file: DesignFile,
    pub designed: DesignedLoop,
    /// The import's warnings ([`Imported::warnings`]), written into the file's header.
    pub warnings: Vec<String>,
    pub method: Method,
    /// The practical method's search: the level, τ and the number of designs it evaluated.
    pub chosen: Option<ChosenSummary>,
    /// `steam_valve_accel`: each machine's largest stable valve lag (s) of its own loop
    /// ([`valve_stage::ValveStage::largest_stable_lag`]); empty for the other loops.
    pub valve_lags: Vec<Option<f64>>,
    /// Excitation loop: the designed machines whose GENROU/GENSAL data put a right-half-plane
    /// zero in the field's path of the detailed machine ([`DamperZero`]).
    pub damper_zeros: Vec<DamperZero>,
}

/// A designed machine whose `.dyr` record has `X''d < Xl < X'd`: GENROU's subtransient flux
/// `ψ''_d = γ_d1 E'_q + (1 − γ_d1) ψ_kd` with `γ_d1 = (X''d − Xl)/(X'd − Xl) < 0` gives the path
/// from the field to the air-gap flux a zero at `s = 1/(|γ_d1| T''d0)` in the right half-plane
/// (at open circuit, the damper's reaction on the field neglected). A law that inverts the
/// field's dynamics at a rate near or beyond it may be unstable on the detailed machine: on
/// IEEE 39 the practical law is, on every machine whose zero is below 53 s⁻¹ (`docs/models.md`
/// §7, "The derived law on a library machine"). The one-axis model the law is designed on has
/// no damper and no such zero.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DamperZero {
    pub name: String,
    /// `1/(|γ_d1| T''d0)` (1/s).
    pub zero: f64,
    /// The law's chain rate `|∂v_f/∂ΔP_e| / T'd0` at the operating point (1/s).
    pub chain_rate: f64,
}

/// What the practical method's search did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChosenSummary {
    pub mu_l2: f64,
    pub tau: f64,
    pub evaluations: usize,
    /// The largest gain before (the starting constants at the same level) and after.
    pub largest_gain_before: f64,
    pub largest_gain: f64,
}

/// Why a network cannot be designed.
#[derive(Debug, Error)]
pub enum NetworkDesignError {
    #[error(transparent)]
    Import(#[from] ImportError),
    #[error("{}: {source}", network.display())]
    Bounds { network: PathBuf, source: BoundError },
    #[error(transparent)]
    Design(#[from] DesignFileError),
    #[error(
        "{}: machine `{name}`: E'_q,max = {} p.u. lies below its operating point's E'_q0 = {} p.u.: the bound (18) would be false at t = 0 (use a factor ≥ 1, e.g. --e-q-max 1.2x, or a value ≥ the largest E'_q0)",
        network.display(), crate::number::Num(*e_q_max), crate::number::Num(*e_q0)
    )]
    BelowOperatingPoint {
        network: PathBuf,
        name: String,
        e_q0: f64,
        e_q_max: f64,
    },
    #[error("{}: machine `{name}` is not in the network (its machines: {known})", network.display())]
    UnknownMachine {
        network: PathBuf,
        name: String,
        known: String,
    },
    #[error("{}: machine `{name}` cannot carry the {control_loop} loop: {reason}", network.display())]
    NotControllable {
        network: PathBuf,
        name: String,
        control_loop: &'static str,
        reason: &'static str,
    },
    #[error("{}: no machine can carry the {control_loop} loop ({excluded})", network.display())]
    NothingToDesign {
        network: PathBuf,
        control_loop: &'static str,
        excluded: String,
    },
    #[error(
        "the valve lag T_f = {} s: only the steam_valve_accel loop has a valve stage (this design is {control_loop})",
        crate::number::Num(*value)
    )]
    ValveLagUnused { value: f64, control_loop: &'static str },
    #[error("the valve lag T_f = {} s: need a finite time constant > 0", crate::number::Num(*value))]
    ValveLag { value: f64 },
    #[error(
        "the steam_valve_accel loop needs the valve stage's lag T_f (--valve-lag, s): the law's loop is unstable with a valve slower than its own decay rate (docs/theory.md §9; 0.035 s on NPCC at mu = 0.253)"
    )]
    ValveLagMissing,
    #[error(
        "machine `{name}`: with the valve lag T_f = {} s its law's own loop (the design model with the lagging valve, docs/theory.md §9) is unstable; {}",
        crate::number::Num(*t_f),
        match largest { Some(t) => format!("it is stable for T_f below {} s", crate::number::Num(*t)), None => "no lag makes it stable".to_string() }
    )]
    ValveLagUnstable {
        name: String,
        t_f: f64,
        largest: Option<f64>,
    },
}

/// Why machine `model`/`has_turbine` cannot carry `control_loop`, if it cannot.
fn unfit(control_loop: ControlLoop, model: &MachineModel, has_turbine: bool) -> Option<&'static str> {
    match control_loop {
        ControlLoop::Excitation => matches!(model, MachineModel::Classical)
            .then_some("a classical machine (GENCLS) has no field dynamics: E'_q is held"),
        ControlLoop::SteamValve | ControlLoop::SteamValveAccel => {
            (!has_turbine).then_some("no governor record (TGOV1 or IEEEG1): no turbine model")
        }
    }
}

/// The whole decentralized design of `imported`'s machines for `options.control_loop`.
pub fn design_network(
    imported: &Imported,
    options: &NetworkDesignOptions,
) -> Result<NetworkDesign, NetworkDesignError> {
    let network = imported.network_file.clone();
    let control_loop = options.control_loop;
    if control_loop == ControlLoop::SteamValveAccel && options.valve_lag.is_none() {
        return Err(NetworkDesignError::ValveLagMissing);
    }
    if let Some(value) = options.valve_lag {
        if control_loop != ControlLoop::SteamValveAccel {
            return Err(NetworkDesignError::ValveLagUnused {
                value,
                control_loop: loop_name(control_loop),
            });
        }
        if !(value.is_finite() && value > 0.0) {
            return Err(NetworkDesignError::ValveLag { value });
        }
    }
    let plant = &imported.plant;
    let op = imported.initialize()?;
    // The plant's machines in order, with the reduced machine data they came from.
    let dynamic = imported
        .machines
        .machines
        .iter()
        .filter(|m| m.model != MachineModel::InfiniteBus);
    let candidates: Vec<(usize, &str, Option<&'static str>)> = plant
        .machines()
        .iter()
        .zip(dynamic)
        .enumerate()
        .map(|(k, (data, m))| {
            (
                k,
                data.name.as_str(),
                unfit(control_loop, &m.model, m.turbine.is_some()),
            )
        })
        .collect();
    let chosen: Vec<usize> = match &options.machines {
        None => candidates.iter().filter(|c| c.2.is_none()).map(|c| c.0).collect(),
        Some(names) => names
            .iter()
            .map(|name| {
                let Some(&(k, _, unfit)) = candidates.iter().find(|c| c.1 == name) else {
                    return Err(NetworkDesignError::UnknownMachine {
                        network: network.clone(),
                        name: name.clone(),
                        known: candidates.iter().map(|c| c.1).collect::<Vec<_>>().join(", "),
                    });
                };
                match unfit {
                    Some(reason) => Err(NetworkDesignError::NotControllable {
                        network: network.clone(),
                        name: name.clone(),
                        control_loop: loop_name(control_loop),
                        reason,
                    }),
                    None => Ok(k),
                }
            })
            .collect::<Result<_, _>>()?,
    };
    let excluded: Vec<Excluded> = candidates
        .iter()
        .filter(|c| !chosen.contains(&c.0))
        .map(|&(_, name, reason)| Excluded {
            machine: name.to_string(),
            reason: reason.unwrap_or("not selected"),
        })
        .collect();
    if chosen.is_empty() {
        return Err(NetworkDesignError::NothingToDesign {
            network,
            control_loop: loop_name(control_loop),
            excluded: excluded
                .iter()
                .map(|e| format!("{}: {}", e.machine, e.reason))
                .collect::<Vec<_>>()
                .join("; "),
        });
    }
    let bound_error = |source| NetworkDesignError::Bounds {
        network: network.clone(),
        source,
    };
    let a = &options.assumptions;
    let coupling = match &a.exchange {
        Exchange::Network { topologies, .. } => {
            Some(Coupling::of(plant, &chosen, *topologies).map_err(bound_error)?)
        }
        Exchange::Stated { .. } => None,
    };
    let e_q0: Vec<f64> = chosen.iter().map(|&k| op.machines[k].e_q_prime0).collect();
    let pq =
        bounds::exchange_bounds(&a.exchange, a.own_speed, coupling.as_ref(), &e_q0).map_err(|e| match e {
            BoundError::BelowOperatingPoint {
                subsystem,
                e_q0,
                e_q_max,
            } => NetworkDesignError::BelowOperatingPoint {
                network: network.clone(),
                name: plant.machines()[chosen[subsystem]].name.clone(),
                e_q0,
                e_q_max,
            },
            other => bound_error(other),
        })?;
    let t_d0: Vec<f64> = chosen.iter().map(|&k| plant.machines()[k].t_d0).collect();
    let coupled = |i: usize, j: usize| coupling.as_ref().is_none_or(|c| c.coupled(i, j));
    let constants = bounds::bound_constants(a, &pq, &t_d0, coupled).map_err(bound_error)?;
    let design = match &options.constants {
        Some(d) => d.clone(),
        None => paper_constants(control_loop)?,
    };
    // A practical excitation or accelerating-power valve design cancels each machine's
    // own-speed term with the intact network's B_ii (the adapter reads it from the file).
    let own_susceptance = |subsystem: usize| match a.own_speed {
        bounds::OwnSpeed::Cancelled => coupling.as_ref().map(|c| c.b_own[subsystem]),
        bounds::OwnSpeed::Bounded => None,
    };
    let rows = chosen
        .iter()
        .zip(&constants)
        .enumerate()
        .map(|(subsystem, (&k, b))| {
            let data = &plant.machines()[k];
            let named: Vec<(&str, Vec<f64>)> = match control_loop {
                ControlLoop::Excitation => vec![("gamma1", b.gamma1.clone()), ("gamma2", b.gamma2.clone())],
                ControlLoop::SteamValve => vec![("g_sin", b.g_sin.clone())],
                ControlLoop::SteamValveAccel => {
                    let (h_sin, h_lin) = b.accelerating_power(subsystem, data.t_m, a.own_speed);
                    vec![("h_sin", h_sin), ("h_lin", h_lin)]
                }
            };
            let bounds: BTreeMap<String, Vec<f64>> =
                named.into_iter().map(|(n, v)| (n.to_string(), v)).collect();
            Machine {
                name: data.name.clone(),
                table1: Table1::from(data),
                bounds,
                design: design.clone(),
                printed: Default::default(),
                own_susceptance: own_susceptance(subsystem),
                valve_lag: options.valve_lag,
            }
        })
        .collect();
    let title = format!(
        "Decentralized {} control of {} ({} of {} machines)",
        loop_name(control_loop).replace('_', "-"),
        network
            .file_name()
            .map_or_else(String::new, |f| f.to_string_lossy().into_owned()),
        chosen.len(),
        plant.n_machines()
    );
    let draft = DesignFile {
        source: network.clone(),
        title: Some(title),
        control_loop,
        method: match options.method {
            Method::Paper => DesignMethod::Paper,
            Method::Practical { .. } => DesignMethod::Practical,
        },
        omega0: plant.omega0(),
        machines: rows,
        printed_mu_times_2pi: None,
    };
    // What `simulate` will read: the written text, parsed and validated like any design file.
    let mut file = DesignFile::parse(&draft.to_toml(&[]), &network)?;
    let mut designed = file.design()?;
    let mut search = None;
    if let Method::Practical { mu_l2 } = options.method {
        let mu_l2 = mu_l2.unwrap_or(designed.solution().mu.l2);
        let result = constants::choose_constants(&file, mu_l2)?;
        search = Some(ChosenSummary {
            mu_l2,
            tau: result.tau,
            evaluations: result.evaluations,
            largest_gain_before: result.largest_gain_start,
            largest_gain: result.largest_gain(),
        });
        file = DesignFile::parse(&result.file.to_toml(&[]), &network)?;
        designed = file.design()?;
    }
    // The valve stage's lag must keep each machine's own loop stable.
    let valve_lags: Vec<Option<f64>> = match (designed.steam_valve_accel(), options.valve_lag) {
        (Some(d), Some(t_f)) => {
            let largest: Vec<Option<f64>> = (d.controllers.iter())
                .map(|c| valve_stage::ValveStage::of(c).largest_stable_lag())
                .collect();
            if let Some((k, l)) = largest
                .iter()
                .enumerate()
                .find(|(_, l)| l.is_none_or(|l| t_f > l))
            {
                return Err(NetworkDesignError::ValveLagUnstable {
                    name: file.machines[k].name.clone(),
                    t_f,
                    largest: *l,
                });
            }
            largest
        }
        _ => Vec::new(),
    };
    let damper_zeros = match control_loop {
        ControlLoop::Excitation => damper_zeros(imported, &chosen, &file, &designed),
        _ => Vec::new(),
    };
    let machines = chosen
        .iter()
        .zip(constants)
        .map(|(&k, bounds)| DesignedMachine {
            name: plant.machines()[k].name.clone(),
            plant_index: k,
            e_q_prime0: op.machines[k].e_q_prime0,
            bounds,
        })
        .collect();
    Ok(NetworkDesign {
        assumptions: a.clone(),
        machines,
        excluded,
        coupling,
        file,
        designed,
        warnings: imported.warnings.clone(),
        method: options.method,
        chosen: search,
        valve_lags,
        damper_zeros,
    })
}

/// The [`DamperZero`]s of the designed machines `chosen` (plant indices, in the file's order).
fn damper_zeros(
    imported: &Imported,
    chosen: &[usize],
    file: &DesignFile,
    designed: &DesignedLoop,
) -> Vec<DamperZero> {
    let dynamic: Vec<&grid::machines::Machine> = imported.dynamic().collect();
    let controllers = designed.controllers();
    (chosen.iter().zip(&file.machines).zip(controllers))
        .filter_map(|((&k, m), c)| {
            let source = dynamic.get(k)?;
            let r = imported
                .dyr
                .find(grid::dyr::Role::Machine, source.bus, &source.id)?;
            if !matches!(r.model.name, "GENROU" | "GENSAL") {
                return None;
            }
            let (x_pp, x_l, x_p) = (r.get("X''d"), r.get("Xl"), r.get("X'd"));
            let gamma = (x_pp - x_l) / (x_p - x_l);
            (gamma < 0.0).then(|| DamperZero {
                name: m.name.clone(),
                zero: 1.0 / (gamma.abs() * r.get("T''do")),
                chain_rate: (constants::gain(c, c.info().states.len() - 1)
                    / imported.plant.machines()[k].t_d0)
                    .abs(),
            })
        })
        .collect()
}

/// The paper's shared design constants of `control_loop` (Section 5.1 or 5.2; the valve loop
/// in accelerating-power coordinates starts from the valve's, 5.2).
pub fn paper_constants(control_loop: ControlLoop) -> Result<Design, DesignFileError> {
    let paper_loop = match control_loop {
        ControlLoop::SteamValveAccel => ControlLoop::SteamValve,
        other => other,
    };
    let file = crate::controllers::paper_design_file(paper_loop)?;
    let mut design = file.machines[0].design.clone();
    design.c.truncate(crate::design_file::loop_info(control_loop).r);
    Ok(design)
}

impl NetworkDesign {
    /// The comment lines a written design file starts with: what it is, how it was made and
    /// every assumption of its bounds.
    pub fn header(&self, command: &str) -> Vec<String> {
        let a = &self.assumptions;
        let mut lines = vec![
            self.file.title.clone().unwrap_or_default(),
            format!("Written by `{command}`; regenerate it rather than edit it."),
            "Interconnection bounds (21)/(25) of docs/networks.md from these assumptions:".into(),
        ];
        match &a.exchange {
            Exchange::Network { e_q_max, topologies } => {
                let e = match e_q_max {
                    bounds::EqMax::OperatingPointTimes(f) => format!("{f} x E'_q0 (operating point)"),
                    bounds::EqMax::Absolute(v) => format!("{v} p.u. for every machine"),
                };
                let c = self.coupling.as_ref();
                lines.push(format!(
                    "  (18) per pair: P_ij = Q_ij = E'_qi,max E'_qj,max max |Y_ij| over {} topologies ({}), E'_q,max = {e}",
                    c.map_or(0, |c| c.topologies),
                    topologies.name()
                ));
                if let Some(c) = c.filter(|c| !c.skipped.is_empty()) {
                    lines.push(format!(
                        "  {} topologies left out (islands: an outage that cuts part of the network off, or a network that cannot be reduced)",
                        c.skipped.len()
                    ));
                }
            }
            Exchange::Stated { .. } => lines.push("  (18) |P_e|max, |Q_e|max stated per machine".into()),
        }
        let control_loop = self.file.control_loop;
        let cancelled = a.own_speed == bounds::OwnSpeed::Cancelled;
        match (control_loop, cancelled) {
            (ControlLoop::Excitation, true) => lines.push("  own-speed term -E'_qi^2 B_ii w_i: cancelled by the adapter with the intact network's B_ii (own_susceptance); Q_ii = E'_qi,max^2 max |Y_ii - Y_ii,intact| bounds what is left".into()),
            (ControlLoop::SteamValveAccel, true) => lines.push("  h_i = -(P_ei - P_mi0)/T_mi - P_ei' (docs/theory.md §9), E'_q held: its local parts (P_ei - P_mi0)/T_mi and (Q_ei + E'_qi^2 B_ii) w_i cancelled by the adapter with the intact network's B_ii (own_susceptance); h_lin_ii = E'_qi,max^2 max |Y_ii - Y_ii,intact|, h_lin_ij = P_ij bound what is left".into()),
            (ControlLoop::SteamValveAccel, false) => lines.push("  h_i = -(P_ei - P_mi0)/T_mi - P_ei' (docs/theory.md §9), E'_q held: h_sin_ij = g_ij / T_mi, h_lin_ij = g_ij".into()),
            _ => {}
        }
        if control_loop == ControlLoop::Excitation {
            lines.push(format!(
                "  (19) field ceiling {} x E_q, |T'd0|min = (1 - {}) T'd0",
                a.field_ceiling, a.t_d0_uncertainty
            ));
        }
        if !(control_loop == ControlLoop::SteamValveAccel && cancelled) {
            lines.push("  (20) |sin d_ij| <= |sin d_i| + |sin d_j|".into());
        }
        if control_loop == ControlLoop::SteamValveAccel {
            lines.push("Valve stage (docs/theory.md §9): P_c = P_c0 + dX_e + K_e w/(R w0) + (T_e/T_f)(x_e* - dX_e), T_f = valve_lag of each machine".into());
            let largest = self.valve_lags.iter().flatten().copied();
            let (lo, hi) = largest.fold((f64::INFINITY, 0.0_f64), |(lo, hi), t| (lo.min(t), hi.max(t)));
            if lo.is_finite() {
                lines.push(format!(
                    "  the machines' own loops stay stable for T_f below {lo:.4} s on every machine (below {hi:.4} s on the most tolerant)"
                ));
            }
        }
        match &self.chosen {
            None => lines.push("Method: paper (the shared design constants as given)".into()),
            Some(c) => lines.push(format!(
                "Method: practical (docs/theory.md §7): every machine's epsilon, rho, c, tau chosen for the smallest largest gain at an L2 level mu <= {:e} (tau <= {:e}): largest gain {:.4e}, against {:.4e} with the starting constants ({} designs evaluated)",
                c.mu_l2, c.tau, c.largest_gain, c.largest_gain_before, c.evaluations
            )),
        }
        for m in &self.machines {
            lines.push(format!(
                "  {}: |P_e|max = {:.6} (largest P_ij, j != i), |Q_e|max = {:.6} (largest Q_ij)",
                m.name, m.bounds.p_max, m.bounds.q_max
            ));
        }
        if !self.damper_zeros.is_empty() {
            lines.push("GENROU data (docs/models.md §7): X''d < Xl puts a right-half-plane zero in the field's path of the detailed machine, which the one-axis design model does not have; a law whose chain is faster may be unstable there (`pgdsl modes` on a scenario with machines = \"detailed\" says):".into());
            for z in &self.damper_zeros {
                lines.push(format!(
                    "  {}: zero at {:.1} 1/s, the law's chain at {:.1} 1/s",
                    z.name, z.zero, z.chain_rate
                ));
            }
        }
        for e in &self.excluded {
            lines.push(format!("Not designed (open loop): {}: {}", e.machine, e.reason));
        }
        for w in &self.warnings {
            lines.push(format!("Import warning: {w}"));
        }
        lines
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_classical_machine_has_no_excitation_loop_and_a_machine_without_governor_no_valve_loop() {
        let classical = MachineModel::Classical;
        let one_axis = MachineModel::OneAxis {
            td0p: 5.0,
            xd: 1.0,
            xq: 0.9,
        };
        assert!(unfit(ControlLoop::Excitation, &classical, true).is_some());
        assert!(unfit(ControlLoop::Excitation, &one_axis, false).is_none());
        assert!(unfit(ControlLoop::SteamValve, &one_axis, false).is_some());
        assert!(unfit(ControlLoop::SteamValve, &classical, true).is_none());
    }
}
