//! Errors of the case loader: every one names the file, the key and the problem.

use std::path::PathBuf;

use thiserror::Error;

use crate::design_file::DesignFileError;

#[derive(Debug, Error)]
pub enum CaseError {
    #[error("{}: cannot read: {source}", file.display())]
    Io { file: PathBuf, source: std::io::Error },
    /// Syntax errors, wrong types, missing required keys and unknown keys (the message of
    /// the TOML parser names the key and the line).
    #[error("{}: {source}", file.display())]
    Parse {
        file: PathBuf,
        source: Box<toml::de::Error>,
    },
    /// The design file named by `controller.design` (or the paper's) is not valid.
    #[error("{}: `controller.design`: {source}", file.display())]
    Design {
        file: PathBuf,
        source: Box<DesignFileError>,
    },
    /// A value that parses but makes no physical or referential sense.
    #[error("{}: `{key}`: {problem}", file.display())]
    Invalid {
        file: PathBuf,
        key: String,
        problem: String,
    },
}

impl CaseError {
    /// The offending key for [`CaseError::Invalid`].
    pub fn key(&self) -> Option<&str> {
        match self {
            CaseError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}
