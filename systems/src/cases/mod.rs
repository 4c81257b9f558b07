//! The paper's test cases 1–5 (Section 5) as data: a typed loader for the TOML files in
//! `data/cases/`, and the conversion of a case into a [`Plant`](crate::plant::Plant) and a
//! [`Scenario`](crate::plant::Scenario) for either reading of the faulted line.

mod case;
mod error;
mod file;
mod load;
pub mod paper;

pub use case::{Case, ControlLoop, FaultPlace, FaultSequence, LineReading, Study};
pub use error::CaseError;

use std::path::PathBuf;

/// `data/cases/` of the repository.
pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data/cases")
}

/// Path of the paper's case `k` (1–5).
pub fn paper_case_path(k: usize) -> PathBuf {
    data_dir().join(format!("case{k}.toml"))
}

/// Loads the paper's case `k` (1–5).
pub fn paper_case(k: usize) -> Result<Case, CaseError> {
    Case::load(paper_case_path(k))
}
