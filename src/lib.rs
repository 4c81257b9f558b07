//! The pgdsl suite: figures, reports and the `pgdsl` command-line tool built on the
//! `pgdsl` runtime and the `systems` crate.

pub mod output;
pub mod plot;
pub mod report;
pub mod run_report;
pub mod scenario;
