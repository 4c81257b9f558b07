//! Runtime of pgdsl.
extern crate self as pgdsl;

pub use pgdsl_macros::backstepping;

pub mod linalg;
pub mod riccati;
pub mod weighting;
