//! `pgdsl._pgdsl`: the Rust extension of the `pgdsl` Python package. It wraps the tool's own
//! layers — the network import and power flow (`grid`, `systems::imported`), the network
//! design (`systems::network_design`), the scenarios' runs, CCTs, sweeps and screenings
//! (`systems::analysis`, `pgdsl_suite::scenario`) — and returns what they return as JSON
//! text and raw float64 columns; the package's Python layer (`python/pgdsl/__init__.py`)
//! turns them into pandas DataFrames. Nothing is computed here that the tool does not
//! compute the same way for the CLI.

mod design;
mod errors;
mod interrupt;
mod network;
mod scenario;

use pyo3::prelude::*;

#[pymodule]
fn _pgdsl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("PgdslError", py.get_type::<errors::PgdslError>())?;
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add("DesignError", py.get_type::<errors::DesignError>())?;
    m.add("SimulationError", py.get_type::<errors::SimulationError>())?;
    m.add_function(wrap_pyfunction!(network::read_network, m)?)?;
    m.add_function(wrap_pyfunction!(design::design_network_json, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::merge_shards, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::machine_columns, m)?)?;
    m.add_class::<scenario::Scenario>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
