//! Recorded trajectories: one row per accepted solver step (plus every segment start), and
//! CSV output.

use std::io::{self, Write};

use serde::Serialize;

/// Which input limits act at a recorded point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct LimitFlags {
    /// `E_f` clipped to its range.
    pub field: bool,
    /// Valve held at a position stop.
    pub valve_position: bool,
    /// Valve speed at its rate limit.
    pub valve_rate: bool,
    /// `P_c` clipped to its range.
    pub valve_command: bool,
}

impl LimitFlags {
    pub fn any(&self) -> bool {
        self.field || self.valve_position || self.valve_rate || self.valve_command
    }

    /// The flags as the trace's 4-character code: `F`(ield), `P`(osition), `R`(ate),
    /// `C`(ommand), `-` where off (`F---`: the field on its limit).
    pub fn code(&self) -> [u8; 4] {
        let flag = |on: bool, ch: u8| if on { ch } else { b'-' };
        [
            flag(self.field, b'F'),
            flag(self.valve_position, b'P'),
            flag(self.valve_rate, b'R'),
            flag(self.valve_command, b'C'),
        ]
    }
}

/// The per-machine columns of a trace, in CSV order: the 16 numeric ones of
/// [`MachineTrace::numeric_columns`], then the limit flags ([`LimitFlags::code`]). A CSV
/// column is `<column>_<machine>`.
pub const MACHINE_COLUMNS: [&str; 17] = [
    "delta_deg",
    "omega",
    "e_q_prime",
    "p_m",
    "x_e",
    "p_e",
    "q_e",
    "i_d",
    "i_q",
    "v_t",
    "e_f",
    "e_f_command",
    "p_c",
    "p_c_command",
    "gamma",
    "g",
    "limits",
];

/// The centre-of-inertia columns at the end of a row when the trace has one.
pub const COI_COLUMNS: [&str; 2] = ["delta_coi_deg", "omega_coi"];

/// Per-machine columns of a [`Trace`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MachineTrace {
    /// `δ` in degrees.
    pub delta_deg: Vec<f64>,
    /// `ω` (rad/s).
    pub omega: Vec<f64>,
    pub e_q_prime: Vec<f64>,
    pub p_m: Vec<f64>,
    pub x_e: Vec<f64>,
    pub p_e: Vec<f64>,
    pub q_e: Vec<f64>,
    pub i_d: Vec<f64>,
    pub i_q: Vec<f64>,
    pub v_t: Vec<f64>,
    /// Applied field voltage (after limits).
    pub e_f: Vec<f64>,
    /// Field-voltage command (before limits).
    pub e_f_command: Vec<f64>,
    /// Applied valve command (after limits); `P_c0` when the turbine is held (constant `P_m`).
    pub p_c: Vec<f64>,
    pub p_c_command: Vec<f64>,
    /// True excitation interconnection `γ_i` of (16) at this point.
    pub gamma: Vec<f64>,
    /// True steam-valve interconnection `g_i = P_ei − P_m0i`.
    pub g: Vec<f64>,
    pub limits: Vec<LimitFlags>,
}

impl MachineTrace {
    /// The numeric columns, in the order of [`MACHINE_COLUMNS`].
    pub fn numeric_columns(&self) -> [&[f64]; 16] {
        [
            &self.delta_deg,
            &self.omega,
            &self.e_q_prime,
            &self.p_m,
            &self.x_e,
            &self.p_e,
            &self.q_e,
            &self.i_d,
            &self.i_q,
            &self.v_t,
            &self.e_f,
            &self.e_f_command,
            &self.p_c,
            &self.p_c_command,
            &self.gamma,
            &self.g,
        ]
    }
}

/// One row of a machine's trace, as pushed by the simulator.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MachineSample {
    pub delta: f64,
    pub omega: f64,
    pub e_q_prime: f64,
    pub p_m: f64,
    pub x_e: f64,
    pub p_e: f64,
    pub q_e: f64,
    pub i_d: f64,
    pub i_q: f64,
    pub v_t: f64,
    pub e_f: f64,
    pub e_f_command: f64,
    pub p_c: f64,
    pub p_c_command: f64,
    pub gamma: f64,
    pub g: f64,
    pub limits: LimitFlags,
}

/// One state of a machine's field law, one value per row of the trace: recorded so that a
/// reviewer sees what the law integrates, e.g. the voltage loop's `zeta` (docs/theory.md §8),
/// which is the moved angle reference `δ_ref − δ0` once the voltage error is gone. Its CSV
/// column is `<name>_<machine>`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LawStateTrace {
    /// The machine whose law it is (index).
    pub machine: usize,
    /// The state's name, as the law gives it (`FieldController::state_names`), made unique
    /// among the trace's columns.
    pub name: String,
    /// The state at each row.
    pub values: Vec<f64>,
}

/// The centre of inertia of a run on a network without an infinite bus:
/// `δ_COI = Σ H_i δ_i / Σ H_i`, `ω_COI = Σ H_i ω_i / Σ H_i`, one value per row of the trace.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CoiTrace {
    /// `δ_COI` in degrees.
    pub delta_deg: Vec<f64>,
    /// `ω_COI` (rad/s).
    pub omega: Vec<f64>,
    /// `δ_COI` of the operating point (degrees): the reference of the angle metrics.
    pub delta0_deg: f64,
}

/// Time series of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    pub t: Vec<f64>,
    pub machines: Vec<MachineTrace>,
    /// Present exactly when the network has no infinite bus: the angles are then judged
    /// relative to the centre of inertia, and the CSV carries `delta_coi_deg, omega_coi`.
    pub coi: Option<CoiTrace>,
    /// The field laws' own states, machine after machine (none for static laws); in the CSV
    /// after the centre of inertia.
    pub law_states: Vec<LawStateTrace>,
    /// The most rows kept ([`Trace::bound`]); `usize::MAX` for no bound.
    pub row_limit: usize,
    /// The smallest spacing (s) of the rows recorded from now on: 0 until the trace is thinned
    /// to stay within [`Trace::row_limit`], then the spacing it was thinned to.
    pub min_spacing: f64,
}

/// The memory of one row of a trace of `n` machines and `n_law_states` law states (bytes): the
/// time, the seventeen columns of each machine, the centre of inertia, the law states.
pub fn row_bytes(n: usize, n_law_states: usize) -> usize {
    8 + n * std::mem::size_of::<MachineSample>() + 16 + 8 * n_law_states
}

impl Default for Trace {
    fn default() -> Self {
        Self::new(0)
    }
}

impl Trace {
    pub fn new(n_machines: usize) -> Self {
        Self {
            t: Vec::new(),
            machines: vec![MachineTrace::default(); n_machines],
            coi: None,
            law_states: Vec::new(),
            row_limit: usize::MAX,
            min_spacing: 0.0,
        }
    }

    /// Keeps the trace within [`Trace::row_limit`] rows: when it is over, every other row is
    /// dropped (the first and the last kept) and the spacing of the rows to come doubles, so a
    /// run of any length holds at most that many rows, evenly spread.
    pub fn bound(&mut self) {
        let n = self.t.len();
        if n <= self.row_limit || n < 3 {
            return;
        }
        let keep = |k: usize| k.is_multiple_of(2) || k == n - 1;
        fn thin<T: Copy>(v: &mut Vec<T>, keep: &impl Fn(usize) -> bool) {
            let mut k = 0;
            v.retain(|_| {
                let kept = keep(k);
                k += 1;
                kept
            });
        }
        let span = self.t[n - 1] - self.t[0];
        thin(&mut self.t, &keep);
        for m in &mut self.machines {
            for column in [
                &mut m.delta_deg,
                &mut m.omega,
                &mut m.e_q_prime,
                &mut m.p_m,
                &mut m.x_e,
                &mut m.p_e,
                &mut m.q_e,
                &mut m.i_d,
                &mut m.i_q,
                &mut m.v_t,
                &mut m.e_f,
                &mut m.e_f_command,
                &mut m.p_c,
                &mut m.p_c_command,
                &mut m.gamma,
                &mut m.g,
            ] {
                thin(column, &keep);
            }
            thin(&mut m.limits, &keep);
        }
        if let Some(c) = &mut self.coi {
            thin(&mut c.delta_deg, &keep);
            thin(&mut c.omega, &keep);
        }
        for z in &mut self.law_states {
            thin(&mut z.values, &keep);
        }
        self.min_spacing = (2.0 * self.min_spacing).max(2.0 * span / n as f64);
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Appends one row.
    pub fn push(&mut self, t: f64, samples: &[MachineSample]) {
        self.t.push(t);
        for (m, s) in self.machines.iter_mut().zip(samples) {
            m.delta_deg.push(s.delta.to_degrees());
            m.omega.push(s.omega);
            m.e_q_prime.push(s.e_q_prime);
            m.p_m.push(s.p_m);
            m.x_e.push(s.x_e);
            m.p_e.push(s.p_e);
            m.q_e.push(s.q_e);
            m.i_d.push(s.i_d);
            m.i_q.push(s.i_q);
            m.v_t.push(s.v_t);
            m.e_f.push(s.e_f);
            m.e_f_command.push(s.e_f_command);
            m.p_c.push(s.p_c);
            m.p_c_command.push(s.p_c_command);
            m.gamma.push(s.gamma);
            m.g.push(s.g);
            m.limits.push(s.limits);
        }
    }

    /// `δ_i − δ_COI` (degrees) of machine `i` at every row; `None` with an infinite bus.
    pub fn delta_rel_coi_deg(&self, i: usize) -> Option<Vec<f64>> {
        let coi = self.coi.as_ref()?;
        let m = self.machines.get(i)?;
        Some(
            m.delta_deg
                .iter()
                .zip(&coi.delta_deg)
                .map(|(d, c)| d - c)
                .collect(),
        )
    }

    /// Writes a CSV with a header `t,delta_deg_1,omega_1,…` (machines numbered from 1), then
    /// `delta_coi_deg,omega_coi` when the trace has a centre of inertia, then the law states
    /// ([`Trace::column_names`]).
    pub fn write_csv<W: Write>(&self, w: W) -> io::Result<()> {
        self.write_csv_columns(w, &self.numbered_suffixes())
    }

    /// The column suffixes of [`Trace::write_csv`]: the machines numbered from 1.
    pub fn numbered_suffixes(&self) -> Vec<String> {
        (1..=self.machines.len()).map(|i| i.to_string()).collect()
    }

    /// As [`Trace::write_csv`], with each machine's columns suffixed by its name instead of
    /// its number (`delta_deg_30_1` for a machine named `30_1`; imported machines are named
    /// by generator bus and id). One name per machine; a name must be non-empty and free of
    /// commas, quotes and line breaks (an `InvalidInput` error otherwise).
    pub fn write_csv_with_names<W: Write, S: AsRef<str>>(&self, w: W, names: &[S]) -> io::Result<()> {
        let suffixes = self.column_suffixes(names)?;
        self.write_csv_columns(w, &suffixes)
    }

    /// The machine names checked as column suffixes ([`Trace::write_csv_with_names`]).
    pub fn column_suffixes<S: AsRef<str>>(&self, names: &[S]) -> io::Result<Vec<String>> {
        let invalid = |msg: String| io::Error::new(io::ErrorKind::InvalidInput, msg);
        if names.len() != self.machines.len() {
            return Err(invalid(format!(
                "{} machine names for a trace of {} machines",
                names.len(),
                self.machines.len()
            )));
        }
        let mut suffixes = Vec::with_capacity(names.len());
        for name in names {
            let name = name.as_ref();
            if name.is_empty() || name.contains([',', '"', '\n', '\r']) {
                return Err(invalid(format!(
                    "machine name {name:?} cannot be a CSV column suffix"
                )));
            }
            if suffixes.iter().any(|s: &String| s == name) {
                return Err(invalid(format!("machine name {name:?} appears twice")));
            }
            suffixes.push(name.to_string());
        }
        Ok(suffixes)
    }

    /// The CSV's header: `t`, each machine's [`MACHINE_COLUMNS`] suffixed by `suffixes`, then
    /// [`COI_COLUMNS`] when the trace has a centre of inertia, then each law state's
    /// `<name>_<suffix of its machine>`.
    pub fn column_names(&self, suffixes: &[String]) -> Vec<String> {
        let mut names = vec!["t".to_string()];
        for i in suffixes {
            names.extend(MACHINE_COLUMNS.iter().map(|c| format!("{c}_{i}")));
        }
        if self.coi.is_some() {
            names.extend(COI_COLUMNS.iter().map(|c| c.to_string()));
        }
        for z in &self.law_states {
            let machine = suffixes.get(z.machine).map_or("?", String::as_str);
            names.push(format!("{}_{machine}", z.name));
        }
        names
    }

    fn write_csv_columns<W: Write>(&self, mut w: W, suffixes: &[String]) -> io::Result<()> {
        writeln!(w, "{}", self.column_names(suffixes).join(","))?;
        // Shortest round-trip decimals (zmij, the formatter serde_json uses): every value parses
        // back to the very float recorded, at a fraction of the cost of `Display`.
        let mut num = zmij::Buffer::new();
        let columns: Vec<[&[f64]; 16]> = self.machines.iter().map(MachineTrace::numeric_columns).collect();
        for (k, &t) in self.t.iter().enumerate() {
            w.write_all(num.format(t).as_bytes())?;
            for (m, cols) in self.machines.iter().zip(&columns) {
                for c in cols {
                    w.write_all(b",")?;
                    w.write_all(num.format(c[k]).as_bytes())?;
                }
                w.write_all(b",")?;
                w.write_all(&m.limits[k].code())?;
            }
            if let Some(coi) = &self.coi {
                for v in [coi.delta_deg[k], coi.omega[k]] {
                    w.write_all(b",")?;
                    w.write_all(num.format(v).as_bytes())?;
                }
            }
            for z in &self.law_states {
                w.write_all(b",")?;
                w.write_all(num.format(z.values[k]).as_bytes())?;
            }
            writeln!(w)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header the CSV writes is [`Trace::column_names`]: `t`, the machines' columns in
    /// [`MACHINE_COLUMNS`] order, then the centre of inertia's; a row's limit flags are their
    /// code.
    #[test]
    fn the_csv_header_is_the_column_names() {
        let mut trace = Trace::new(2);
        trace.coi = Some(CoiTrace::default());
        let sample = MachineSample {
            limits: LimitFlags {
                field: true,
                valve_rate: true,
                ..LimitFlags::default()
            },
            ..MachineSample::default()
        };
        trace.push(0.0, &[sample, MachineSample::default()]);
        trace.coi.as_mut().unwrap().delta_deg.push(0.0);
        trace.coi.as_mut().unwrap().omega.push(0.0);
        let mut csv = Vec::new();
        trace.write_csv_with_names(&mut csv, &["a", "b"]).unwrap();
        let text = String::from_utf8(csv).unwrap();
        let header = text.lines().next().unwrap();
        let names = trace.column_names(&trace.column_suffixes(&["a", "b"]).unwrap());
        assert_eq!(header, names.join(","));
        assert_eq!(names.len(), 1 + 2 * MACHINE_COLUMNS.len() + COI_COLUMNS.len());
        assert_eq!(
            (names[1].as_str(), names[17].as_str()),
            ("delta_deg_a", "limits_a")
        );
        let row: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
        assert_eq!((row[17], row[34]), ("F-R-", "----"));
        assert_eq!(&sample.limits.code(), b"F-R-");
    }

    /// A law state's column comes after the centre of inertia's, named after the state and its
    /// machine, and thinning keeps it row for row with the rest.
    #[test]
    fn law_states_are_columns_of_their_own_and_thinned_with_the_rows() {
        let mut trace = Trace::new(2);
        trace.law_states.push(LawStateTrace {
            machine: 1,
            name: "zeta".into(),
            values: Vec::new(),
        });
        trace.row_limit = 4;
        for k in 0..5 {
            trace.push(f64::from(k), &[MachineSample::default(); 2]);
            trace.law_states[0].values.push(10.0 * f64::from(k));
            trace.bound();
        }
        let names = trace.column_names(&trace.column_suffixes(&["a", "b"]).unwrap());
        assert_eq!(names.last().unwrap(), "zeta_b");
        assert_eq!(names.len(), 1 + 2 * MACHINE_COLUMNS.len() + 1);
        // Five rows over a limit of four: every other row dropped, the last kept.
        assert_eq!(trace.t, [0.0, 2.0, 4.0]);
        assert_eq!(trace.law_states[0].values, [0.0, 20.0, 40.0]);
        let mut csv = Vec::new();
        trace.write_csv_with_names(&mut csv, &["a", "b"]).unwrap();
        let text = String::from_utf8(csv).unwrap();
        let last: Vec<&str> = text.lines().last().unwrap().split(',').collect();
        assert_eq!((last[0], *last.last().unwrap()), ("4.0", "40.0"));
    }
}
