//! Segment boundaries: every instant at which the right-hand side changes — topology
//! events, the disturbance switching, zero-order-hold samples — and the horizon.

use crate::control::{Evaluation, MachineControl};
use crate::scenario::{EventAction, Scenario, TimedEvent};

/// Which held input a sample refreshes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SampleKind {
    /// The field command `E_f`.
    Field,
    /// The valve command `P_c`.
    Valve,
}

/// Everything that happens at one boundary, in the order it is applied: topology events
/// first, then the samples (so a sample taken at a switching instant measures the network
/// after the switching).
#[derive(Debug, Clone, Default)]
pub(crate) struct Boundary {
    pub t: f64,
    pub events: Vec<EventAction>,
    pub samples: Vec<(usize, SampleKind)>,
}

enum Item {
    Event(EventAction),
    Sample(usize, SampleKind),
    Plain,
}

/// All boundaries in `(t_start, horizon]`, merged within `merge_tol`. Events exactly at
/// `t_start` are returned separately (they apply before the first segment).
pub(crate) fn boundaries(
    scenario: &Scenario,
    events: &[TimedEvent],
    controls: &[MachineControl],
    merge_tol: f64,
) -> (Vec<EventAction>, Vec<Boundary>) {
    let (t0, t_end) = (scenario.t_start, scenario.horizon);
    let mut items: Vec<(f64, Item)> = Vec::new();
    let mut initial = Vec::new();
    for e in events {
        if e.t <= t0 {
            initial.push(e.action);
        } else if e.t <= t_end {
            items.push((e.t, Item::Event(e.action)));
        }
    }
    let d = &scenario.disturbance;
    if !d.d.is_empty() {
        for t in std::iter::once(d.t_on).chain(d.t_off) {
            if t > t0 && t < t_end {
                items.push((t, Item::Plain));
            }
        }
    }
    for (i, c) in controls.iter().enumerate() {
        let (field, valve) = c.evaluations();
        for (eval, kind) in [(field, SampleKind::Field), (valve, SampleKind::Valve)] {
            if let Some(Evaluation::Sampled { period }) = eval {
                // t_k = t0 + k·period computed from k (no accumulated round-off).
                let mut k = 1u64;
                loop {
                    let t = t0 + k as f64 * period;
                    if t >= t_end - merge_tol {
                        break;
                    }
                    items.push((t, Item::Sample(i, kind)));
                    k += 1;
                }
            }
        }
    }
    items.push((t_end, Item::Plain));
    // Stable sort keeps simultaneous events in their scenario order.
    items.sort_by(|a, b| a.0.total_cmp(&b.0));

    let mut out: Vec<Boundary> = Vec::new();
    for (t, item) in items {
        let merge = out.last().is_some_and(|b| t - b.t <= merge_tol);
        if !merge {
            out.push(Boundary {
                t,
                ..Boundary::default()
            });
        }
        let b = out.last_mut().expect("a boundary was just pushed");
        // An event time wins over a nearby sample time: events are exact instants.
        if matches!(item, Item::Event(_)) && b.events.is_empty() {
            b.t = t;
        }
        match item {
            Item::Event(a) => b.events.push(a),
            Item::Sample(i, k) => {
                if !b.samples.contains(&(i, k)) {
                    b.samples.push((i, k));
                }
            }
            Item::Plain => {}
        }
    }
    // The last boundary is the horizon itself.
    if let Some(last) = out.last_mut()
        && (t_end - last.t).abs() <= merge_tol
    {
        last.t = t_end;
    }
    (initial, out)
}
