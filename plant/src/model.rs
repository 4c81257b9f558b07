//! The assembled plant: network + machines + `ω0`, and the model right-hand side
//! (1)–(13) for any number of machines and infinite buses.

use super::components::{MachineDynamics, Source};
use super::dynamics::{MachineDrive, MachineRates, ValveMotion, machine_derivative_into};
use super::electrical::{Electrical, NetworkWorkspace, machine_electrical};
use super::error::{NetworkError, PlantError, Quantity};
use super::generator::Generator;
use super::machine::MachineData;
use super::measurement::LocalMeasurement;
use super::network::{Fault, MachineAttachment, Network, ReducedNetwork, Topology, reduce};
use super::state::{MachineState, STATES_PER_MACHINE, StateVar};

/// Where one generator's states sit in the plant's state vector (absolute indices).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateSpan {
    /// Its first state.
    pub start: usize,
    /// Its number of states.
    pub len: usize,
    /// Its rotor angle δ and speed ω.
    pub delta: usize,
    pub omega: usize,
}

impl StateSpan {
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start..self.start + self.len
    }
}

/// The Kron reductions a plant has made, the most recently used first, at most
/// [`Reductions::CAPACITY`]: a run reduces the network of each topology it meets, and a CCT
/// search or a screening meets the same few topologies run after run (on NPCC the reductions
/// were a fifth of a screening's time). A cached network is the very one a fresh reduction
/// gives. Not part of the plant's identity: plants compare equal whatever they have cached.
#[derive(Default)]
struct Reductions(std::sync::Mutex<Vec<(Topology, Vec<Fault>, ReducedNetwork)>>);

impl Reductions {
    /// A run meets four keys (the intact network without the fault table, for the setup; and
    /// with it the prefault, fault-on and post-fault topologies); room for two such runs of
    /// different faults on one plant.
    const CAPACITY: usize = 8;

    fn entries(&self) -> std::sync::MutexGuard<'_, Vec<(Topology, Vec<Fault>, ReducedNetwork)>> {
        // A panic elsewhere while the lock was held leaves a consistent list (every entry is
        // complete): keep using it.
        self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    fn get(&self, topology: &Topology, faults: &[Fault]) -> Option<ReducedNetwork> {
        let mut entries = self.entries();
        let k = entries
            .iter()
            .position(|(t, f, _)| t == topology && f == faults)?;
        let entry = entries.remove(k);
        let net = entry.2.clone();
        entries.insert(0, entry);
        Some(net)
    }

    fn insert(&self, topology: &Topology, faults: &[Fault], net: &ReducedNetwork) {
        let mut entries = self.entries();
        if !entries.iter().any(|(t, f, _)| t == topology && f == faults) {
            entries.insert(0, (topology.clone(), faults.to_vec(), net.clone()));
            entries.truncate(Self::CAPACITY);
        }
    }

    fn clear(&self) {
        self.entries().clear();
    }
}

impl Clone for Reductions {
    fn clone(&self) -> Self {
        Self(std::sync::Mutex::new(self.entries().clone()))
    }
}

impl PartialEq for Reductions {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for Reductions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Not the entries: a plant's `Debug` should not depend on what it has reduced so far.
        f.write_str("Reductions")
    }
}

/// A validated multimachine plant.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    network: Network,
    machines: Vec<MachineData>,
    omega0: f64,
    saturation: bool,
    attachments: Vec<MachineAttachment>,
    /// `(r_a, x'_d)` of every machine, for (13).
    stator: Vec<(f64, f64)>,
    /// The parameter-only factors of (2) and (5), one entry per machine.
    rates: Vec<MachineRates>,
    /// What each machine is: the paper's, or a library machine with its controls.
    generators: Vec<Generator>,
    spans: Vec<StateSpan>,
    n_states: usize,
    /// Every generator is the paper's: the state vector is `[δ, ω, E'_q, P_m, X_e]` per machine.
    all_paper: bool,
    reductions: Reductions,
}

impl Plant {
    /// Checks the machines and their terminal buses. Saturation is on where the machine
    /// data carries it (switch it with [`Plant::with_saturation`]).
    pub fn new(network: Network, machines: Vec<MachineData>, omega0: f64) -> Result<Self, PlantError> {
        if machines.is_empty() {
            return Err(PlantError::NoMachines);
        }
        if !(omega0.is_finite() && omega0 > 0.0) {
            return Err(PlantError::InvalidOmega0(omega0));
        }
        for m in &machines {
            m.validate()?;
            if network.bus(m.bus).is_none() {
                return Err(PlantError::UnknownMachineBus {
                    machine: m.name.clone(),
                    bus: m.bus.0,
                });
            }
        }
        let attachments = machines
            .iter()
            .map(|m| MachineAttachment {
                bus: m.bus,
                r: m.r_a,
                x: m.x_internal(),
            })
            .collect();
        let stator = machines.iter().map(|m| (m.r_a, m.x_d_prime)).collect();
        let rates = machines.iter().map(|m| MachineRates::new(m, omega0)).collect();
        let generators = vec![Generator::Paper; machines.len()];
        let spans = (0..machines.len())
            .map(|i| StateSpan {
                start: i * STATES_PER_MACHINE,
                len: STATES_PER_MACHINE,
                delta: i * STATES_PER_MACHINE + StateVar::Delta as usize,
                omega: i * STATES_PER_MACHINE + StateVar::Omega as usize,
            })
            .collect();
        Ok(Self {
            n_states: machines.len() * STATES_PER_MACHINE,
            network,
            machines,
            omega0,
            saturation: true,
            attachments,
            stator,
            rates,
            generators,
            spans,
            all_paper: true,
            reductions: Reductions::default(),
        })
    }

    /// The plant with other generators: `generators[i]` replaces machine `i`'s dynamics (its
    /// [`MachineData`] stays: the design model, its name, bus, inertia and limits). A library
    /// machine hangs on its bus through its own stator impedance plus the step-up reactance
    /// `x_T` of its data. Initialize afterwards ([`Plant::initialize_from_power_flow`]).
    pub fn with_generators(mut self, generators: Vec<Generator>) -> Result<Self, PlantError> {
        if generators.len() != self.machines.len() {
            return Err(PlantError::GeneratorCount {
                expected: self.machines.len(),
                got: generators.len(),
            });
        }
        let mut start = 0;
        self.spans.clear();
        for (i, (g, m)) in generators.iter().zip(&self.machines).enumerate() {
            let (delta, omega) = match g {
                Generator::Paper => (StateVar::Delta as usize, StateVar::Omega as usize),
                Generator::Standard(s) => {
                    let names = s.machine().states();
                    let find = |name: &str| {
                        names
                            .iter()
                            .position(|n| *n == name)
                            .ok_or_else(|| PlantError::Generator {
                                machine: m.name.clone(),
                                problem: format!(
                                    "its machine model {} has no state `{name}`",
                                    s.machine().model()
                                ),
                            })
                    };
                    let (r_a, x) = s.machine().stator();
                    if !(r_a.is_finite() && x.is_finite() && r_a >= 0.0 && x > 0.0) {
                        return Err(PlantError::Generator {
                            machine: m.name.clone(),
                            problem: format!("stator impedance r_a + j x = {r_a} + j {x} is not physical"),
                        });
                    }
                    self.reductions.clear();
                    self.attachments[i] = MachineAttachment {
                        bus: m.bus,
                        r: r_a,
                        x: x + m.x_t,
                    };
                    self.stator[i] = (r_a, x);
                    (find("delta")?, find("omega")?)
                }
            };
            let len = g.n_states();
            self.spans.push(StateSpan {
                start,
                len,
                delta: start + delta,
                omega: start + omega,
            });
            start += len;
        }
        self.n_states = start;
        self.all_paper = generators.iter().all(|g| matches!(g, Generator::Paper));
        self.generators = generators;
        Ok(self)
    }

    /// What each machine is.
    pub fn generators(&self) -> &[Generator] {
        &self.generators
    }

    /// Every machine is the paper's (the state layout of [`crate::state_index`]).
    pub fn all_paper(&self) -> bool {
        self.all_paper
    }

    /// Where machine `i`'s states sit.
    pub fn span(&self, i: usize) -> StateSpan {
        self.spans[i]
    }

    pub fn spans(&self) -> &[StateSpan] {
        &self.spans
    }

    /// Machine `i`'s rotor angle δ (rad) in `x`.
    pub fn delta(&self, x: &[f64], i: usize) -> f64 {
        x[self.spans[i].delta]
    }

    /// Machine `i`'s speed deviation ω (rad/s) in `x`.
    pub fn omega(&self, x: &[f64], i: usize) -> f64 {
        x[self.spans[i].omega]
    }

    /// The machine and the quantity of state `k`: `(i, State("e_q_prime"))`,
    /// `(i, SlotState(exciter.vr))`.
    pub fn state_quantity(&self, k: usize) -> Option<(usize, Quantity)> {
        let i = self.spans.iter().position(|s| s.range().contains(&k))?;
        let local = k - self.spans[i].start;
        Some(match &self.generators[i] {
            Generator::Paper => (i, Quantity::State(StateVar::ALL[local].name())),
            Generator::Standard(s) => (i, Quantity::SlotState(s.state_name(local))),
        })
    }

    /// Loads every machine's source at `x` into the workspace of the network sums.
    #[inline]
    pub(crate) fn load_sources(&self, x: &[f64], ws: &mut NetworkWorkspace) {
        if self.all_paper {
            ws.load_machines(x);
        } else {
            for i in 0..self.machines.len() {
                ws.load_source(i, self.source(x, i));
            }
        }
    }

    /// Machine `i`'s internal source in `x`: `E'_q ∠ δ` for the paper's machine.
    #[inline]
    pub fn source(&self, x: &[f64], i: usize) -> Source {
        let span = &self.spans[i];
        match &self.generators[i] {
            Generator::Paper => Source {
                delta: x[span.start + StateVar::Delta as usize],
                e_q: x[span.start + StateVar::EqPrime as usize],
                e_d: 0.0,
            },
            Generator::Standard(s) => s.machine().source(&x[span.range()]),
        }
    }

    /// A copy with every machine's data changed by `edit` and checked again (e.g. other
    /// valve or field limits for a study).
    pub fn with_machine_data(&self, edit: impl FnMut(&mut MachineData)) -> Result<Self, PlantError> {
        let mut machines = self.machines.clone();
        machines.iter_mut().for_each(edit);
        Ok(Self::new(self.network.clone(), machines, self.omega0)?.with_saturation(self.saturation))
    }

    /// Switches the saturation term (96) on or off for every machine that has data for it.
    /// Initialize after switching: the steady field voltage depends on it.
    pub fn with_saturation(mut self, enabled: bool) -> Self {
        self.saturation = enabled;
        self
    }

    pub fn saturation_enabled(&self) -> bool {
        self.saturation
    }

    pub fn network(&self) -> &Network {
        &self.network
    }

    pub fn machines(&self) -> &[MachineData] {
        &self.machines
    }

    pub fn n_machines(&self) -> usize {
        self.machines.len()
    }

    /// Length of the state vector.
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// `ω0` (rad/s).
    pub fn omega0(&self) -> f64 {
        self.omega0
    }

    /// How each machine's internal node hangs on the network.
    pub fn attachments(&self) -> &[MachineAttachment] {
        &self.attachments
    }

    /// True when the network has no infinite bus: the machines then move in the synchronous
    /// frame together, and angles are judged relative to the centre of inertia.
    pub fn uses_centre_of_inertia(&self) -> bool {
        self.network.infinite_buses().is_empty()
    }

    /// The centre of inertia of the state `x`: `(δ_COI, ω_COI)` with
    /// `δ_COI = Σ H_i δ_i / Σ H_i` (rad) and `ω_COI = Σ H_i ω_i / Σ H_i` (rad/s).
    ///
    /// # Panics
    /// If `x` has fewer than [`Plant::n_states`] entries.
    pub fn centre_of_inertia(&self, x: &[f64]) -> (f64, f64) {
        let (mut h, mut d, mut w) = (0.0, 0.0, 0.0);
        for (i, m) in self.machines.iter().enumerate() {
            h += m.h;
            d += m.h * self.delta(x, i);
            w += m.h * self.omega(x, i);
        }
        (d / h, w / h)
    }

    /// Kron-reduced network for a topology; `faults` is the scenario's fault table. Reduced
    /// once and kept among the plant's last few reductions.
    pub fn reduce(&self, topology: &Topology, faults: &[Fault]) -> Result<ReducedNetwork, NetworkError> {
        if let Some(net) = self.reductions.get(topology, faults) {
            return Ok(net);
        }
        let net = reduce(&self.network, &self.attachments, topology, faults)?;
        self.reductions.insert(topology, faults, &net);
        Ok(net)
    }

    /// The intact (prefault) reduced network.
    pub fn reduce_intact(&self) -> Result<ReducedNetwork, NetworkError> {
        self.reduce(&Topology::intact(), &[])
    }

    /// (8)–(13) of every machine.
    ///
    /// # Panics
    /// If `x` has fewer than [`Plant::n_states`] entries or `net` was reduced for another
    /// plant (use [`closed_loop_derivative`](super::closed_loop_derivative) for a checked
    /// evaluation).
    pub fn electrical(&self, net: &ReducedNetwork, x: &[f64]) -> Vec<Electrical> {
        let sources: Vec<Source> = (0..self.machines.len()).map(|i| self.source(x, i)).collect();
        machine_electrical(net, &self.stator, &sources)
    }

    /// `∂V_t/∂δ` of every machine at constant `P_e` (p.u. per rad) at the state `x` on `net`,
    /// every other source held: how far its terminal voltage moves when a law that holds its
    /// power moves its angle (the plant gain of [`VoltageTrim`](super::VoltageTrim)'s loop).
    /// `el` is [`Plant::electrical`] at `(net, x)`, which the caller has anyway: one network
    /// solution serves all machines.
    ///
    /// With the source `e = (E + s) e^{jΔ}` about `s = 0, Δ = 0` (machine frame,
    /// `E = e_q − j e_d`; the field moves `e_q`, the rotor turns the whole source), the current
    /// `I = Y_ii e + I_r` (`I_r` the other sources' part, held), `V = e − Z I` with the stator
    /// `Z = r_a + j x`, and `P = Re(e I*)`: `dV/dΔ|_P = V_Δ − V_s P_Δ / P_s`, each partial
    /// exact (`∂e/∂s = 1`, `∂e/∂Δ = jE`). NaN where `P_s = 0` (no power to hold).
    pub fn voltage_angle_sensitivities(
        &self,
        net: &ReducedNetwork,
        x: &[f64],
        el: &[Electrical],
    ) -> Vec<f64> {
        (0..self.machines.len())
            .map(|i| self.voltage_angle_sensitivity(net, x, &el[i], i))
            .collect()
    }

    /// [`Plant::voltage_angle_sensitivities`] of machine `i`, with its electrical quantities `el`.
    fn voltage_angle_sensitivity(&self, net: &ReducedNetwork, x: &[f64], el: &Electrical, i: usize) -> f64 {
        use nalgebra::Complex;
        let src = self.source(x, i);
        let e = Complex::new(src.e_q, -src.e_d);
        let current = Complex::new(el.i_q, -el.i_d);
        let y = Complex::new(net.g[(i, i)], net.b[(i, i)]);
        let (r_a, x_s) = self.stator[i];
        let z = Complex::new(r_a, x_s);
        let v = e - z * current;
        let partials = |de: Complex<f64>| {
            let di = y * de;
            let dv = de - z * di;
            let dp = (de * current.conj() + e * di.conj()).re;
            ((v.conj() * dv).re / v.norm(), dp)
        };
        let (v_s, p_s) = partials(Complex::new(1.0, 0.0));
        let (v_delta, p_delta) = partials(Complex::<f64>::i() * e);
        if p_s == 0.0 {
            return f64::NAN;
        }
        v_delta - v_s * p_delta / p_s
    }

    /// Local measurement of machine `i`. On a library machine it is what the design model
    /// (the one-axis machine of its [`MachineData`]) would see at the same terminal voltage
    /// and current ([`LocalMeasurement::design_view`]): a law designed on that model reads the
    /// quantities it was designed with, computed from the terminal, as a digital AVR does.
    pub fn measurement(&self, t: f64, x: &[f64], el: &[Electrical], i: usize) -> LocalMeasurement {
        match &self.generators[i] {
            Generator::Paper => {
                LocalMeasurement::new(t, &MachineState::read_at(x, self.spans[i].start), &el[i])
            }
            Generator::Standard(_) => {
                let m = &self.machines[i];
                LocalMeasurement::design_view(
                    t,
                    self.source(x, i),
                    self.omega(x, i),
                    &el[i],
                    self.stator[i],
                    (m.r_a, m.x_d_prime),
                )
            }
        }
    }

    /// The full right-hand side for given applied inputs; writes `dx` and returns the
    /// electrical quantities and valve-limit activity it used.
    ///
    /// # Panics
    /// If `x`, `dx` or `drives` are shorter than the plant needs.
    pub fn derivatives(
        &self,
        net: &ReducedNetwork,
        x: &[f64],
        drives: &[MachineDrive],
        dx: &mut [f64],
    ) -> (Vec<Electrical>, Vec<ValveMotion>) {
        let el = self.electrical(net, x);
        let motion = self.derivatives_with(&el, x, drives, dx);
        (el, motion)
    }

    /// As [`Plant::derivatives`], with the electrical quantities already computed.
    pub fn derivatives_with(
        &self,
        el: &[Electrical],
        x: &[f64],
        drives: &[MachineDrive],
        dx: &mut [f64],
    ) -> Vec<ValveMotion> {
        let mut motion = vec![ValveMotion::default(); self.machines.len()];
        self.derivatives_into(el, x, drives, dx, &mut motion);
        motion
    }

    /// As [`Plant::derivatives_with`], writing the valve-limit activity into `motion` (one
    /// entry per machine): the simulator's allocation-free form.
    pub(crate) fn derivatives_into(
        &self,
        el: &[Electrical],
        x: &[f64],
        drives: &[MachineDrive],
        dx: &mut [f64],
        motion: &mut [ValveMotion],
    ) {
        for i in 0..self.machines.len() {
            motion[i] = self.paper_derivative_into(i, el, x, &drives[i], dx);
        }
    }

    /// (1)–(5) of paper machine `i` into its slots of `dx`.
    ///
    /// # Panics
    /// If machine `i` is not the paper's.
    #[inline]
    pub(crate) fn paper_derivative_into(
        &self,
        i: usize,
        el: &[Electrical],
        x: &[f64],
        drive: &MachineDrive,
        dx: &mut [f64],
    ) -> ValveMotion {
        assert!(
            matches!(self.generators[i], Generator::Paper),
            "machine #{i} is not the paper's"
        );
        let start = self.spans[i].start;
        let s = MachineState::read_at(x, start);
        let slot: &mut [f64; STATES_PER_MACHINE] = (&mut dx[start..start + STATES_PER_MACHINE])
            .try_into()
            .expect("a whole machine's slots");
        machine_derivative_into(
            &self.machines[i],
            &self.rates[i],
            &s,
            &el[i],
            drive,
            self.saturation,
            slot,
        )
    }

    /// `(r_a, x'_d)` of every machine (for (13)).
    pub(crate) fn stator(&self) -> &[(f64, f64)] {
        &self.stator
    }
}
