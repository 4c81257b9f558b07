//! The report of one simulated run: its verdict, its run-level metrics and each machine's,
//! as `pgdsl simulate --json` prints them and the Python bindings return them.

use std::path::Path;

use serde::Serialize;
use systems::analysis::{CertificateSummary, Run};
use systems::cases::{Case, ControllerKind, LineReading};
use systems::plant::{LossOfSynchronism, MachineMetrics, OperatingPoint};

/// One machine's metrics in a run, with its name and steady angle.
#[derive(Debug, Serialize)]
pub struct MachineReport<'a> {
    pub name: &'a str,
    pub delta0_deg: f64,
    #[serde(flatten)]
    pub metrics: &'a MachineMetrics,
}

/// One run: what it was, how it ended, its machines' metrics and (if asked) its certificate.
#[derive(Debug, Serialize)]
pub struct RunReport<'a> {
    pub reading: LineReading,
    pub controller: ControllerKind,
    pub label: String,
    pub stable: bool,
    pub settled: bool,
    pub lost_synchronism: Option<LossOfSynchronism>,
    pub settling_time_s: Option<f64>,
    pub t_final_s: f64,
    pub wall_time_s: f64,
    /// The run's CSV trace, where one was written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub csv: Option<&'a Path>,
    pub machines: Vec<MachineReport<'a>>,
    pub certificate: Option<&'a CertificateSummary>,
}

impl<'a> RunReport<'a> {
    /// The report of `run` of `case` from the operating point `op`.
    pub fn new(
        case: &'a Case,
        run: &'a Run,
        op: &'a OperatingPoint,
        certificate: Option<&'a CertificateSummary>,
        csv: Option<&'a Path>,
    ) -> Self {
        let m = &run.metrics;
        RunReport {
            reading: run.reading,
            controller: run.controller,
            label: label(case, run.controller),
            stable: m.stable,
            settled: m.settled,
            lost_synchronism: m.lost_synchronism,
            settling_time_s: m.settling_time.filter(|_| m.settled),
            t_final_s: m.t_final,
            wall_time_s: run.wall_time_s,
            csv,
            machines: case
                .machines
                .iter()
                .zip(&m.machines)
                .zip(delta0_deg(op))
                .map(|((data, metrics), delta0_deg)| MachineReport {
                    name: &data.name,
                    delta0_deg,
                    metrics,
                })
                .collect(),
            certificate,
        }
    }
}

/// Each machine's steady angle `δ_i0` (degrees).
pub fn delta0_deg(op: &OperatingPoint) -> impl Iterator<Item = f64> + '_ {
    op.machines.iter().map(|m| m.delta0.to_degrees())
}

/// The legend label of a controller on a case.
pub fn label(case: &Case, kind: ControllerKind) -> String {
    kind.label(case.control_loop, case.controller.evaluation)
}

/// The verdict, naming a lost machine of an imported network by its name (`lost 31_1 …`).
pub fn verdict(case: &Case, run: &Run) -> String {
    if case.imported.is_some() {
        run.metrics.verdict_naming(|k| case.machines[k].name.clone())
    } else {
        run.metrics.verdict()
    }
}
