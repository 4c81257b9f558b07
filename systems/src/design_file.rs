//! Design files: machines (Table-1 style), bound constants and design constants, in TOML.
