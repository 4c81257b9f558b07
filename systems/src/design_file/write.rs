//! Writing a design file: the inverse of [`DesignFile::parse`], for designs made by a program
//! (`pgdsl design --network … --write`).

use std::fmt::Write as _;

use super::*;

impl DesignFile {
    /// The file as TOML, `header` (one comment line per entry) first. Parsing the text gives
    /// this file back (its `source` aside): numbers are written in Rust's shortest round-trip
    /// form, `[design]` is the first machine's constants and a machine that differs carries its
    /// own `[machines.design]`.
    pub fn to_toml(&self, header: &[String]) -> String {
        let mut s = String::new();
        for line in header {
            let _ = writeln!(s, "# {line}");
        }
        if !header.is_empty() {
            s.push('\n');
        }
        if let Some(title) = &self.title {
            let _ = writeln!(s, "title = {}", quoted(title));
        }
        let _ = writeln!(s, "control_loop = {}", quoted(loop_name(self.control_loop)));
        if self.method != DesignMethod::Paper {
            let _ = writeln!(s, "method = {}", quoted(self.method.name()));
        }
        let _ = writeln!(s, "omega0 = {:?}", self.omega0);
        if let Some(mu) = self.printed_mu_times_2pi {
            let _ = writeln!(s, "\n[printed]\nmu_times_2pi = {mu:?}");
        }
        let shared = self.machines.first().map(|m| &m.design);
        if let Some(design) = shared {
            s.push_str("\n[design]\n");
            write_design(&mut s, design);
        }
        for m in &self.machines {
            let _ = writeln!(s, "\n[[machines]]\nname = {}", quoted(&m.name));
            for (column, value) in m.table1.columns() {
                if let Some(v) = value {
                    let _ = writeln!(s, "{column} = {v:?}");
                }
            }
            if let Some(b) = m.own_susceptance {
                let _ = writeln!(s, "own_susceptance = {b:?}");
            }
            if let Some(t) = m.valve_lag {
                let _ = writeln!(s, "valve_lag = {t:?}");
            }
            if !m.bounds.is_empty() {
                s.push_str("[machines.bounds]\n");
                for (name, values) in &m.bounds {
                    let _ = writeln!(s, "{name} = {}", list(values));
                }
            }
            if Some(&m.design) != shared {
                s.push_str("[machines.design]\n");
                write_design(&mut s, &m.design);
            }
            let printed = &m.printed;
            if printed.p.is_some() || printed.gains.is_some() {
                s.push_str("[machines.printed]\n");
                if let Some(p) = &printed.p {
                    let _ = writeln!(s, "p = {}", matrix(p));
                }
                if let Some(g) = &printed.gains {
                    let _ = writeln!(s, "gains = {}", list(g));
                }
            }
        }
        s
    }
}

fn write_design(s: &mut String, d: &Design) {
    let _ = writeln!(s, "q = {}", matrix(&d.q));
    let _ = writeln!(s, "epsilon = {:?}", d.epsilon);
    let _ = writeln!(s, "rho = {:?}", d.rho);
    let _ = writeln!(s, "tau = {:?}", d.tau);
    let _ = writeln!(s, "l = {:?}", d.l);
    let _ = writeln!(s, "c = {}", list(&d.c));
}

fn list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
    format!("[{}]", items.join(", "))
}

fn matrix(m: &DMatrix<f64>) -> String {
    let rows: Vec<String> = m
        .row_iter()
        .map(|r| list(&r.iter().copied().collect::<Vec<_>>()))
        .collect();
    format!("[{}]", rows.join(", "))
}

/// A TOML basic string.
fn quoted(text: &str) -> String {
    let mut s = String::from('"');
    for c in text.chars() {
        match c {
            '"' => s.push_str("\\\""),
            '\\' => s.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(s, "\\u{:04X}", c as u32);
            }
            c => s.push(c),
        }
    }
    s.push('"');
    s
}
