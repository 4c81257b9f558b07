//! A validated case: the network, machines, operating set-points, disturbance and fault
//! sequence of one of the paper's studies, and how to turn it into a plant and scenario
//! for either reading of the faulted line.

use std::path::PathBuf;

use super::error::CaseError;
use super::settings::ControllerSettings;
pub use crate::design_file::ControlLoop;
use crate::number::Num;
use crate::plant::generator::Generator;
use crate::plant::{
    Disturbance, EventAction, Fault, InitError, LineData, LineId, MachineData, MetricsOptions, Network,
    OperatingPoint, Plant, Scenario, Setpoint, SimOptions, TerminalState,
};

/// The two readings of "one of the transmission lines between gen 1 and gen 2"
/// (`docs/theory.md` §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LineReading {
    /// The faulted line is one circuit of reactance `x`; the breakers remove it entirely.
    Single,
    /// The faulted line is two parallel circuits of `2x` each (same equivalent `x`); only
    /// the faulted circuit opens.
    Double,
}

impl LineReading {
    pub fn name(self) -> &'static str {
        match self {
            LineReading::Single => "single",
            LineReading::Double => "double",
        }
    }
}

/// Where the fault sits.
#[derive(Debug, Clone, PartialEq)]
pub enum FaultPlace {
    /// At `lambda` along the named line from its `from` bus; the breakers open the
    /// (faulted circuit of the) line.
    Line { line: String, lambda: f64 },
    /// At a bus (no breaker sequence clears it: `t_open` clears the fault itself).
    Bus { bus: String },
}

/// What ends the fault at `t_open`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Clearing {
    /// The breakers open the faulted line (circuit); the de-energised fault extinguishes. It
    /// may be reclosed at `t_reclose`. The default for a line fault.
    OpenLine,
    /// The fault extinguishes with every line in service (a bus fault, or a self-clearing
    /// line fault).
    RemoveFault,
}

/// The temporary fault sequence of Section 2.3.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultSequence {
    pub place: FaultPlace,
    pub t_on: f64,
    /// The clearing instant: `t_open − t_on` is the fault duration.
    pub t_open: f64,
    pub t_reclose: Option<f64>,
    pub clear_by: Clearing,
    /// The fault impedance `(r, x)` (p.u.): `(0, 0)`, a bolted fault, unless the file says
    /// otherwise (a reference simulator's `xf = 1e-4`, say).
    pub impedance: (f64, f64),
}

/// What a switching event does to its line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LineAction {
    /// The line opens (both ends), with no fault: ANDES's and PSS/E's line toggle.
    Trip,
    /// A tripped line closes again.
    Reclose,
}

/// A switching without a fault (`[[events]]`).
#[derive(Debug, Clone, PartialEq)]
pub struct LineEvent {
    pub t: f64,
    /// The line's name (on the "double" reading of a faulted line, both its circuits).
    pub line: String,
    pub action: LineAction,
}

/// Where an imported scenario's network came from (`[network]`), for reports.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedNetwork {
    pub file: PathBuf,
    pub dynamics: PathBuf,
    pub buses: usize,
    /// Newton iterations of its power flow and the largest mismatch left (p.u.).
    pub iterations: usize,
    pub max_mismatch: f64,
    /// What the import warned of ([`crate::imported::Imported::warnings`]), one line each.
    pub warnings: Vec<String>,
    /// `"detailed"`, `"one_axis"` or `"paper"`: the machine models of its runs.
    pub machines: &'static str,
}

/// A validated case file.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub name: String,
    pub title: String,
    pub source: PathBuf,
    /// The text the case was read from (a screening's fingerprint is of this text, not of
    /// the file read again; a case built in memory has no file).
    pub text: std::sync::Arc<str>,
    pub control_loop: ControlLoop,
    pub omega0: f64,
    pub horizon: f64,
    pub saturation: bool,
    /// The network with the faulted line as one circuit (the "single" reading).
    pub network: Network,
    pub machines: Vec<MachineData>,
    pub setpoints: Vec<Setpoint>,
    /// The paper's printed `δ0` per machine (degrees), for comparison only.
    pub printed_delta0_deg: Vec<Option<f64>>,
    pub disturbance: Disturbance,
    pub fault: Option<FaultSequence>,
    /// Line trips and reclosings without a fault, in time order.
    pub events: Vec<LineEvent>,
    /// Readings the file asks to study (default: single).
    pub readings: Vec<LineReading>,
    /// `[controller]`: the controllers a run compares and how their laws are evaluated.
    pub controller: ControllerSettings,
    /// `[solver]`: tolerances and the loss-of-synchronism threshold.
    pub options: SimOptions,
    /// `[solver]`: the settling band and window of the verdicts.
    pub metrics: MetricsOptions,
    /// The machines' terminal states of the power flow the steady state comes from
    /// (`[network]`); `None`: the steady state is solved from the set-points.
    pub power_flow: Option<Vec<TerminalState>>,
    /// The network files of a `[network]` scenario.
    pub imported: Option<ImportedNetwork>,
    /// The machines as generators of the component library (`[network] machines` =
    /// `"detailed"` or `"one_axis"`), one per machine; `None`: the paper's machines.
    pub generators: Option<Vec<Generator>>,
}

/// A plant and scenario ready to initialize and simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    pub plant: Plant,
    pub scenario: Scenario,
    pub setpoints: Vec<Setpoint>,
    pub reading: LineReading,
    /// The circuit the breakers open, if the fault is on a line.
    pub faulted_circuit: Option<LineId>,
    /// The switchings of `[[events]]` on this study's circuits (in `scenario` too): a search
    /// that rebuilds the fault sequence keeps them.
    pub line_events: Vec<(f64, EventAction)>,
}

impl Case {
    /// Plant and scenario for one reading of the faulted line.
    pub fn study(&self, reading: LineReading) -> Result<Study, CaseError> {
        let invalid = |key: &str, problem: String| CaseError::Invalid {
            file: self.source.clone(),
            key: key.into(),
            problem,
        };
        let faulted_line = match &self.fault {
            Some(FaultSequence {
                place: FaultPlace::Line { line, .. },
                ..
            }) => self.network.line_id(line),
            _ => None,
        };
        // The double reading: two circuits of 2z in parallel (same equivalent impedance, same
        // total charging); the fault sits on circuit a.
        let (network, origin) = self
            .network
            .with_lines(|id, line| {
                if faulted_line != Some(id) || reading == LineReading::Single {
                    return vec![line.clone()];
                }
                ["a", "b"]
                    .map(|suffix| LineData {
                        name: format!("{}/{suffix}", line.name),
                        r: 2.0 * line.r,
                        x: 2.0 * line.x,
                        b_charging: 0.5 * line.b_charging,
                        ..line.clone()
                    })
                    .into()
            })
            .map_err(|e| invalid("lines", e.to_string()))?;
        let faulted_circuit = faulted_line.and_then(|f| origin.iter().position(|&o| o == f).map(LineId));
        let plant = Plant::new(network, self.machines.clone(), self.omega0)
            .map_err(|e| invalid("machines", e.to_string()))?
            .with_saturation(self.saturation);
        let plant = match &self.generators {
            Some(g) => plant
                .with_generators(g.clone())
                .map_err(|e| invalid("network.machines", e.to_string()))?,
            None => plant,
        };
        let mut scenario = Scenario::new(self.horizon).with_disturbance(self.disturbance.clone());
        if let Some(f) = &self.fault {
            match (&f.place, f.clear_by, faulted_circuit) {
                (FaultPlace::Line { lambda, .. }, Clearing::OpenLine, Some(circuit)) => {
                    let id = scenario.temporary_line_fault(circuit, *lambda, f.t_on, f.t_open, f.t_reclose);
                    let (r, x) = f.impedance;
                    scenario.faults[id.0] = scenario.faults[id.0].with_impedance(r, x);
                }
                (FaultPlace::Line { lambda, .. }, Clearing::RemoveFault, Some(circuit)) => {
                    let (r, x) = f.impedance;
                    let id = scenario.add_fault(Fault::on_line(circuit, *lambda).with_impedance(r, x));
                    scenario.at(f.t_on, EventAction::FaultOn(id));
                    scenario.at(f.t_open, EventAction::FaultOff(id));
                }
                (FaultPlace::Bus { bus }, _, _) => {
                    let id = plant
                        .network()
                        .bus_id(bus)
                        .ok_or_else(|| invalid("fault.bus", format!("bus `{bus}` does not exist")))?;
                    let (r, x) = f.impedance;
                    let fid = scenario.add_fault(Fault::at_bus(id).with_impedance(r, x));
                    scenario.at(f.t_on, EventAction::FaultOn(fid));
                    scenario.at(f.t_open, EventAction::FaultOff(fid));
                }
                (FaultPlace::Line { line, .. }, _, None) => {
                    return Err(invalid("fault.line", format!("line `{line}` does not exist")));
                }
            }
        }
        let mut line_events = Vec::new();
        for (k, e) in self.events.iter().enumerate() {
            let old = self.network.line_id(&e.line).ok_or_else(|| {
                invalid(
                    &format!("events[{k}]"),
                    format!("line `{}` does not exist", e.line),
                )
            })?;
            // Every circuit the line became in this reading.
            for (new, _) in origin.iter().enumerate().filter(|(_, o)| **o == old) {
                let action = match e.action {
                    LineAction::Trip => EventAction::OpenLine(LineId(new)),
                    LineAction::Reclose => EventAction::CloseLine(LineId(new)),
                };
                scenario.at(e.t, action);
                line_events.push((e.t, action));
            }
        }
        Ok(Study {
            plant,
            scenario,
            setpoints: self.setpoints.clone(),
            reading,
            faulted_circuit,
            line_events,
        })
    }

    /// The steady state of a study (docs/plant.md §3), with errors that name this file and the
    /// set-point keys: no steady state for the `(P_m, V_t)` set-points, or one that is not
    /// admissible (a field voltage outside `limits.e_f`; in the steam-valve loop, a steady valve
    /// opening outside the valve's limits).
    pub fn initialize(&self, study: &Study) -> Result<OperatingPoint, CaseError> {
        let op = match &self.power_flow {
            Some(terminals) => study.plant.initialize_from_power_flow(terminals),
            None => study.plant.initialize(&study.setpoints),
        };
        // The steam-valve loop drives the valve: its steady opening must lie within the stroke.
        if let Ok(op) = &op
            && self.control_loop.drives_valve()
            && let Err(InitError::Infeasible { machine, problem }) =
                study.plant.check_valve_operating_point(op)
        {
            return Err(CaseError::Invalid {
                file: self.source.clone(),
                key: format!("machines[{machine}].p_m"),
                problem: format!(
                    "infeasible initialization of `{}`: {problem}",
                    self.machines[machine].name
                ),
            });
        }
        op.map_err(|e| {
            let (key, problem) = match &e {
                InitError::InvalidSetpoint { machine, problem } => {
                    (format!("machines[{machine}]"), problem.clone())
                }
                InitError::Infeasible { machine, problem } => (
                    format!("machines[{machine}]"),
                    format!(
                        "infeasible initialization of `{}` (p_m = {}, v_t = {}): {problem}",
                        self.machines[*machine].name,
                        Num(self.setpoints[*machine].p_m),
                        Num(self.setpoints[*machine].v_t)
                    ),
                ),
                // What is wrong is the network, not the set-points: say so, naming the bus.
                InitError::Unconnected { machine, bus, island } => (
                    format!("machines[{machine}].bus"),
                    format!(
                        "machine `{}` sits on bus `{bus}`, which no line in service connects to an infinite bus (its island: {}): its angle has no reference",
                        self.machines[*machine].name,
                        island.join(", ")
                    ),
                ),
                InitError::NoAngleReference => (
                    "buses".to_string(),
                    "no bus is an infinite bus (`[buses.infinite]`): the (P_m, V_t) set-points fix no angle reference; mark the slack or grid bus infinite, or give a [network] file (its power flow sets the angles)".to_string(),
                ),
                InitError::NoConvergence { .. }
                | InitError::SingularJacobian { .. }
                | InitError::SetpointCount { .. }
                | InitError::PowerFlowMismatch { .. } => {
                    let points: Vec<String> = self
                        .machines
                        .iter()
                        .zip(&self.setpoints)
                        .map(|(m, s)| format!("`{}` p_m = {}, v_t = {}", m.name, Num(s.p_m), Num(s.v_t)))
                        .collect();
                    (
                        "machines".to_string(),
                        format!("infeasible initialization ({}): {e}", points.join("; ")),
                    )
                }
                InitError::Network(n) => ("lines".to_string(), format!("infeasible initialization: {n}")),
                // A case file builds the paper's machines only; say what the plant said.
                InitError::NeedsPowerFlow | InitError::Component { .. } => {
                    ("machines".to_string(), format!("infeasible initialization: {e}"))
                }
            };
            CaseError::Invalid {
                file: self.source.clone(),
                key,
                problem,
            }
        })
    }
}
