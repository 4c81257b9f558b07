//! MATPOWER `.m` case files (`mpc.bus`, `mpc.gen`, `mpc.branch`), read with powerio.
//!
//! Read: bus type, `Pd`, `Qd`, `Gs`, `Bs`, `Vm`, `Va`, `baseKV`; generator `Pg`, `Qg`,
//! `Qmax`, `Qmin`, `Vg`, `mBase`, status; branch `r`, `x`, `b`, `ratio`, `angle`, status.
//! A branch with `ratio = 0` and `angle = 0` is a line, any other a transformer. Generators
//! get ids `"1"`, `"2"` … in file order on their bus. Costs, ratings and limits other than
//! the generators' Q limits are not used.

use std::path::Path;

use crate::convert::Flavor;
use crate::error::Result;
use crate::model::Network;

/// Read a MATPOWER case file.
pub fn read_matpower(path: impl AsRef<Path>) -> Result<Network> {
    crate::import::read(path.as_ref(), Flavor::Matpower)
}

/// MATPOWER's column names (CASEFORMAT).
fn columns(table: &str) -> &'static [&'static str] {
    match table {
        "bus" => &[
            "bus_i", "type", "Pd", "Qd", "Gs", "Bs", "area", "Vm", "Va", "baseKV", "zone", "Vmax", "Vmin",
            "lam_P", "lam_Q", "mu_Vmax", "mu_Vmin",
        ],
        "gen" => &[
            "bus", "Pg", "Qg", "Qmax", "Qmin", "Vg", "mBase", "status", "Pmax", "Pmin", "Pc1", "Pc2",
            "Qc1min", "Qc1max", "Qc2min", "Qc2max", "ramp_agc", "ramp_10", "ramp_30", "ramp_q", "apf",
        ],
        "branch" => &[
            "fbus", "tbus", "r", "x", "b", "rateA", "rateB", "rateC", "ratio", "angle", "status", "angmin",
            "angmax",
        ],
        "gencost" => &["model", "startup", "shutdown", "n"],
        _ => &[],
    }
}

/// The column and a short message for powerio's "could not parse `bus` row 4 value `abc`"
/// on line `line` of `text`, as `(line, field, message)`.
pub(crate) fn locate(text: &str, line: usize, message: &str) -> Option<(usize, String, String)> {
    let table = crate::import::quoted(message, "parse", '`', '`')?;
    let value = crate::import::quoted(message, "value", '`', '`')?;
    let row = text.lines().nth(line.checked_sub(1)?)?;
    let column = row
        .split(|c: char| c.is_whitespace() || c == ';' || c == ',')
        .filter(|t| !t.is_empty())
        .position(|t| t == value)?;
    let field = columns(table)
        .get(column)
        .map_or_else(|| format!("column {}", column + 1), |c| (*c).to_string());
    Some((line, field, format!("mpc.{table}: {value:?} is not a number")))
}
