//! The tool's errors as Python exceptions: one small hierarchy under `pgdsl.PgdslError`,
//! each message the tool's own (file, line, field and value where it has them).
//!
//! - `InputError`: a file that cannot be read or is not what it should be, a bad option;
//! - `DesignError`: a design that cannot be made (bounds, Riccati, a machine the design
//!   cannot control, a design file that does not fit);
//! - `SimulationError`: a run that fails (solver, non-finite value, certificate).

use pyo3::exceptions::{PyException, PyKeyboardInterrupt};
use pyo3::{PyErr, create_exception};
use systems::analysis::AnalysisError;
use systems::analysis::screen::{MergeError, ScreenError};
use systems::cases::CaseError;
use systems::design_file::DesignFileError;
use systems::network_design::NetworkDesignError;

create_exception!(
    _pgdsl,
    PgdslError,
    PyException,
    "Every error of pgdsl; its message says what and where."
);
create_exception!(
    _pgdsl,
    InputError,
    PgdslError,
    "A file or an option the tool cannot use: the message names the file, line, field and value."
);
create_exception!(
    _pgdsl,
    DesignError,
    PgdslError,
    "A controller that cannot be designed (bounds, Riccati equation, controllability, a design that does not fit)."
);
create_exception!(
    _pgdsl,
    SimulationError,
    PgdslError,
    "A simulation that failed (solver, a non-finite value, the certificate along a run, the \
     linearization of a closed loop)."
);

/// The exception of an analysis error.
pub fn analysis(e: AnalysisError) -> PyErr {
    let message = e.to_string();
    match e {
        AnalysisError::Case(_) | AnalysisError::CctOption { .. } | AnalysisError::SamplingPeriod { .. } => {
            InputError::new_err(message)
        }
        AnalysisError::DesignFile(_) | AnalysisError::Controller { .. } => DesignError::new_err(message),
        AnalysisError::Simulation { .. }
        | AnalysisError::Certificate { .. }
        | AnalysisError::Linearization { .. } => SimulationError::new_err(message),
        AnalysisError::Interrupted { .. } => PyKeyboardInterrupt::new_err(message),
        AnalysisError::ThreadPool { .. } => PgdslError::new_err(message),
    }
}

pub fn case(e: CaseError) -> PyErr {
    InputError::new_err(e.to_string())
}

pub fn design_file(e: DesignFileError) -> PyErr {
    DesignError::new_err(e.to_string())
}

pub fn network_design(e: NetworkDesignError) -> PyErr {
    let message = e.to_string();
    match e {
        NetworkDesignError::Import(_)
        | NetworkDesignError::UnknownMachine { .. }
        | NetworkDesignError::ValveLag { .. }
        | NetworkDesignError::ValveLagMissing
        | NetworkDesignError::ValveLagUnused { .. } => InputError::new_err(message),
        _ => DesignError::new_err(message),
    }
}

pub fn import(e: systems::imported::ImportError) -> PyErr {
    InputError::new_err(e.to_string())
}

pub fn grid(e: grid::GridError) -> PyErr {
    InputError::new_err(e.to_string())
}

pub fn screen(e: ScreenError) -> PyErr {
    match e {
        ScreenError::Analysis(a) => analysis(a),
        other => InputError::new_err(other.to_string()),
    }
}

pub fn merge(e: MergeError) -> PyErr {
    InputError::new_err(e.to_string())
}

/// A bad argument of a binding (before anything is read).
pub fn usage(message: impl Into<String>) -> PyErr {
    InputError::new_err(message.into())
}
