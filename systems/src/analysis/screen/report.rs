//! The outputs of a [`Screening`]: the closed − open loop margin, the severity ranking, the
//! CSV (list order, full precision) and the command line's table (ranked).

use std::io::{self, Write};

use super::{AtScenario, ControllerCct, Outcome, Row, Screening, Status};
use crate::cases::ControllerKind;
use crate::number::Num;

impl Screening {
    /// The controller compared with the open loop: the first of the list that is not
    /// `open_loop`, and the open loop's position; `None` unless both run.
    fn compared(&self) -> Option<(usize, usize)> {
        let c = &self.identity.controllers;
        Some((
            c.iter().position(|n| n != ControllerKind::OpenLoop.name())?,
            c.iter().position(|n| n == ControllerKind::OpenLoop.name())?,
        ))
    }

    /// Closed − open loop CCT (s) of a row, where both searches found one.
    pub fn margin(&self, row: &Row) -> Option<f64> {
        let (closed, open) = self.compared()?;
        let cct = |k| {
            row.controller(k)
                .filter(|c| c.status == Status::Found)
                .and_then(|c| c.cct)
        };
        Some(cct(closed)? - cct(open)?)
    }

    /// Whether the table and CSV have a margin column.
    pub fn has_margin(&self) -> bool {
        self.compared().is_some()
    }

    /// The rows, most severe first by the first controller of the list: unstable without
    /// fault, then by CCT, then at the upper bound, then failed searches, then the
    /// contingencies that could not be studied; ties in list order.
    pub fn ranked(&self) -> Vec<&Row> {
        let key = |r: &Row| match r.controller(0) {
            Some(c) => match c.status {
                Status::UnstableWithoutFault => (0, 0.0),
                Status::Found => (1, c.cct.unwrap_or(f64::INFINITY)),
                Status::AtLeastUpper => (2, c.cct.unwrap_or(f64::INFINITY)),
                Status::Failed => (3, 0.0),
            },
            None => (4, 0.0),
        };
        let mut rows: Vec<&Row> = self.rows.iter().collect();
        rows.sort_by(|a, b| {
            let (ka, kb) = (key(a), key(b));
            ka.0.cmp(&kb.0)
                .then(ka.1.total_cmp(&kb.1))
                .then(a.contingency.index.cmp(&b.contingency.index))
        });
        rows
    }

    /// One row per contingency, in list order:
    /// `index,line,end,bus,outcome,<c>_status,<c>_cct_s,<c>_unstable_from_s,<c>_settled,
    /// <c>_settling_s,…,margin_s,note` (the margin column when a closed loop and the open loop
    /// both run; `<c>_settled` is `true`, `false` or `lost` at the scenario's own fault
    /// duration). Floats are written in full (shortest round-trip) precision; empty where not
    /// applicable.
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        let mut header = ["index", "line", "end", "bus", "outcome"].join(",");
        for c in &self.identity.controllers {
            header += &format!(",{c}_status,{c}_cct_s,{c}_unstable_from_s,{c}_settled,{c}_settling_s");
        }
        if self.has_margin() {
            header += ",margin_s";
        }
        writeln!(w, "{header},note")?;
        let opt = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
        for row in &self.rows {
            let c = &row.contingency;
            let outcome = match &row.outcome {
                Outcome::Studied { .. } => "studied",
                Outcome::Islanding(_) => "islanding",
                Outcome::InfiniteBus => "infinite_bus",
            };
            let mut line = format!(
                "{},{},{},{},{outcome}",
                c.index,
                csv_field(&c.line),
                c.end.name(),
                csv_field(&c.bus)
            );
            for k in 0..self.identity.controllers.len() {
                match row.controller(k) {
                    Some(r) => {
                        let settled = r.at_scenario.as_ref().map_or("", settled_name);
                        let settling = r.at_scenario.and_then(|a| a.settling_time);
                        line += &format!(
                            ",{},{},{},{settled},{}",
                            r.status.name(),
                            opt(r.cct),
                            opt(r.unstable_from),
                            opt(settling)
                        );
                    }
                    None => line += ",,,,,",
                }
            }
            if self.has_margin() {
                line += &format!(",{}", opt(self.margin(row)));
            }
            writeln!(w, "{line},{}", csv_field(&row.note()))?;
        }
        Ok(())
    }

    /// The table of the command line, ranked ([`Screening::ranked`]): per contingency the
    /// circuit, the faulted bus, each controller's CCT (s; `>=` at the upper bound, `none`
    /// unstable without fault, `failed`, `-` not studied), each controller's settling time at
    /// the scenario's own fault duration (s; `unsettled`, `lost`), the margin and the note.
    pub fn write_table<W: Write>(&self, mut w: W) -> io::Result<()> {
        let controllers = &self.identity.controllers;
        let mut header = format!("{:>4} {:<14} {:<4} {:<8}", "rank", "circuit", "end", "bus");
        for c in controllers {
            header += &format!(" {:>12}", format!("{c} s"));
        }
        let settle_width: Vec<usize> = controllers.iter().map(|c| c.chars().count() + 7).collect();
        for (c, w) in controllers.iter().zip(&settle_width) {
            header += &format!(" {:>w$}", format!("{c} settle"));
        }
        if self.has_margin() {
            header += &format!(" {:>9}", "margin s");
        }
        writeln!(w, "{header}  note")?;
        for (rank, row) in self.ranked().into_iter().enumerate() {
            let c = &row.contingency;
            let mut line = format!("{:>4} {:<14} {:<4} {:<8}", rank + 1, c.line, c.end.name(), c.bus);
            for k in 0..controllers.len() {
                line += &format!(" {:>12}", cell(row.controller(k)));
            }
            for (k, w) in settle_width.iter().enumerate() {
                line += &format!(" {:>w$}", settle_cell(row.controller(k)));
            }
            if self.has_margin() {
                let m = self
                    .margin(row)
                    .map_or_else(|| "-".into(), |m| format!("{m:+.4}"));
                line += &format!(" {m:>9}");
            }
            let note = row.note();
            if note.is_empty() {
                writeln!(w, "{line}")?;
            } else {
                writeln!(w, "{line}  {note}")?;
            }
        }
        Ok(())
    }

    /// What the table says in a few lines: per controller the median CCT and the median
    /// settling time at the scenario's own fault duration over the studied contingencies,
    /// then the first controller against each other one, contingency by contingency.
    ///
    /// A CCT at the upper bound counts as the bound (so a median is a lower bound when it
    /// reaches it), unstable without fault as 0; a run that did not settle or was lost
    /// counts as an infinite settling time, so the median settling time is finite only
    /// when more than half the runs settled. Failed searches are left out, and counted.
    pub fn comparison(&self) -> Vec<String> {
        let names = &self.identity.controllers;
        let column =
            |k: usize| -> Vec<&ControllerCct> { self.rows.iter().filter_map(|r| r.controller(k)).collect() };
        let mut lines = Vec::new();
        for (k, name) in names.iter().enumerate() {
            let all = column(k);
            let failed = all.iter().filter(|c| c.status == Status::Failed).count();
            let mut ccts: Vec<f64> = all.iter().filter_map(|c| comparable_cct(c)).collect();
            let mut settling: Vec<f64> = all
                .iter()
                .filter_map(|c| c.at_scenario.map(|a| a.settling_or_infinity()))
                .collect();
            let settled = settling.iter().filter(|t| t.is_finite()).count();
            let lost = all
                .iter()
                .filter(|c| c.at_scenario.is_some_and(|a| !a.stable))
                .count();
            let fmt = |v: Option<f64>| match v {
                Some(v) if v.is_finite() => format!("{v:.3} s"),
                Some(_) => "none (half or more did not settle)".into(),
                None => "-".into(),
            };
            let mut line = format!(
                "{name}: median CCT {} (min {}) over {}; at the scenario's fault duration {settled} settled, {} unsettled, {lost} lost, median settling time {}",
                fmt(median(&mut ccts)),
                fmt(ccts.first().copied()),
                ccts.len(),
                settling.len() - settled - lost,
                fmt(median(&mut settling)),
            );
            if failed > 0 {
                line += &format!("; {failed} failed");
            }
            let without = all
                .iter()
                .filter(|c| c.status != Status::Failed && c.at_scenario.is_none())
                .count();
            if without > 0 {
                line += &format!("; {without} without a run at the scenario's duration (the note says why)");
            }
            lines.push(line);
        }
        for k in 1..names.len() {
            let (mut both, mut cct_at_least, mut settles_no_later, mut both_settled) = (0, 0, 0, 0);
            for row in &self.rows {
                let (Some(a), Some(b)) = (row.controller(0), row.controller(k)) else {
                    continue;
                };
                if let (Some(x), Some(y)) = (comparable_cct(a), comparable_cct(b)) {
                    both += 1;
                    cct_at_least += usize::from(x >= y);
                }
                if let (Some(x), Some(y)) = (a.at_scenario, b.at_scenario) {
                    both_settled += 1;
                    settles_no_later += usize::from(x.settling_or_infinity() <= y.settling_or_infinity());
                }
            }
            lines.push(format!(
                "{} against {}: CCT at least as long on {cct_at_least} of {both} contingencies; settles no later on {settles_no_later} of {both_settled}",
                names[0], names[k]
            ));
        }
        lines
    }

    /// `n studied, k islanding, …`: the count of each outcome.
    pub fn summary(&self) -> String {
        let count = |f: fn(&Outcome) -> bool| self.rows.iter().filter(|r| f(&r.outcome)).count();
        format!(
            "{} contingencies: {} studied, {} islanding, {} at an infinite bus",
            self.rows.len(),
            count(|o| matches!(o, Outcome::Studied { .. })),
            count(|o| matches!(o, Outcome::Islanding(_))),
            count(|o| matches!(o, Outcome::InfiniteBus)),
        )
    }
}

/// A settling-time cell: seconds to 2 decimals, or how the run at the scenario's fault
/// duration ended.
fn settle_cell(c: Option<&ControllerCct>) -> String {
    match c.and_then(|c| c.at_scenario) {
        None => "-".into(),
        Some(a) if !a.stable => "lost".into(),
        Some(a) => match (a.settled, a.settling_time) {
            (true, Some(t)) => format!("{t:.2}"),
            _ => "unsettled".into(),
        },
    }
}

/// The CSV's `<c>_settled`: `true`, `false` (held, unsettled) or `lost`.
fn settled_name(a: &AtScenario) -> &'static str {
    match (a.stable, a.settled) {
        (false, _) => "lost",
        (true, true) => "true",
        (true, false) => "false",
    }
}

/// A table cell: the CCT to 4 decimals, or what stands in its place.
fn cell(c: Option<&ControllerCct>) -> String {
    let Some(c) = c else {
        return "-".into();
    };
    match (c.status, c.cct) {
        (Status::Found, Some(v)) => format!("{v:.4}"),
        (Status::AtLeastUpper, Some(v)) => format!(">= {}", Num(v)),
        (Status::UnstableWithoutFault, _) => "none".into(),
        (Status::Failed, _) => "failed".into(),
        _ => "?".into(),
    }
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A search's CCT for comparisons: the CCT found, the upper bound, 0 when unstable without
/// fault; `None` when the search failed.
fn comparable_cct(c: &ControllerCct) -> Option<f64> {
    match c.status {
        Status::Found | Status::AtLeastUpper => c.cct,
        Status::UnstableWithoutFault => Some(0.0),
        Status::Failed => None,
    }
}

/// The median of `v` (sorted in place; the mean of the middle two for an even count).
fn median(v: &mut [f64]) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}
