//! Islands: which buses a circuit's trip cuts off from the rest of the network. A screening
//! does not study such a trip (a machine cut off has no synchronism to lose with the rest),
//! and a design's bounds do not cover it (`systems::network_design::bounds`).

use serde::{Deserialize, Serialize};

use super::{BusId, BusKind, LineId, Network};
use crate::MachineData;

/// What tripping a circuit cuts off: the buses on the far side of it from the main island
/// and the machines on them. Of the two islands the circuit joined, the main one has the
/// more infinite buses, then machines, then buses (then the lowest-numbered bus): with an
/// infinite bus the grid side, otherwise the side that carries most of the generation.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Islanding {
    pub cut_off: Vec<String>,
    pub machines: Vec<String>,
}

/// The buses cut off when circuit `tripped` opens (every other circuit in service), or
/// `None` when its two ends stay connected. Islands the intact network already has are not
/// the trip's doing and do not count.
pub fn islanding(network: &Network, machines: &[MachineData], tripped: LineId) -> Option<Islanding> {
    let line = network.line(tripped)?;
    let islands = islands(network, tripped);
    let of = |bus: BusId| islands.iter().position(|i| i.contains(&bus));
    let (a, b) = (of(line.from)?, of(line.to)?);
    if a == b {
        return None;
    }
    let key = |k: usize| {
        let island = &islands[k];
        let infinite = island
            .iter()
            .filter(|b| matches!(network.buses()[b.0].kind, BusKind::Infinite { .. }))
            .count();
        let on = machines.iter().filter(|m| island.contains(&m.bus)).count();
        // Islands are found from the lowest bus up, so the earlier index wins a tie.
        (infinite, on, island.len(), std::cmp::Reverse(k))
    };
    let cut_island = if key(a) >= key(b) { b } else { a };
    let mut cut = islands[cut_island].clone();
    cut.sort();
    Some(Islanding {
        cut_off: cut.iter().map(|b| network.buses()[b.0].name.clone()).collect(),
        machines: machines
            .iter()
            .filter(|m| cut.contains(&m.bus))
            .map(|m| m.name.clone())
            .collect(),
    })
}

/// The connected groups of buses with `tripped` open, each in search order from its lowest
/// bus, the groups ordered by their lowest bus.
fn islands(network: &Network, tripped: LineId) -> Vec<Vec<BusId>> {
    let n = network.buses().len();
    let mut neighbours = vec![Vec::new(); n];
    for (k, line) in network.lines().iter().enumerate() {
        if k != tripped.0 {
            neighbours[line.from.0].push(line.to.0);
            neighbours[line.to.0].push(line.from.0);
        }
    }
    let mut seen = vec![false; n];
    let mut islands = Vec::new();
    for start in 0..n {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        let mut island = vec![BusId(start)];
        let mut k = 0;
        while let Some(&bus) = island.get(k) {
            k += 1;
            for &other in &neighbours[bus.0] {
                if !seen[other] {
                    seen[other] = true;
                    island.push(BusId(other));
                }
            }
        }
        islands.push(island);
    }
    islands
}
