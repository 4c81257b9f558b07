//! Why a design file was rejected: every error names the file, the key and the problem.

use super::*;
use crate::number::Num;

/// Why a design file was rejected. Every variant names the file; keys are paths such as
/// `machines[1].bounds.gamma1`.
#[derive(Debug, Error)]
pub enum DesignFileError {
    #[error("{}: cannot read: {source}", file.display())]
    Io { file: PathBuf, source: std::io::Error },
    /// TOML syntax errors and values of the wrong type (the parser's message shows the line).
    #[error("{}: {source}", file.display())]
    Syntax {
        file: PathBuf,
        source: Box<toml::de::Error>,
    },
    #[error("{}: unknown key `{key}`: {expected}", at(file, *line))]
    UnknownKey {
        file: PathBuf,
        key: String,
        line: Option<usize>,
        expected: String,
    },
    #[error("{}: missing key `{key}`{hint}", at(file, *line))]
    MissingKey {
        file: PathBuf,
        key: String,
        line: Option<usize>,
        hint: String,
    },
    #[error(
        "the paper designs no `{control_loop}` loop: it is the practical method's (docs/theory.md §9); name a design file written by `pgdsl design --network … --loop {control_loop}`"
    )]
    NoPaperDesign { control_loop: &'static str },
    #[error("{}: `control_loop`: unknown loop \"{name}\" (known loops: {known})", file.display())]
    UnknownLoop {
        file: PathBuf,
        name: String,
        known: String,
    },
    #[error(
        "{}: `{key}`: missing machine parameter `{column}` of machine `{machine}` (the {control_loop} loop needs {})",
        file.display(),
        needed.join(", ")
    )]
    MissingParameter {
        file: PathBuf,
        machine: String,
        key: String,
        column: &'static str,
        control_loop: &'static str,
        /// The Table-1 columns the loop reads.
        needed: &'static [&'static str],
    },
    #[error("{}: `{key}`: wrong length: has {got}, expected {expected} entries ({what})", file.display())]
    WrongLength {
        file: PathBuf,
        key: String,
        expected: usize,
        got: usize,
        what: String,
    },
    /// Negative, zero where a positive value is needed, or not finite.
    #[error("{}: `{key}`: must be {requirement}, got {}", file.display(), Num(*value))]
    OutOfRange {
        file: PathBuf,
        key: String,
        value: f64,
        requirement: &'static str,
    },
    #[error("{}: `{key}`: {problem}", file.display())]
    Invalid {
        file: PathBuf,
        key: String,
        problem: String,
    },
    /// The file is well formed but the synthesis rejects it (e.g. no stabilizing Riccati
    /// solution).
    #[error("{}: the design fails: {source}{machine}", file.display())]
    Design {
        file: PathBuf,
        source: Box<DesignError>,
        /// Which machine and keys the failure is about (` (subsystem 1 is machine …)`), or empty.
        machine: String,
    },
}

pub(super) fn at(file: &Path, line: Option<usize>) -> String {
    match line {
        Some(line) => format!("{}:{line}", file.display()),
        None => file.display().to_string(),
    }
}

impl DesignFileError {
    /// The offending key, where there is one.
    pub fn key(&self) -> Option<&str> {
        use DesignFileError::*;
        match self {
            UnknownKey { key, .. }
            | MissingKey { key, .. }
            | MissingParameter { key, .. }
            | WrongLength { key, .. }
            | OutOfRange { key, .. }
            | Invalid { key, .. } => Some(key),
            UnknownLoop { .. } => Some("control_loop"),
            Io { .. } | Syntax { .. } | Design { .. } | NoPaperDesign { .. } => None,
        }
    }
}
