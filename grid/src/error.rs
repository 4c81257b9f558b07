//! The one error type of the crate: import, dynamic-model reduction and power flow.

use std::path::PathBuf;

/// Everything reading a network or solving its power flow can fail with.
#[derive(Debug, thiserror::Error)]
pub enum GridError {
    /// The file cannot be read at all.
    #[error("{}: cannot read: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    /// A malformed value on a given line of an input file.
    #[error("{}:{line}: field {field}: {message}", file.display())]
    Parse {
        file: PathBuf,
        /// 1-based line number.
        line: usize,
        /// The name of the field as the format's documentation spells it (`PG`, `H`, `X'd` …).
        field: String,
        message: String,
    },
    /// A file the underlying reader rejected as a whole, with no single line to name.
    #[error("{}: {message}", file.display())]
    Import { file: PathBuf, message: String },
    /// The file extension names no format this crate reads.
    #[error("{}: unknown network format (expected .m or .raw)", path.display())]
    UnknownFormat { path: PathBuf },
    /// An element whose data make no physical sense (`x'_d ≤ 0`, `H ≤ 0`, MBASE ≤ 0 …).
    #[error("{element}: {field} = {value} must be positive")]
    NonPositive {
        /// E.g. `generator at bus 30 id "1" (GENROU)`.
        element: String,
        field: &'static str,
        value: f64,
    },
    /// An in-service generator without a machine model in the `.dyr` data.
    #[error(
        "generator at bus {bus} id {id:?} has no machine record in the dynamic data (mark it an infinite bus if it is one)"
    )]
    MissingDynamics { bus: usize, id: String },
    /// A branch, load, shunt or generator names a bus the network does not have.
    #[error("{element} names bus {bus}, which the network does not have")]
    UnknownBus { element: String, bus: usize },
    /// The network holds a construct the power flow does not model.
    #[error("{0}")]
    Unsupported(String),
    /// Buses with no path to the slack bus or to a generator.
    #[error("island without slack or generator: bus{} {}", if buses.len() == 1 { "" } else { "es" }, list(buses))]
    Island { buses: Vec<usize> },
    /// Newton–Raphson did not reach the tolerance.
    #[error(
        "power flow diverged after {iterations} iterations: largest mismatch {mismatch:.3e} p.u. at bus {bus}"
    )]
    Diverged {
        iterations: usize,
        /// Largest absolute P or Q mismatch (p.u.) at the last iterate.
        mismatch: f64,
        /// The bus where it occurs.
        bus: usize,
    },
    /// The Jacobian could not be factorised (a singular or non-finite system).
    #[error("power flow: the Jacobian is singular at iteration {iteration}")]
    SingularJacobian { iteration: usize },
}

fn list(buses: &[usize]) -> String {
    const SHOWN: usize = 20;
    let mut s: Vec<String> = buses.iter().take(SHOWN).map(ToString::to_string).collect();
    if buses.len() > SHOWN {
        s.push(format!("… ({} in all)", buses.len()));
    }
    s.join(", ")
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, GridError>;
