//! Transient-stability analysis: critical clearing times and parameter sweeps.
