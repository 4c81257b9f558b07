//! `read_network`: a MATPOWER `.m` or PSS/E `.raw` network, its AC power flow, and with a
//! `.dyr` its machines and their models, as the import of `pgdsl design --network` and of
//! the scenarios reads them.

use std::path::PathBuf;

use pyo3::prelude::*;
use serde::Serialize;
use systems::imported::{ImportOptions, Imported, Islands, MachineModels};
use systems::plant::Generator;
use systems::plant::components::registry::Reading;

use crate::errors;

#[derive(Serialize)]
struct Bus {
    bus: usize,
    kind: String,
    vm: f64,
    va_deg: f64,
    p_pu: f64,
    q_pu: f64,
}

#[derive(Serialize)]
struct Machine<'a> {
    name: &'a str,
    bus: usize,
    id: &'a str,
    machine: &'static str,
    exciter: Option<&'static str>,
    stabilizer: Option<&'static str>,
    governor: Option<&'static str>,
    /// On the system base, as the plant uses them.
    h_s: f64,
    d_pu: f64,
    x_d_prime_pu: f64,
    r_a_pu: f64,
    p_g_pu: f64,
    q_g_pu: f64,
    v_t_pu: f64,
}

#[derive(Serialize)]
struct Report<'a> {
    network: &'a PathBuf,
    dynamics: Option<&'a PathBuf>,
    base_mva: f64,
    buses: Vec<Bus>,
    machines: Vec<Machine<'a>>,
    max_mismatch_pu: f64,
    iterations: usize,
    warnings: &'a [String],
}

fn islands(s: &str) -> PyResult<Islands> {
    Islands::parse(s).ok_or_else(|| errors::usage(format!("islands={s:?}: expected \"refuse\" or \"main\"")))
}

/// `BUS:ID` (`39:1`; `39` means id 1).
pub fn generator(s: &str) -> PyResult<(usize, String)> {
    let (bus, id) = s.split_once(':').unwrap_or((s, "1"));
    let bus = bus
        .trim()
        .parse()
        .map_err(|_| errors::usage(format!("infinite={s:?}: expected BUS:ID, e.g. \"39:1\"")))?;
    Ok((bus, id.trim().to_string()))
}

/// The JSON of a network: buses of the power flow, and with `dynamics` the machines.
#[pyfunction]
#[pyo3(signature = (network, dynamics=None, infinite=vec![], islands="refuse", frequency=60.0))]
pub fn read_network(
    py: Python<'_>,
    network: PathBuf,
    dynamics: Option<PathBuf>,
    infinite: Vec<String>,
    islands: &str,
    frequency: f64,
) -> PyResult<String> {
    let islands = self::islands(islands)?;
    let infinite = infinite
        .iter()
        .map(|g| generator(g))
        .collect::<PyResult<Vec<_>>>()?;
    py.detach(|| {
        let Some(dynamics) = &dynamics else {
            let data = grid::read_network(&network).map_err(errors::grid)?;
            let data = match islands {
                Islands::Refuse => data,
                Islands::Main => grid::islands::main_island(&data).0,
            };
            let flow =
                grid::powerflow::solve(&data, &grid::powerflow::Options::default()).map_err(errors::grid)?;
            let mut warnings = data.warnings.clone();
            warnings.extend(flow.warnings.iter().cloned());
            return json(&Report {
                network: &network,
                dynamics: None,
                base_mva: data.base_mva,
                buses: buses(&flow),
                machines: Vec::new(),
                max_mismatch_pu: flow.max_mismatch,
                iterations: flow.iterations,
                warnings: &warnings,
            });
        };
        let options = ImportOptions {
            frequency_hz: frequency,
            infinite,
            islands,
            ..ImportOptions::default()
        };
        let imported = Imported::load(&network, dynamics, &options).map_err(errors::import)?;
        let generators = imported
            .generators(MachineModels::Detailed, Reading::Psse)
            .map_err(errors::import)?;
        let machines = imported
            .plant
            .machines()
            .iter()
            .zip(imported.dynamic())
            .zip(&imported.terminals)
            .zip(&generators)
            .map(|(((data, m), terminal), g)| {
                let (machine, exciter, stabilizer, governor) = match g {
                    Generator::Standard(s) => (
                        s.machine().model(),
                        s.exciter().map(|e| e.model()),
                        s.stabilizer().map(|p| p.model()),
                        s.governor().map(|t| t.model()),
                    ),
                    Generator::Paper => ("paper", None, None, None),
                };
                Machine {
                    name: &data.name,
                    bus: m.bus,
                    id: m.id.trim(),
                    machine,
                    exciter,
                    stabilizer,
                    governor,
                    h_s: data.h,
                    d_pu: data.d,
                    x_d_prime_pu: data.x_d_prime,
                    r_a_pu: data.r_a,
                    p_g_pu: terminal.p_g,
                    q_g_pu: terminal.q_g,
                    v_t_pu: terminal.vm,
                }
            })
            .collect();
        json(&Report {
            network: &network,
            dynamics: Some(dynamics),
            base_mva: imported.data.base_mva,
            buses: buses(&imported.flow),
            machines,
            max_mismatch_pu: imported.flow.max_mismatch,
            iterations: imported.flow.iterations,
            warnings: &imported.warnings,
        })
    })
}

fn buses(flow: &grid::powerflow::PowerFlow) -> Vec<Bus> {
    flow.buses
        .iter()
        .map(|b| Bus {
            bus: b.id,
            kind: format!("{:?}", b.kind),
            vm: b.vm,
            va_deg: b.va_deg,
            p_pu: b.p,
            q_pu: b.q,
        })
        .collect()
}

/// Serializes a report (floats round-trip exactly: `serde_json`'s `float_roundtrip`).
pub fn json(value: &impl Serialize) -> PyResult<String> {
    serde_json::to_string(value)
        .map_err(|e| errors::PgdslError::new_err(format!("cannot encode the result: {e}")))
}
