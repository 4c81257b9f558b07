//! Transmission network: buses, lines, faults and the Kron reduction onto the generator
//! internal nodes and the infinite buses (Section 2, Fig. 1 of the paper).
//!
//! The network is described once (buses and lines with their series impedance and line
//! charging). A [`Topology`] says which lines are open and which faults are on; for every
//! topology [`reduce`] builds the bus admittance matrix, eliminates every physical bus and
//! returns the [`ReducedNetwork`] whose imaginary part is the `B_ij` of (8)–(11).
//!
//! The paper's network is lossless, so `R = 0` everywhere; the resistance and the conductance
//! part `G_ij` of the reduced matrix are kept in the data model so losses can be added.
//!
//! A circuit may be a transformer: an off-nominal tap ratio and a phase shift at its `from`
//! end ([`Transformer`], [`NetworkBuilder::add_transformer`]), stamped as MATPOWER's branch
//! model. A phase shifter makes `Y` (and the reduced matrix) non-symmetric. The ratio is kept
//! beside the line rather than in [`LineData`], so every existing way of building a line (a
//! plain circuit, ratio 1) is unchanged.

mod admittance;
mod fault;
mod islands;
mod kron;
mod topology;

pub use admittance::{AdmittanceMatrix, MachineAttachment, NodeLabel, admittance_matrix};
pub use fault::{Fault, FaultLocation};
pub use islands::{Islanding, islanding};
pub use kron::{ReducedNetwork, kron_reduce, reduce};
pub use topology::{FaultId, Topology};

use std::collections::BTreeMap;

use crate::error::NetworkError;
use crate::number::Num;

/// Index of a bus in a [`Network`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct BusId(pub usize);

/// Index of a line (one circuit) in a [`Network`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct LineId(pub usize);

/// What a bus is electrically.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BusKind {
    /// A physical bus whose voltage is free; it is eliminated by the Kron reduction.
    Transfer,
    /// An infinite bus: a voltage source of fixed magnitude `v` (p.u.) and angle `angle`
    /// (rad). It is kept by the Kron reduction as a node with `E = v`, `δ = angle`, `ω = 0`.
    Infinite { v: f64, angle: f64 },
}

/// One bus of the network.
#[derive(Debug, Clone, PartialEq)]
pub struct Bus {
    pub name: String,
    pub kind: BusKind,
    /// Shunt admittance to ground `g + j b` (p.u.); zero in the paper's network.
    pub shunt_g: f64,
    pub shunt_b: f64,
}

/// One circuit between two buses: series impedance `r + j x` and total line charging `b`
/// (split half at each end, the usual π model).
#[derive(Debug, Clone, PartialEq)]
pub struct LineData {
    pub name: String,
    pub from: BusId,
    pub to: BusId,
    /// Series resistance (p.u.), `≥ 0`; zero in the paper.
    pub r: f64,
    /// Series reactance (p.u.), non-zero: inductive (`> 0`), or a series capacitor (`< 0`).
    pub x: f64,
    /// Total shunt charging susceptance (p.u.), `≥ 0`; zero in the paper.
    pub b_charging: f64,
}

impl LineData {
    /// A lossless line without charging: the paper's lines.
    pub fn reactance(name: impl Into<String>, from: BusId, to: BusId, x: f64) -> Self {
        Self {
            name: name.into(),
            from,
            to,
            r: 0.0,
            x,
            b_charging: 0.0,
        }
    }

    /// Adds a series resistance (keeps the lossless model switchable to a lossy one).
    pub fn with_resistance(mut self, r: f64) -> Self {
        self.r = r;
        self
    }

    /// Adds a total line-charging susceptance.
    pub fn with_charging(mut self, b: f64) -> Self {
        self.b_charging = b;
        self
    }
}

/// The ideal transformer of a branch, at its `from` end: complex ratio
/// `t = tap · e^{j shift}` (MATPOWER's `TAP`, `SHIFT` in radians). With the series admittance
/// `y_s = 1/(r + j x)` and the charging `b` of the [`LineData`], the branch stamps
///
/// ```text
/// Y_ff = (y_s + j b/2) / |t|²    Y_ft = −y_s / conj(t)
/// Y_tf = −y_s / t                Y_tt =  y_s + j b/2
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transformer {
    /// Off-nominal tap ratio `|t|` (p.u.), `> 0`; 1 is nominal.
    pub tap: f64,
    /// Phase shift `arg t` (rad), finite; positive shifts the `from` side ahead.
    pub shift: f64,
}

impl Transformer {
    /// `t = tap · e^{j shift}`.
    pub fn ratio(&self) -> nalgebra::Complex<f64> {
        nalgebra::Complex::from_polar(self.tap, self.shift)
    }

    /// True for a phase shifter (`shift ≠ 0`): the branch's stamp is not symmetric.
    pub fn shifts_phase(&self) -> bool {
        self.shift != 0.0
    }
}

/// A validated network: unique names, lines between distinct existing buses, physical
/// impedances. Build it with [`NetworkBuilder`].
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    buses: Vec<Bus>,
    lines: Vec<LineData>,
    /// Per line: its transformer, `None` for a plain circuit.
    transformers: Vec<Option<Transformer>>,
}

impl Network {
    /// All buses, indexed by [`BusId`].
    pub fn buses(&self) -> &[Bus] {
        &self.buses
    }

    /// All lines, indexed by [`LineId`].
    pub fn lines(&self) -> &[LineData] {
        &self.lines
    }

    pub fn bus(&self, id: BusId) -> Option<&Bus> {
        self.buses.get(id.0)
    }

    pub fn line(&self, id: LineId) -> Option<&LineData> {
        self.lines.get(id.0)
    }

    /// The transformer of a line; `None` for a plain circuit (or an unknown line).
    pub fn transformer(&self, id: LineId) -> Option<Transformer> {
        self.transformers.get(id.0).copied().flatten()
    }

    /// True when some circuit is a phase shifter (the reduced matrix is then non-symmetric).
    pub fn has_phase_shifter(&self) -> bool {
        self.transformers.iter().flatten().any(Transformer::shifts_phase)
    }

    /// Looks a bus up by name.
    pub fn bus_id(&self, name: &str) -> Option<BusId> {
        self.buses.iter().position(|b| b.name == name).map(BusId)
    }

    /// Looks a line up by name.
    pub fn line_id(&self, name: &str) -> Option<LineId> {
        self.lines.iter().position(|l| l.name == name).map(LineId)
    }

    /// The same buses with every line replaced by what `map` returns for it (none, itself,
    /// edited, or several circuits), re-validated: the one way to derive a network from
    /// another (a line split into parallel circuits, a scaled reactance). `map` receives the
    /// line's id; the result pairs each new line with the id of the line it came from. Every
    /// circuit derived from a transformer keeps its ratio.
    pub fn with_lines(
        &self,
        mut map: impl FnMut(LineId, &LineData) -> Vec<LineData>,
    ) -> Result<(Network, Vec<LineId>), NetworkError> {
        let mut nb = NetworkBuilder::new();
        for bus in &self.buses {
            let id = nb.push_bus(bus.name.clone(), bus.kind)?;
            nb.set_shunt(id, bus.shunt_g, bus.shunt_b)?;
        }
        let mut origin = Vec::with_capacity(self.lines.len());
        for (k, line) in self.lines.iter().enumerate() {
            for new in map(LineId(k), line) {
                match self.transformers[k] {
                    None => nb.add_line(new)?,
                    Some(tr) => nb.add_transformer(new, tr)?,
                };
                origin.push(LineId(k));
            }
        }
        Ok((nb.build()?, origin))
    }

    /// The buses reached from `from` through the circuits in service on the intact network
    /// (every line and transformer), `from` first: its island.
    pub fn island(&self, from: BusId) -> Vec<BusId> {
        let mut seen = vec![false; self.buses.len()];
        let Some(first) = seen.get_mut(from.0) else {
            return Vec::new();
        };
        *first = true;
        let mut island = vec![from];
        let mut k = 0;
        while let Some(&bus) = island.get(k) {
            k += 1;
            for line in &self.lines {
                let other = match (line.from == bus, line.to == bus) {
                    (true, _) => line.to,
                    (_, true) => line.from,
                    _ => continue,
                };
                if !seen[other.0] {
                    seen[other.0] = true;
                    island.push(other);
                }
            }
        }
        island
    }

    /// The infinite buses in bus order; this is also their order among the kept nodes of a
    /// [`ReducedNetwork`] (after the machines).
    pub fn infinite_buses(&self) -> Vec<BusId> {
        self.buses
            .iter()
            .enumerate()
            .filter(|(_, b)| matches!(b.kind, BusKind::Infinite { .. }))
            .map(|(k, _)| BusId(k))
            .collect()
    }
}

/// The largest total charging susceptance of one circuit (p.u. on the system base): 1000 p.u.
/// on 100 MVA is 100 Gvar at 1 p.u. voltage, some fifty times the charging of a 1000 km
/// 765 kV line. Beyond it the value is a typing error, and it would leave the steady-state
/// Newton iteration a singular Jacobian with no hint of the line.
pub const MAX_LINE_CHARGING_PU: f64 = 1e3;

/// Checked construction of a [`Network`]; every method rejects bad data with a
/// [`NetworkError`] that names the bus or line.
#[derive(Debug, Default, Clone)]
pub struct NetworkBuilder {
    buses: Vec<Bus>,
    lines: Vec<LineData>,
    transformers: Vec<Option<Transformer>>,
    names: BTreeMap<String, BusId>,
}

impl NetworkBuilder {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a transfer (eliminated) bus.
    pub fn add_bus(&mut self, name: impl Into<String>) -> Result<BusId, NetworkError> {
        self.push_bus(name.into(), BusKind::Transfer)
    }

    /// Adds an infinite bus of voltage `v` (p.u., `> 0`) at angle `angle` (rad).
    pub fn add_infinite_bus(
        &mut self,
        name: impl Into<String>,
        v: f64,
        angle: f64,
    ) -> Result<BusId, NetworkError> {
        let name = name.into();
        if !(v.is_finite() && v > 0.0 && angle.is_finite()) {
            return Err(NetworkError::InvalidBus {
                bus: name,
                problem: format!(
                    "infinite-bus voltage must be positive and finite, got {} ∠ {} rad",
                    Num(v),
                    Num(angle)
                ),
            });
        }
        self.push_bus(name, BusKind::Infinite { v, angle })
    }

    /// Sets the shunt admittance `g + j b` of an existing bus.
    ///
    /// `g` may be negative: a load that injects power (a negative load, as standard files use
    /// for small generation without a dynamic model) becomes a negative conductance.
    pub fn set_shunt(&mut self, bus: BusId, g: f64, b: f64) -> Result<(), NetworkError> {
        let entry = self.buses.get_mut(bus.0).ok_or(NetworkError::UnknownBus {
            what: format!("bus index {}", bus.0),
        })?;
        if !(g.is_finite() && b.is_finite()) {
            return Err(NetworkError::InvalidBus {
                bus: entry.name.clone(),
                problem: format!("shunt must be finite, got g = {}, b = {}", Num(g), Num(b)),
            });
        }
        entry.shunt_g = g;
        entry.shunt_b = b;
        Ok(())
    }

    /// Adds one circuit.
    pub fn add_line(&mut self, line: LineData) -> Result<LineId, NetworkError> {
        let bad = |problem: String| NetworkError::InvalidLine {
            line: line.name.clone(),
            problem,
        };
        if self.lines.iter().any(|l| l.name == line.name) {
            return Err(bad("duplicate line name".into()));
        }
        for end in [line.from, line.to] {
            if end.0 >= self.buses.len() {
                return Err(bad(format!("bus index {} does not exist", end.0)));
            }
        }
        if line.from == line.to {
            return Err(bad(format!(
                "both ends on bus `{}`",
                self.buses[line.from.0].name
            )));
        }
        // A series capacitor has x < 0 (series-compensated lines of the WECC data); only a
        // zero impedance has no admittance.
        if !(line.x.is_finite() && line.x != 0.0) {
            return Err(bad(format!(
                "reactance x must be finite and non-zero, got {}",
                Num(line.x)
            )));
        }
        if !(line.r.is_finite() && line.r >= 0.0) {
            return Err(bad(format!("resistance r must be ≥ 0, got {}", Num(line.r))));
        }
        if !(line.b_charging.is_finite() && (0.0..=MAX_LINE_CHARGING_PU).contains(&line.b_charging)) {
            return Err(bad(format!(
                "line charging b must lie in [0, {}] p.u., got {}",
                Num(MAX_LINE_CHARGING_PU),
                Num(line.b_charging)
            )));
        }
        self.lines.push(line);
        self.transformers.push(None);
        Ok(LineId(self.lines.len() - 1))
    }

    /// Adds one transformer branch: the circuit `line` (its `r + j x` the series impedance,
    /// its `b_charging` the charging) with the ideal transformer `ratio` at its `from` end.
    /// The tap must be positive and finite, the shift finite.
    pub fn add_transformer(&mut self, line: LineData, ratio: Transformer) -> Result<LineId, NetworkError> {
        if !(ratio.tap.is_finite() && ratio.tap > 0.0 && ratio.shift.is_finite()) {
            return Err(NetworkError::InvalidLine {
                line: line.name,
                problem: format!(
                    "transformer needs a positive finite tap and a finite shift, got tap = {}, shift = {} rad",
                    ratio.tap, ratio.shift
                ),
            });
        }
        let id = self.add_line(line)?;
        self.transformers[id.0] = Some(ratio);
        Ok(id)
    }

    /// Finishes the network.
    pub fn build(self) -> Result<Network, NetworkError> {
        if self.buses.is_empty() {
            return Err(NetworkError::Empty);
        }
        Ok(Network {
            buses: self.buses,
            lines: self.lines,
            transformers: self.transformers,
        })
    }

    fn push_bus(&mut self, name: String, kind: BusKind) -> Result<BusId, NetworkError> {
        if name.is_empty() {
            return Err(NetworkError::InvalidBus {
                bus: name,
                problem: "empty bus name".into(),
            });
        }
        if self.names.contains_key(&name) {
            return Err(NetworkError::InvalidBus {
                bus: name,
                problem: "duplicate bus name".into(),
            });
        }
        let id = BusId(self.buses.len());
        self.names.insert(name.clone(), id);
        self.buses.push(Bus {
            name,
            kind,
            shunt_g: 0.0,
            shunt_b: 0.0,
        });
        Ok(id)
    }
}
