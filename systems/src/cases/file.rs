//! The TOML schema of a case file, as deserialized (unknown keys are rejected everywhere).

use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CaseFile {
    pub name: String,
    #[serde(default)]
    pub title: String,
    pub control_loop: String,
    /// Required with a network written out; with `[network]`, from its frequency.
    pub omega0: Option<f64>,
    pub horizon: f64,
    #[serde(default = "yes")]
    pub saturation: bool,
    #[serde(default)]
    pub buses: Vec<BusFile>,
    #[serde(default)]
    pub lines: Vec<LineFile>,
    #[serde(default)]
    pub limits: LimitsFile,
    #[serde(default)]
    pub machines: Vec<MachineFile>,
    pub disturbance: Option<DisturbanceFile>,
    pub fault: Option<FaultFile>,
    /// Switchings without a fault: a line tripped, a tripped line reclosed.
    #[serde(default)]
    pub events: Vec<EventFile>,
    pub controller: Option<ControllerFile>,
    pub solver: Option<SolverFile>,
    /// A standard network file instead of `[[buses]]`, `[[lines]]` and `[[machines]]`.
    pub network: Option<NetworkFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NetworkFile {
    /// MATPOWER `.m` or PSS/E `.raw`, relative to the scenario file.
    pub file: String,
    /// PSS/E `.dyr` with the machines' data, relative to the scenario file.
    pub dynamics: String,
    /// Nominal frequency (Hz); default 60.
    pub frequency: Option<f64>,
    /// Generators to treat as infinite buses.
    #[serde(default)]
    pub infinite: Vec<InfiniteGenerator>,
    /// `"refuse"` (the default) or `"main"`: what to do with a network of several islands.
    pub islands: Option<String>,
    /// `"detailed"` (the `.dyr` machine models with their controls; the default when the
    /// `.dyr` file has exciters or governors), `"one_axis"` (the design model with the `.dyr`
    /// controls) or `"paper"` (the paper's machines, fields and turbines held or driven by a
    /// law; the default otherwise).
    pub machines: Option<String>,
    /// `"psse"` (the default) or `"andes"`: whose reading of the models' data (they differ
    /// for a few exciters, `docs/models.md`).
    pub reading: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InfiniteGenerator {
    pub bus: usize,
    #[serde(default = "first_id")]
    pub id: String,
}

fn first_id() -> String {
    "1".into()
}

fn yes() -> bool {
    true
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BusFile {
    pub name: String,
    pub infinite: Option<InfiniteFile>,
    #[serde(default)]
    pub shunt_g: f64,
    #[serde(default)]
    pub shunt_b: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InfiniteFile {
    pub v: f64,
    #[serde(default)]
    pub angle_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LineFile {
    pub name: String,
    pub from: String,
    pub to: String,
    pub x: f64,
    #[serde(default)]
    pub r: f64,
    #[serde(default)]
    pub b_charging: f64,
}

/// Limits: `[min, max]` pairs; `x_e_rate = [closing, opening]` in p.u./s (closing ≤ 0).
#[derive(Debug, Default, Deserialize, Clone, Copy)]
#[serde(deny_unknown_fields)]
pub(crate) struct LimitsFile {
    pub e_f: Option<[f64; 2]>,
    pub x_e: Option<[f64; 2]>,
    pub x_e_rate: Option<[f64; 2]>,
    pub p_c: Option<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MachineFile {
    pub name: String,
    pub bus: String,
    pub x_d: f64,
    pub x_d_prime: f64,
    pub x_t: f64,
    /// Armature resistance (p.u.); 0 when not given, as in the paper.
    #[serde(default)]
    pub r_a: f64,
    pub x_ad: Option<f64>,
    pub t_d0: f64,
    pub h: f64,
    pub d: f64,
    pub t_m: f64,
    pub t_e: f64,
    pub r: f64,
    pub k_m: f64,
    pub k_e: f64,
    pub k_c: f64,
    pub saturation: Option<SaturationFile>,
    pub limits: Option<LimitsFile>,
    pub p_m: f64,
    pub v_t: f64,
    pub delta0_printed_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SaturationFile {
    pub a: f64,
    pub b: f64,
    pub n: f64,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum OneOrMany {
    One(f64),
    Many(Vec<f64>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DisturbanceFile {
    pub d: OneOrMany,
    pub t_on: f64,
    pub t_off: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FaultFile {
    pub line: Option<String>,
    pub lambda: Option<f64>,
    pub bus: Option<String>,
    pub t_on: f64,
    pub t_open: f64,
    pub t_reclose: Option<f64>,
    /// `"open_line"` (breakers open the faulted line; the default for a line fault) or
    /// `"remove_fault"` (the fault extinguishes; the only choice for a bus fault).
    pub clear_by: Option<String>,
    /// The fault's impedance `r + jx` (p.u.); 0 (bolted) when not given.
    pub r: Option<f64>,
    pub x: Option<f64>,
    #[serde(default)]
    pub readings: Vec<String>,
}

/// `[[events]]`: at `t`, `trip` a line (it opens, no fault) or `reclose` a tripped one.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EventFile {
    pub t: f64,
    pub trip: Option<String>,
    pub reclose: Option<String>,
}

/// `[controller]`: the controllers a scenario runs and how their laws are evaluated.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ControllerFile {
    /// `"derived"`, `"printed94"`, `"droop"`, `"open_loop"`, in run order.
    pub run: Option<Vec<String>>,
    /// `"continuous"` or `"sampled"` (with `period`).
    pub evaluation: Option<String>,
    pub period: Option<f64>,
    /// Design file of the derived law, relative to the scenario file.
    pub design: Option<String>,
    /// `"exact"` or `"model_error"`.
    pub parameter_check: Option<String>,
    /// `[controller.voltage_loop]`: the slow voltage loop around the derived excitation law.
    pub voltage_loop: Option<VoltageLoopFile>,
    /// `[controller.frequency_reference]`: the frequency-following reference of the derived
    /// excitation laws.
    pub frequency_reference: Option<FrequencyReferenceFile>,
}

/// `[controller.frequency_reference]`: the reference's time constant `time_constant` (s).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FrequencyReferenceFile {
    pub time_constant: f64,
}

/// `[controller.voltage_loop]`: the voltage loop of time constant `time_constant`,
/// `|ζ| ≤ range_deg`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct VoltageLoopFile {
    /// Seconds.
    pub time_constant: f64,
    /// Degrees; 20 when not given.
    pub range_deg: Option<f64>,
    /// p.u. of voltage per p.u. of reactive power (system base); 0 when not given.
    pub reactive_droop: Option<f64>,
}

/// `[solver]`: tolerances of the integration and thresholds of the verdicts.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SolverFile {
    /// `"dopri5"` or `"dop853"`.
    pub method: Option<String>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub max_step: Option<f64>,
    pub max_steps_per_segment: Option<u32>,
    /// Accepted steps between stiffness tests; 0 switches the test off.
    pub stiffness_check_interval: Option<u32>,
    pub sync_loss_threshold_deg: Option<f64>,
    pub record_interval: Option<f64>,
    pub settle_band_deg: Option<f64>,
    pub settle_window: Option<f64>,
}
