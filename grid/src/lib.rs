//! Standard network data: MATPOWER/PSS/E import and the AC power flow.
//!
//! - [`matpower`], [`raw`]: MATPOWER `.m` and PSS/E `.raw` cases to a [`Network`] in per unit
//!   on the system base ([`model`]);
//! - [`dyr`]: the machine and governor records of a PSS/E `.dyr` file;
//! - [`machines`]: their reduction to the one-axis machine and the steam-valve loop on the
//!   system base;
//! - [`powerflow`]: Newton–Raphson AC power flow with a sparse Jacobian and sparse LU, and the
//!   loads as constant admittances at the solution;
//! - [`typical`]: typical one-axis machine data by rating, as `.dyr` text, for a network
//!   published without dynamic data;
//! - [`error`]: the one error type, [`GridError`].
//!
//! # Which readers, and why
//! The `.m` and `.raw` files are read with [powerio](https://docs.rs/powerio) (its
//! `powerio-tx` component, without the facade's distribution and SINCAL parts): it reads every
//! shipped case, revisions 32–35 of `.raw`, and keeps the PSS/E generator ids and ZSORCE in
//! its source metadata. Its `.dyr` reader (`parse_dyr`, 0.11) rejects a whole file on a record
//! it does not know, and the ANDES files end with their own `Toggle` event records, so
//! [`dyr`] is a tolerant reader of this crate's own that keeps the records it uses, counts the
//! others and reports them in one warning. The sparse LU is faer's.

pub mod dyr;
pub mod error;
pub mod machines;
pub mod matpower;
pub mod model;
pub mod powerflow;
pub mod raw;
pub mod typical;

mod convert;
mod import;

use std::path::Path;

pub use error::{GridError, Result};
pub use model::Network;

/// Read a network by its extension: `.m` (MATPOWER) or `.raw` (PSS/E).
pub fn read_network(path: impl AsRef<Path>) -> Result<Network> {
    let path = path.as_ref();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("m") => matpower::read_matpower(path),
        Some("raw") => raw::read_raw(path),
        _ => Err(GridError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}
