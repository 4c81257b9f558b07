//! Connected components of the network and their angle references.

use crate::error::{GridError, Result};
use crate::model::BusKind;

/// Union-find over bus positions.
struct Dsu(Vec<usize>);

impl Dsu {
    fn find(&mut self, mut i: usize) -> usize {
        while self.0[i] != i {
            self.0[i] = self.0[self.0[i]];
            i = self.0[i];
        }
        i
    }
    fn join(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra] = rb;
        }
    }
}

/// Check that every connected component has a slack bus or a generator. A component with
/// generators but no slack gets one: its PV bus with the largest scheduled generation becomes
/// its angle reference (returned, by position). A component with neither is
/// [`GridError::Island`].
pub(crate) fn references(
    n: usize,
    edges: &[(usize, usize)],
    kinds: &[BusKind],
    scheduled_pg: &[f64],
    ids: &[usize],
) -> Result<Vec<usize>> {
    let mut dsu = Dsu((0..n).collect());
    for &(a, b) in edges {
        dsu.join(a, b);
    }
    let mut groups: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for i in 0..n {
        groups.entry(dsu.find(i)).or_default().push(i);
    }
    let mut promoted = Vec::new();
    let mut dead: Vec<usize> = Vec::new();
    for members in groups.values() {
        if members.iter().any(|&i| kinds[i] == BusKind::Slack) {
            continue;
        }
        let best = members
            .iter()
            .copied()
            .filter(|&i| kinds[i] == BusKind::Pv)
            .max_by(|&a, &b| scheduled_pg[a].total_cmp(&scheduled_pg[b]));
        match best {
            Some(i) => promoted.push(i),
            None => dead.extend(members.iter().map(|&i| ids[i])),
        }
    }
    if !dead.is_empty() {
        dead.sort_unstable();
        return Err(GridError::Island { buses: dead });
    }
    Ok(promoted)
}
