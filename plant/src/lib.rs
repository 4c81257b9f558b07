//! The multimachine power-system plant, eqs. (1)–(13) of Guo, Hill & Wang (2000), as
//! repaired in `docs/plant.md`: flux-decay generators with saturation (96)–(97), turbine and
//! steam valve (4)–(5) with physical limits, a Kron-reduced network for every topology,
//! faults and switching sequences, Newton initialization, decentralized control inputs
//! (continuous or zero-order hold), simulation with `ode_solvers`, traces and metrics.
//!
//! # How the pieces meet
//!
//! [`Plant`] (network + [`MachineData`]) → [`Plant::initialize`] ([`Setpoint`]s →
//! [`OperatingPoint`]; or [`Plant::initialize_from_power_flow`] from a solved power flow's
//! [`TerminalState`]s, the way for imported networks and for networks without an infinite
//! bus) → one [`MachineControl`] per machine (built from the operating point,
//! e.g. [`ExcitationAdapter`] around a law `v_f(x)`) → [`simulate`] a [`Scenario`] with
//! [`SimOptions`] → [`SimResult`] (outcome, [`Trace`]) → [`run_metrics`].
//!
//! # Notation
//!
//! | paper | identifier | unit | meaning |
//! |---|---|---|---|
//! | δ_i | `delta` | rad (traces: `delta_deg`) | angle of E'_q w.r.t. the infinite bus (without one: the power flow's reference) |
//! | δ_COI, ω_COI | [`CoiTrace`] | deg, rad/s | centre of inertia `Σ H_i δ_i / Σ H_i`, `Σ H_i ω_i / Σ H_i` |
//! | t, φ | [`Transformer`] `tap`, `shift` | p.u., rad | off-nominal ratio `t e^{jφ}` at a branch's `from` end |
//! | ω_i | `omega` | rad/s | speed relative to ω0 |
//! | ω0 | `omega0` | rad/s | synchronous speed, 314.159 |
//! | E'_qi | `e_q_prime` | p.u. | q-axis transient EMF |
//! | E_qi | `e_q` | p.u. | q-axis EMF, (6) |
//! | E_fi | `e_f` | p.u. | field voltage, (7): `k_c u_f`, clipped to [−3, 6] |
//! | u_fi | `u_f` | p.u. | excitation amplifier input, (62) |
//! | v_fi | `v_f` | p.u./s·s | excitation law in the linearized coordinates (33) |
//! | P_mi | `p_m` | p.u. | mechanical power, (4) |
//! | X_ei | `x_e` | p.u. | steam-valve opening, (5) |
//! | P_ci | `p_c` | p.u. | valve command, (5) |
//! | P_ei, Q_ei | `p_e`, `q_e` | p.u. | electrical powers, (8), (9) |
//! | I_di, I_qi | `i_d`, `i_q` | p.u. | currents, (10), (11) |
//! | V_ti | `v_t` | p.u. | terminal voltage behind x'_d, (13) |
//! | B_ij, G_ij | `b`, `g` of [`ReducedNetwork`] | p.u. | reduced admittance, Im/Re |
//! | x_d, x'_d, x_T | `x_d`, `x_d_prime`, `x_t` | p.u. | reactances, Table 1 |
//! | T'd0 | `t_d0` | s | transient open-circuit time constant |
//! | H, D | `h`, `d` | s, p.u. | inertia, damping |
//! | T_m, T_e, R, K_m, K_e, k_c | `t_m`, `t_e`, `r`, `k_m`, `k_e`, `k_c` | s, s, –, –, –, – | turbine/valve/exciter |
//! | a, b, n | `Saturation::a/b/n` | – | saturation (97) |
//! | S(E'_q) | `Saturation::value` | p.u. | `(b/a) E'_q^n`, (96) repaired |
//! | d_i | `Disturbance::d` | rad/s² | persistent disturbance added to ω', (2) |
//! | λ | `lambda` | – | fault location along a line from its `from` bus |
//! | γ_i | [`excitation_interconnection`] | p.u./s | interconnection of (16) |
//! | g_i | [`steam_valve_interconnection`] | p.u. | `P_ei − P_m0i` |
//!
//! # Where this differs from the printed paper (see `docs/theory.md` §6)
//!
//! - Saturation (96): `S(E'_q) = (b/a) E'_q^n` *adds* to the field requirement; the OCR's
//!   `(1 − k_f)` sign would be anti-saturation.
//! - `Q_e = +E'_q I_d` (Remark 4 prints a minus; (9)–(10) as printed give plus).
//! - (62): every term carries `+`, including `(x_d − x'_d) I_q I_d` (printed `−` in (95)).
//! - The disturbance `d_i` is added to `ω'` in rad/s² (not a 0.3 p.u. power step).
//! - `δ` is the angle of `E'_q` relative to the infinite bus, `V_t` the voltage behind `x'_d`;
//!   this reproduces the printed angles of case 3 to 0.01°, case 2 to 0.08°.
//! - "One of the transmission lines between gen 1 and gen 2" is read both ways: a single
//!   circuit removed at t1, or one of two parallel circuits of `2·x12`
//!   (`systems::cases::LineReading`).
//! - The valve range, rate and command limits are not in the paper; they are configurable
//!   ([`ValveLimits`]), default `0 ≤ X_e ≤ 1` without rate or command limits.
//!
//! # Imported networks
//!
//! - Transformers are branches ([`NetworkBuilder::add_transformer`], MATPOWER's model); a
//!   phase shifter makes the reduced matrix non-symmetric, which (8)–(11) handle (row `i`).
//!   A fault strictly inside a transformer branch is refused.
//! - A machine may hang on its bus without a step-up reactance (`x_T = 0`); the attachment is
//!   `r_a + j (x'_d + x_T)`, the armature resistance `r_a` being an imported machine's
//!   ZSORCE R (0 in the paper's cases).
//! - Without an infinite bus all machines move in the synchronous frame and drift together:
//!   loss of synchronism, the angle metrics and the figures use `δ_i − δ_COI`, and traces
//!   carry the centre of inertia ([`Trace::coi`], CSV columns `delta_coi_deg, omega_coi`).
//! - [`Trace::write_csv_with_names`] suffixes the columns with the machine names.
//! - A classical machine (constant E', the energy-function studies) is the flux-decay
//!   machine with `x_d = x'_d`, no saturation and the field held at `E_f0`: (3) then reads
//!   `T'd0 E'_q' = E_f0 − E'_q`, which holds E'_q exactly (`tests/test_plant_multimachine.rs`).
//!
//! State vector: five states per machine, `[δ, ω, E'_q, P_m, X_e]`, machine after machine
//! ([`state_index`]).

/// The linear-algebra crate of the public API ([`ReducedNetwork`] holds `nalgebra` matrices).
pub use nalgebra;

mod adapters;
pub mod components;
mod control;
mod dynamics;
mod electrical;
mod error;
pub mod generator;
mod init;
mod init_power_flow;
mod interconnection;
mod limits;
mod machine;
mod measurement;
mod metrics;
mod model;
pub mod network;
pub mod number;
mod saturation;
mod scenario;
mod sim;
mod state;
mod summary;
mod trace;

pub use adapters::{
    AcceleratingValveAdapter, ExcitationAdapter, ExcitationLaw, FrequencyFollowing, OffsetField, OpeningLaw,
    ValveAdapter, ValveLaw, VoltageTrim, linear_excitation_law, own_speed_term,
};
pub use control::{
    ConstantCommand, ConstantField, Evaluation, FieldController, FieldInput, MachineControl, TurbineInput,
    ValveController,
};
pub use dynamics::{MachineDrive, TurbineDrive, ValveMotion, machine_derivative};
pub use electrical::{Electrical, machine_electrical};
pub use error::{InitError, MachineError, NetworkError, PlantError, Quantity, SimError, SolverFailure};
pub use generator::Generator;
pub use init::{InitOptions, MachineOperatingPoint, OperatingPoint, Setpoint};
pub use init_power_flow::TerminalState;
pub use interconnection::{excitation_interconnection, steam_valve_interconnection};
pub use limits::{FieldLimits, ValveLimits};
pub use machine::{MachineData, PARAMETER_RANGES, Range, parameter_range, reactance_order_problem};
pub use measurement::LocalMeasurement;
pub use metrics::{MachineMetrics, MetricsOptions, RunMetrics, run_metrics};
pub use model::{Plant, StateSpan};
pub use network::{
    BusId, BusKind, Fault, FaultId, FaultLocation, Islanding, LineData, LineId, MAX_LINE_CHARGING_PU,
    Network, NetworkBuilder, ReducedNetwork, Topology, Transformer, islanding,
};
pub use saturation::Saturation;
pub use scenario::{Disturbance, EventAction, Scenario, TimedEvent};
pub use sim::{
    ATOL_MAX, LossOfSynchronism, MAX_STEPS_PER_SEGMENT_MAX, Outcome, RTOL_MAX, RTOL_MIN, STRETCH_BYTES,
    SYNC_LOSS_THRESHOLD_MAX_DEG, SampleKind, SimOptions, SimResult, SimStats, Solver, closed_loop_derivative,
    closed_loop_rhs, closed_loop_rhs_held, closed_loop_state, closed_loop_state_names, sampled_commands,
    sampled_inputs, simulate, simulate_from, stretch_steps,
};
pub use state::{MachineState, STATES_PER_MACHINE, StateVar, state_index};
pub use summary::{MachineSummary, RunSummary, SettleEnvelope};
pub use trace::{
    COI_COLUMNS, CoiTrace, LawStateTrace, LimitFlags, MACHINE_COLUMNS, MachineSample, MachineTrace, Trace,
    row_bytes,
};
