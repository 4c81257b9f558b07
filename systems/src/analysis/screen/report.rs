//! The outputs of a [`Screening`]: the closed − open loop margin, the severity ranking, the
//! CSV (list order, full precision) and the command line's table (ranked).

use std::io::{self, Write};

use super::{ControllerCct, Outcome, Row, Screening, Status};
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
    /// `index,line,end,bus,outcome,<c>_status,<c>_cct_s,<c>_unstable_from_s,…,margin_s,note`
    /// (the margin column when a closed loop and the open loop both run). Floats are written
    /// in full (shortest round-trip) precision; empty where not applicable.
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        let mut header = ["index", "line", "end", "bus", "outcome"].join(",");
        for c in &self.identity.controllers {
            header += &format!(",{c}_status,{c}_cct_s,{c}_unstable_from_s");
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
                        line += &format!(",{},{},{}", r.status.name(), opt(r.cct), opt(r.unstable_from));
                    }
                    None => line += ",,,",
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
    /// unstable without fault, `failed`, `-` not studied), the margin and the note.
    pub fn write_table<W: Write>(&self, mut w: W) -> io::Result<()> {
        let controllers = &self.identity.controllers;
        let mut header = format!("{:>4} {:<14} {:<4} {:<8}", "rank", "circuit", "end", "bus");
        for c in controllers {
            header += &format!(" {:>12}", format!("{c} s"));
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
