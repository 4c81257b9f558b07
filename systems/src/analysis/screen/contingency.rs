//! The contingency list of a screening — every circuit (line or transformer) of the network,
//! a bolted fault at its `from` end (λ = 0), then at its `to` end (λ = 1), cleared by opening
//! that circuit — the `--lines` selection, and the checks made before any simulation: does
//! tripping the circuit island the network, and is the faulted end an infinite bus.

use serde::{Deserialize, Serialize};

use crate::plant::{BusKind, LineId, Network};

/// The end of a circuit the fault sits at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum End {
    /// The `from` bus: λ = 0.
    From,
    /// The `to` bus: λ = 1.
    To,
}

impl End {
    pub fn name(self) -> &'static str {
        match self {
            End::From => "from",
            End::To => "to",
        }
    }

    /// The fault location λ along the circuit from its `from` bus.
    pub fn lambda(self) -> f64 {
        match self {
            End::From => 0.0,
            End::To => 1.0,
        }
    }
}

/// One contingency: a three-phase fault at one end of a circuit, cleared by opening it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Contingency {
    /// Position in the contingency list (0-based): the order of every output.
    pub index: usize,
    /// The circuit's name (`16-17`, `16-17#2`).
    pub line: String,
    pub end: End,
    /// The name of the faulted bus.
    pub bus: String,
}

/// Why a `--lines` selection selects nothing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnmatchedPattern {
    pub pattern: String,
    /// A few of the network's circuit names, to show what names look like.
    pub examples: Vec<String>,
}

/// The circuits a selection names, in network order: each comma-separated item is a circuit
/// name or a pattern where `*` stands for any run of characters (`16-*`, `*#2`); `None`
/// selects every circuit. An item that matches no circuit is an error.
pub fn select_lines(network: &Network, selection: Option<&str>) -> Result<Vec<LineId>, UnmatchedPattern> {
    let lines = network.lines();
    let Some(selection) = selection else {
        return Ok((0..lines.len()).map(LineId).collect());
    };
    let patterns: Vec<&str> = selection
        .split(',')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .collect();
    if let Some(unmatched) = patterns.iter().find(|p| !lines.iter().any(|l| glob(p, &l.name))) {
        return Err(UnmatchedPattern {
            pattern: unmatched.to_string(),
            examples: lines.iter().take(8).map(|l| l.name.clone()).collect(),
        });
    }
    Ok(lines
        .iter()
        .enumerate()
        .filter(|(_, l)| patterns.iter().any(|p| glob(p, &l.name)))
        .map(|(k, _)| LineId(k))
        .collect())
}

/// `pattern` matches all of `name`, `*` matching any run of characters (none included).
fn glob(pattern: &str, name: &str) -> bool {
    let mut parts = pattern.split('*');
    let first = parts.next().unwrap_or("");
    let Some(mut rest) = name.strip_prefix(first) else {
        return false;
    };
    let parts: Vec<&str> = parts.collect();
    let Some((last, middle)) = parts.split_last() else {
        // No `*`: the pattern is the name.
        return rest.is_empty();
    };
    for part in middle {
        match rest.find(part) {
            Some(at) => rest = &rest[at + part.len()..],
            None => return false,
        }
    }
    rest.len() >= last.len() && rest.ends_with(last)
}

/// Both ends of every circuit of `lines`, in that order, numbered from 0.
pub fn contingencies(network: &Network, lines: &[LineId]) -> Vec<Contingency> {
    let ends = lines.iter().flat_map(|&id| {
        let line = &network.lines()[id.0];
        [(End::From, line.from), (End::To, line.to)].map(|(end, bus)| (line.name.clone(), end, bus))
    });
    ends.enumerate()
        .map(|(index, (line, end, bus))| Contingency {
            index,
            line,
            end,
            bus: network.buses()[bus.0].name.clone(),
        })
        .collect()
}

/// Whether the faulted end of `c` is an infinite bus (a bolted fault there would short an
/// ideal source: not modelled).
pub fn at_infinite_bus(network: &Network, c: &Contingency) -> bool {
    network
        .bus_id(&c.bus)
        .and_then(|b| network.bus(b))
        .is_some_and(|b| matches!(b.kind, BusKind::Infinite { .. }))
}

#[cfg(test)]
mod tests {
    use super::glob;

    #[test]
    fn glob_matches_whole_names() {
        assert!(glob("16-17", "16-17"));
        assert!(!glob("16-17", "16-17#2"));
        assert!(glob("16-*", "16-17"));
        assert!(glob("*#2", "16-17#2"));
        assert!(!glob("*#2", "16-17"));
        assert!(glob("*", ""));
        assert!(glob("1*-*7", "16-17"));
        assert!(!glob("1*-*8", "16-17"));
        // The last part must not reuse characters a middle part consumed.
        assert!(!glob("*ab*ab", "ab"));
    }
}
