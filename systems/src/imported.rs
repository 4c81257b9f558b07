//! A standard network file as a plant: a MATPOWER `.m` or PSS/E `.raw` network with the machine
//! data of a PSS/E `.dyr` file, read and solved by the `grid` crate, turned into a [`Plant`]
//! and its prefault steady state (`docs/networks.md`).
//!
//! - **Buses** keep their numbers as names (`"16"`); a bus whose generator the caller marks
//!   *infinite* becomes an infinite bus at its power-flow voltage.
//! - **Loads** become constant admittances at the solved voltages, `Y = (P − jQ)/|V|²`, added
//!   to the bus shunts with the fixed shunts and the branches' end shunts (the ANDES / PSS/E
//!   convention for the electromechanical model).
//! - **Branches**: lines as π models, two-winding transformers with their tap and phase shift;
//!   named `"from-to"`, parallel circuits `"from-to#2"`, `"from-to#3"`, ….
//! - **Machines** (named `"bus_id"`, e.g. `"30_1"`) sit behind x'_d on their terminal bus
//!   (the step-up transformer is a branch of the network, `x_T = 0`): GENROU/GENSAL as the
//!   flux-decay model, GENCLS as a classical machine (`x_d = x'_d`, field held, so `E'_q` is
//!   constant; [`CLASSICAL_T_D0`]). This plant's field has no limit (its machines have no
//!   exciter: [`Imported::generators`] puts the `.dyr` models and controls on it); the turbine's constants are the governor's where the
//!   `.dyr` file has TGOV1 or IEEEG1, else nominal ones ([`NOMINAL_TURBINE`]) for a turbine
//!   that is held in every open-loop run.
//! - **The steady state** is the power flow's: each machine's `E'∠δ` from its terminal voltage
//!   and injection ([`Plant::initialize_from_power_flow`]).

use std::path::{Path, PathBuf};

use grid::machines::{Machine, MachineModel, Machines};
use grid::powerflow::{self, PowerFlow};
use thiserror::Error;

use crate::number::Num;
use crate::plant::components::Bases;
use crate::plant::components::machines::one_axis::OneAxis;
use crate::plant::components::registry::{
    Exciter, Governor, Machine as MachineSlot, MachineContext, Reading, Stabilizer,
};
use crate::plant::generator::{Generator, Standard};
use crate::plant::{
    BusId, FieldLimits, InitError, LineData, MachineData, Network, NetworkBuilder, NetworkError,
    OperatingPoint, Plant, PlantError, TerminalState, Transformer, ValveLimits,
};

/// Which machine model a plant of library generators gives every machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MachineModels {
    /// The `.dyr` machine record's own model (GENROU, GENSAL, GENCLS): the detailed plant.
    #[default]
    Detailed,
    /// The paper's one-axis model of every machine (the design model), with the `.dyr`
    /// controls.
    OneAxis,
}

impl MachineModels {
    /// `"detailed"` or `"one_axis"`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "detailed" => Some(Self::Detailed),
            "one_axis" => Some(Self::OneAxis),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Detailed => "detailed",
            Self::OneAxis => "one_axis",
        }
    }
}

/// `(T_m, T_e, R, K_m)` of a machine whose `.dyr` data have no governor: its turbine is held
/// (constant `P_m`) in open loop and by the excitation loop; these only make the data valid.
pub const NOMINAL_TURBINE: (f64, f64, f64, f64) = (0.3, 0.1, 0.05, 1.0);

/// `T'd0` given to a classical (GENCLS) machine: any positive value, its `E'_q` is held.
pub const CLASSICAL_T_D0: f64 = 1.0;

/// What to do with a network that falls apart into islands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Islands {
    /// Refuse it, naming every island ([`grid::GridError::Islands`]).
    #[default]
    Refuse,
    /// Study the main island alone ([`grid::islands::main_island`]), and say so in every
    /// output (a warning).
    Main,
}

impl Islands {
    /// `"refuse"` or `"main"`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "refuse" => Some(Self::Refuse),
            "main" => Some(Self::Main),
            _ => None,
        }
    }
}

/// How to read and solve a network file.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// Nominal frequency (Hz): ω0 = 2π f.
    pub frequency_hz: f64,
    /// Generators `(bus, id)` to treat as infinite buses.
    pub infinite: Vec<(usize, String)>,
    pub islands: Islands,
    pub power_flow: powerflow::Options,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            frequency_hz: 60.0,
            infinite: Vec::new(),
            islands: Islands::Refuse,
            power_flow: powerflow::Options::default(),
        }
    }
}

/// A network file made a plant.
#[derive(Debug, Clone)]
pub struct Imported {
    pub network_file: PathBuf,
    pub dynamics_file: PathBuf,
    /// The network as read.
    pub data: grid::Network,
    pub flow: PowerFlow,
    pub machines: Machines,
    /// The `.dyr` records as read.
    pub dyr: grid::dyr::DyrData,
    /// The plant of the paper's machines (the design model) with the held turbine.
    pub plant: Plant,
    /// Each plant machine's terminal bus state in the power flow (plant machine order).
    pub terminals: Vec<TerminalState>,
    /// What a user should know of how the files were read and solved, one line each: the
    /// network reader's and the power flow's warnings, an island left out, the unused `.dyr`
    /// records. Every command prints them.
    pub warnings: Vec<String>,
}

/// Why a network file cannot be made a plant.
#[derive(Debug, Error)]
pub enum ImportError {
    #[error(transparent)]
    Grid(#[from] grid::GridError),
    #[error("{}: {source}", file.display())]
    Network { file: PathBuf, source: NetworkError },
    #[error("{}: {source}", file.display())]
    Plant { file: PathBuf, source: PlantError },
    #[error("{}: the steady state from the power flow: {source}", file.display())]
    Init { file: PathBuf, source: InitError },
    #[error("{}: no machine with dynamics (every generator is an infinite bus?)", file.display())]
    NoMachines { file: PathBuf },
    #[error("nominal frequency must be positive and finite, got {} Hz", Num(*.0))]
    Frequency(f64),
}

impl Imported {
    /// Reads `network` (`.m` or `.raw`) and `dynamics` (`.dyr`), solves the power flow and builds
    /// the plant.
    pub fn load(network: &Path, dynamics: &Path, options: &ImportOptions) -> Result<Self, ImportError> {
        if !(options.frequency_hz.is_finite() && options.frequency_hz > 0.0) {
            return Err(ImportError::Frequency(options.frequency_hz));
        }
        let data = grid::read_network(network)?;
        let dyr = plant::components::registry::read_dyr(dynamics)?;
        let data = match options.islands {
            Islands::Refuse => data,
            Islands::Main => grid::islands::main_island(&data).0,
        };
        Self::from_data(network, data, dynamics, &dyr, options)
    }

    /// Builds the plant from network and dynamic data already read (`network` and `dynamics`
    /// name their files in errors), e.g. a network edited after reading it.
    pub fn from_data(
        network: &Path,
        data: grid::Network,
        dynamics: &Path,
        dyr: &grid::dyr::DyrData,
        options: &ImportOptions,
    ) -> Result<Self, ImportError> {
        if !(options.frequency_hz.is_finite() && options.frequency_hz > 0.0) {
            return Err(ImportError::Frequency(options.frequency_hz));
        }
        let infinite: Vec<(usize, &str)> = options.infinite.iter().map(|(b, i)| (*b, i.as_str())).collect();
        let machines = grid::machines::reduce(&data, dyr, &infinite)?;
        let flow = powerflow::solve(&data, &options.power_flow)?;
        let net_err = |source| ImportError::Network {
            file: network.to_path_buf(),
            source,
        };
        let plant_network = plant_network(&data, &flow, &machines).map_err(net_err)?;
        let dynamic: Vec<&Machine> = machines
            .machines
            .iter()
            .filter(|m| m.model != MachineModel::InfiniteBus)
            .collect();
        if dynamic.is_empty() {
            return Err(ImportError::NoMachines {
                file: network.to_path_buf(),
            });
        }
        let base = data.base_mva;
        let machine_data: Vec<MachineData> = dynamic
            .iter()
            .map(|m| machine_data(m, &plant_network, &data, base))
            .collect::<Result<_, _>>()
            .map_err(net_err)?;
        let omega0 = 2.0 * std::f64::consts::PI * options.frequency_hz;
        let plant = Plant::new(plant_network, machine_data, omega0).map_err(|source| ImportError::Plant {
            file: network.to_path_buf(),
            source,
        })?;
        let terminals = dynamic.iter().map(|m| terminal(m, &flow)).collect();
        let mut warnings = data.warnings.clone();
        warnings.extend(flow.warnings.iter().cloned());
        warnings.extend(
            machines
                .warning
                .iter()
                .map(|w| format!("{}: {w}", dynamics.display())),
        );
        Ok(Imported {
            network_file: network.to_path_buf(),
            dynamics_file: dynamics.to_path_buf(),
            data,
            flow,
            warnings,
            machines,
            dyr: dyr.clone(),
            plant,
            terminals,
        })
    }

    /// A warning naming the GENROU and GENSAL machines whose leakage reactance `Xl` is above
    /// `X''d` (`None` if there are none), for a scenario that runs those models. The model
    /// accepts such data, but its subtransient flux `ψ''_d = γ_d1 E'_q + (1 − γ_d1) ψ_kd` then
    /// weighs `E'_q` with a negative `γ_d1 = (X''d − Xl)/(X'd − Xl)`: a field law designed
    /// without the damper may be unstable on it (`docs/models.md` §7, "The derived law on a
    /// library machine").
    pub fn negative_damper_leakage(&self) -> Option<String> {
        let records: Vec<&grid::dyr::Record> = (self.dyr.of_role(grid::dyr::Role::Machine))
            .filter(|r| matches!(r.model.name, "GENROU" | "GENSAL"))
            .filter(|r| self.dynamic().any(|m| m.bus == r.bus && m.id == r.id))
            .collect();
        let named: Vec<String> = (records.iter())
            // γ_d1 < 0 needs X''d < Xl < X'd (above X'd it is positive again, above 1).
            .filter(|r| r.get("X''d") < r.get("Xl") && r.get("Xl") < r.get("X'd"))
            .map(|r| format!("{}:{}", r.bus, r.id))
            .collect();
        (!named.is_empty()).then(|| {
            format!(
                "{}: Xl above X''d on {} of {} GENROU/GENSAL machines ({}): accepted, but the \
                 subtransient flux then moves first against E'_q (a negative damper leakage, \
                 docs/models.md §2)",
                self.dynamics_file.display(),
                named.len(),
                records.len(),
                named.join(", ")
            )
        })
    }

    /// The `.dyr` machines of the plant's machines, in plant order (the infinite buses left
    /// out).
    pub fn dynamic(&self) -> impl Iterator<Item = &Machine> {
        self.machines
            .machines
            .iter()
            .filter(|m| m.model != MachineModel::InfiniteBus)
    }

    /// True when some machine has an exciter, stabilizer or governor record: the network
    /// has standard controls.
    pub fn has_controls(&self) -> bool {
        use grid::dyr::Role;
        self.dynamic().any(|m| {
            [Role::Exciter, Role::Stabilizer, Role::Governor]
                .into_iter()
                .any(|role| self.dyr.find(role, m.bus, &m.id).is_some())
        })
    }

    /// Every machine as a generator of the component library: its machine (`models`: the
    /// record's own model, or the one-axis design model of [`Imported::plant`]) with the
    /// exciter, stabilizer and governor its `.dyr` records give it, the data read as
    /// `reading` says. Put them on the plant with [`Plant::with_generators`].
    pub fn generators(&self, models: MachineModels, reading: Reading) -> Result<Vec<Generator>, ImportError> {
        use grid::dyr::Role;
        let file = &self.dyr.file;
        let base = self.data.base_mva;
        let no_model = |r: &grid::dyr::Record| {
            ImportError::Grid(grid::GridError::Parse {
                file: file.clone(),
                line: r.line,
                field: "MODEL".into(),
                message: format!(
                    "{}: the component library has no {} model of this name",
                    r.describe(),
                    r.model.role.name()
                ),
            })
        };
        let mut generators = Vec::new();
        for (m, data) in self.dynamic().zip(self.plant.machines()) {
            let g = self
                .data
                .generators
                .iter()
                .find(|g| g.bus == m.bus && g.id.trim() == m.id.trim());
            let (mbase, zsorce) = g.map_or((base, (0.0, 0.0)), |g| (g.mbase, (g.zsorce_r, g.zsorce_x)));
            let bases = Bases {
                system_mva: base,
                machine_mva: mbase,
            };
            let find = |role| self.dyr.find(role, m.bus, &m.id);
            let machine = match (models, find(Role::Machine)) {
                (MachineModels::Detailed, Some(r)) => {
                    let ctx = MachineContext { bases, zsorce };
                    MachineSlot::from_record(r, &ctx, file).ok_or_else(|| no_model(r))??
                }
                _ => MachineSlot::OneAxis(OneAxis::new(data.clone(), self.plant.omega0(), false)),
            };
            let exciter = match find(Role::Exciter) {
                Some(r) => Some(
                    Exciter::from_record(r, &bases, file)
                        .ok_or_else(|| no_model(r))??
                        .with_reading(reading),
                ),
                None => None,
            };
            let stabilizer = match find(Role::Stabilizer) {
                Some(r) => Some(
                    Stabilizer::from_record(r, &bases, file)
                        .ok_or_else(|| no_model(r))??
                        .with_reading(reading),
                ),
                None => None,
            };
            let governor = match find(Role::Governor) {
                Some(r) => Some(
                    Governor::from_record(r, &bases, file)
                        .ok_or_else(|| no_model(r))??
                        .with_reading(reading),
                ),
                None => None,
            };
            generators.push(Generator::Standard(Box::new(Standard::new(
                machine.with_reading(reading),
                exciter,
                stabilizer,
                governor,
            ))));
        }
        Ok(generators)
    }

    /// The prefault steady state: every machine at its power-flow operating point.
    pub fn initialize(&self) -> Result<OperatingPoint, ImportError> {
        self.plant
            .initialize_from_power_flow(&self.terminals)
            .map_err(|source| ImportError::Init {
                file: self.network_file.clone(),
                source,
            })
    }
}

/// The bus and generator result of machine `m` in the power flow.
fn terminal(m: &Machine, flow: &PowerFlow) -> TerminalState {
    let bus = flow.buses.iter().find(|b| b.id == m.bus);
    let generator = flow
        .generators
        .iter()
        .find(|g| g.bus == m.bus && g.id.trim() == m.id.trim());
    // Both exist: the power flow solved every bus and generator of the network it was given.
    let (vm, va) = bus.map_or((1.0, 0.0), |b| (b.vm, b.va_deg.to_radians()));
    let (p_g, q_g) = generator.map_or((0.0, 0.0), |g| (g.pg, g.qg));
    TerminalState { vm, va, p_g, q_g }
}

/// The bus name of bus number `id`.
fn bus_name(id: usize) -> String {
    id.to_string()
}

/// Buses (infinite where an infinite machine sits), shunts with the loads as admittances, and
/// every in-service branch.
fn plant_network(
    data: &grid::Network,
    flow: &PowerFlow,
    machines: &Machines,
) -> Result<Network, NetworkError> {
    let loads = powerflow::load_admittances(data, flow).unwrap_or_default();
    let mut shunt = vec![(0.0, 0.0); data.buses.len()];
    let mut add = |bus: usize, (g, b): (f64, f64)| {
        if let Some(k) = data.bus_index(bus) {
            shunt[k].0 += g;
            shunt[k].1 += b;
        }
    };
    data.shunts.iter().for_each(|s| add(s.bus, (s.g, s.b)));
    loads.iter().for_each(|l| add(l.bus, (l.g, l.b)));
    for l in &data.lines {
        add(l.from, l.shunt_from);
        add(l.to, l.shunt_to);
    }
    for t in &data.transformers {
        add(t.from, t.shunt_from);
        add(t.to, t.shunt_to);
    }
    let mut nb = NetworkBuilder::new();
    for (k, bus) in data.buses.iter().enumerate() {
        let infinite = machines
            .machines
            .iter()
            .any(|m| m.bus == bus.id && m.model == MachineModel::InfiniteBus);
        let id = match flow.buses.iter().find(|b| b.id == bus.id) {
            Some(b) if infinite => nb.add_infinite_bus(bus_name(bus.id), b.vm, b.va_deg.to_radians())?,
            _ => nb.add_bus(bus_name(bus.id))?,
        };
        nb.set_shunt(id, shunt[k].0, shunt[k].1)?;
    }
    let mut names: Vec<String> = Vec::new();
    let mut name = |from: usize, to: usize| {
        let base = format!("{from}-{to}");
        let count = names.iter().filter(|n| **n == base).count();
        names.push(base.clone());
        if count == 0 {
            base
        } else {
            format!("{base}#{}", count + 1)
        }
    };
    let bus = |id: usize| BusId(data.bus_index(id).unwrap_or(usize::MAX));
    for l in &data.lines {
        let line = LineData {
            name: name(l.from, l.to),
            from: bus(l.from),
            to: bus(l.to),
            r: l.r,
            x: l.x,
            b_charging: l.b,
        };
        nb.add_line(line)?;
    }
    for t in &data.transformers {
        let line = LineData {
            name: name(t.from, t.to),
            from: bus(t.from),
            to: bus(t.to),
            r: t.r,
            x: t.x,
            b_charging: t.b,
        };
        let ratio = Transformer {
            tap: t.tap,
            shift: t.shift_deg.to_radians(),
        };
        nb.add_transformer(line, ratio)?;
    }
    nb.build()
}

/// The plant's data of one imported machine (system base).
fn machine_data(
    m: &Machine,
    network: &Network,
    data: &grid::Network,
    base: f64,
) -> Result<MachineData, NetworkError> {
    let name = format!("{}_{}", m.bus, m.id.trim());
    let bus = network
        .bus_id(&bus_name(m.bus))
        .ok_or_else(|| NetworkError::UnknownBus {
            what: format!("bus {} of machine {name}", m.bus),
        })?;
    // A classical machine is the flux-decay machine with x_d = x'_d and its field held: (3)
    // then holds E'_q exactly, whatever T'd0 (docs/plant.md); 1 s makes the data valid.
    // x_d ≥ x'_d holds: the `.dyr` reader refuses a record with Xd < X'd.
    let (t_d0, x_d) = match m.model {
        MachineModel::OneAxis { td0p, xd, .. } => (td0p, xd),
        _ => (CLASSICAL_T_D0, m.xdp),
    };
    let (t_m, t_e, r, k_m, valve) = match &m.turbine {
        Some(t) => {
            let mbase = data
                .generators
                .iter()
                .find(|g| g.bus == m.bus && g.id.trim() == m.id.trim())
                .map_or(base, |g| if g.mbase > 0.0 { g.mbase } else { base });
            let valve = ValveLimits {
                x_e_min: t.valve_min * mbase / base,
                x_e_max: t.valve_max * mbase / base,
                ..ValveLimits::unlimited()
            };
            (t.t_m, t.t_e, t.r, t.k_m, valve)
        }
        None => {
            let (t_m, t_e, r, k_m) = NOMINAL_TURBINE;
            (t_m, t_e, r, k_m, ValveLimits::unlimited())
        }
    };
    Ok(MachineData {
        name,
        bus,
        x_d,
        x_d_prime: m.xdp,
        x_t: 0.0,
        r_a: m.ra,
        x_ad: None,
        t_d0,
        h: m.h,
        d: m.d,
        t_m,
        t_e,
        r,
        k_m,
        k_e: 1.0,
        k_c: 1.0,
        saturation: None,
        field_limits: FieldLimits::unlimited(),
        valve_limits: valve,
    })
}
