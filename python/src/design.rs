//! `design_network`: the decentralized design of every machine of a network, as `pgdsl design
//! --network … --dynamics …` makes it (`systems::network_design::design_network`), with its
//! report and its design file.

use std::path::PathBuf;

use pgdsl_suite::report::DesignReport;
use pyo3::prelude::*;
use serde::Serialize;
use systems::design_file::{loop_from_name, loop_names};
use systems::imported::{ImportOptions, Imported, Islands};
use systems::network_design::bounds::{BoundAssumptions, EqMax, Exchange, Topologies};
use systems::network_design::{
    DesignedMachine, Excluded, Method, NetworkDesignError, NetworkDesignOptions, design_network,
};

use crate::errors;
use crate::network::{generator, json};

#[derive(Serialize)]
struct Report<'a> {
    network: &'a PathBuf,
    dynamics: &'a PathBuf,
    assumptions: &'a BoundAssumptions,
    machines: &'a [DesignedMachine],
    excluded: &'a [Excluded],
    design: &'a DesignReport,
    warnings: &'a [String],
}

/// The design's report (JSON) and its design file (TOML text).
#[pyfunction]
#[pyo3(signature = (
    network, dynamics, infinite=vec![], control_loop="excitation", machines=None,
    frequency=60.0, islands="refuse", topologies=None, e_q_max_factor=1.2,
    field_ceiling=5.0, t_d0_uncertainty=0.1, method="paper", mu=None, valve_lag=None,
))]
#[allow(clippy::too_many_arguments)]
pub fn design_network_json(
    py: Python<'_>,
    network: PathBuf,
    dynamics: PathBuf,
    infinite: Vec<String>,
    control_loop: &str,
    machines: Option<Vec<String>>,
    frequency: f64,
    islands: &str,
    topologies: Option<&str>,
    e_q_max_factor: f64,
    field_ceiling: f64,
    t_d0_uncertainty: f64,
    method: &str,
    mu: Option<f64>,
    valve_lag: Option<f64>,
) -> PyResult<(String, String)> {
    let method_parsed = match (method, mu) {
        ("paper", None) => Method::Paper,
        ("practical", mu_l2) => Method::Practical { mu_l2 },
        ("paper", Some(_)) => {
            return Err(errors::usage(
                "mu sets the L2 level of method=\"practical\"; the paper's method takes its constants as given",
            ));
        }
        (other, _) => {
            return Err(errors::usage(format!(
                "method={other:?}: expected \"paper\" or \"practical\""
            )));
        }
    };
    let topologies = topologies.unwrap_or(method_parsed.default_topologies().name());
    let loop_name = control_loop;
    let control_loop = loop_from_name(control_loop)
        .ok_or_else(|| errors::usage(format!("loop={control_loop:?}: expected {}", loop_names())))?;
    let islands_parsed = Islands::parse(islands)
        .ok_or_else(|| errors::usage(format!("islands={islands:?}: expected \"refuse\" or \"main\"")))?;
    let topologies_parsed = Topologies::from_name(topologies).ok_or_else(|| {
        let names: Vec<&str> = Topologies::ALL.iter().map(|t| t.name()).collect();
        errors::usage(format!(
            "topologies={topologies:?}: expected one of {}",
            names.join(", ")
        ))
    })?;
    let infinite_parsed = infinite
        .iter()
        .map(|g| generator(g))
        .collect::<PyResult<Vec<_>>>()?;
    let command = format!(
        "pgdsl.design({:?}, {:?}, infinite={infinite:?}, loop={:?}{}, topologies={topologies:?}, e_q_max_factor={e_q_max_factor}, field_ceiling={field_ceiling}, t_d0_uncertainty={t_d0_uncertainty}, method={method:?}{}{})",
        network.display().to_string(),
        dynamics.display().to_string(),
        loop_name,
        machines
            .as_ref()
            .map_or_else(String::new, |m| format!(", machines={m:?}")),
        mu.map_or_else(String::new, |m| format!(", mu={m}")),
        valve_lag.map_or_else(String::new, |t| format!(", valve_lag={t}")),
    );
    py.detach(|| {
        let import = ImportOptions {
            frequency_hz: frequency,
            infinite: infinite_parsed,
            islands: islands_parsed,
            ..ImportOptions::default()
        };
        let imported = Imported::load(&network, &dynamics, &import)
            .map_err(NetworkDesignError::from)
            .map_err(errors::network_design)?;
        let options = NetworkDesignOptions {
            control_loop,
            assumptions: BoundAssumptions {
                exchange: Exchange::Network {
                    e_q_max: EqMax::OperatingPointTimes(e_q_max_factor),
                    topologies: topologies_parsed,
                },
                field_ceiling,
                t_d0_uncertainty,
                own_speed: method_parsed.own_speed(control_loop),
            },
            constants: None,
            machines,
            method: method_parsed,
            valve_lag,
        };
        let design = design_network(&imported, &options).map_err(errors::network_design)?;
        let report = DesignReport::new(&design.file).map_err(errors::design_file)?;
        let text = design.file.to_toml(&design.header(&command));
        let json = json(&Report {
            network: &network,
            dynamics: &dynamics,
            assumptions: &design.assumptions,
            machines: &design.machines,
            excluded: &design.excluded,
            design: &report,
            warnings: &imported.warnings,
        })?;
        Ok((json, text))
    })
}
