//! The call into powerio shared by the MATPOWER and PSS/E `.raw` readers, and the mapping of
//! its failures to [`GridError`] with file, line and field.

use std::path::Path;

use powerio_core::Source;

use crate::convert::{self, Flavor};
use crate::error::{GridError, Result};
use crate::model::Network;

/// Read `path` with powerio and convert it.
pub(crate) fn read(path: &Path, flavor: Flavor) -> Result<Network> {
    let text = std::fs::read(path).map_err(|source| GridError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let source = Source::open(path).map_err(|e| GridError::Import {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let module = powerio_tx::parse(source).map_err(|e| failure(&e, path, &text, flavor))?;
    convert::network(module.value(), flavor, path)
}

/// powerio's failure as a [`GridError::Parse`] when it locates the record (byte span → line)
/// and names a field, else as [`GridError::Import`].
fn failure(e: &powerio_core::Error, path: &Path, text: &[u8], flavor: Flavor) -> GridError {
    let diagnostic = e
        .diagnostics()
        .iter()
        .find(|d| d.severity() == powerio_core::DiagnosticSeverity::Error)
        .or_else(|| e.diagnostics().first());
    let message = diagnostic.map_or_else(|| e.to_string(), |d| d.message().to_string());
    let line = diagnostic
        .and_then(|d| d.spans().first())
        .map(|s| line_of(text, s.byte_start()));
    let Some(line) = line else {
        return GridError::Import {
            file: path.to_path_buf(),
            message: message.trim().to_string(),
        };
    };
    let text = String::from_utf8_lossy(text);
    let located = match flavor {
        Flavor::Matpower => crate::matpower::locate(&text, line, &message),
        Flavor::Psse => crate::raw::locate(&text, line, &message),
    };
    let (line, field, message) =
        located.unwrap_or_else(|| (line, "record".into(), message.trim().to_string()));
    GridError::Parse {
        file: path.to_path_buf(),
        line,
        field,
        message,
    }
}

/// 1-based line of a byte offset.
fn line_of(text: &[u8], offset: u64) -> usize {
    let end = usize::try_from(offset).unwrap_or(usize::MAX).min(text.len());
    text[..end].iter().filter(|&&b| b == b'\n').count() + 1
}

/// The text between the first pair of `open`/`close` after `after` in `message`.
pub(crate) fn quoted<'a>(message: &'a str, after: &str, open: char, close: char) -> Option<&'a str> {
    let rest = &message[message.find(after)? + after.len()..];
    let start = rest.find(open)? + open.len_utf8();
    let end = rest[start..].find(close)? + start;
    Some(&rest[start..end])
}
