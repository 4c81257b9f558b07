//! Validation of a deserialized design file.

use super::*;
use crate::number::Num;
use crate::plant::{parameter_range, reactance_order_problem};

// ---------------------------------------------------------------------------------------------
// Validation.

/// Design constants from one table (`[design]` or `[machines.design]`), each checked.
#[derive(Default)]
pub(super) struct Constants {
    pub(super) q: Option<DMatrix<f64>>,
    pub(super) epsilon: Option<f64>,
    pub(super) rho: Option<f64>,
    pub(super) tau: Option<f64>,
    pub(super) l: Option<f64>,
    pub(super) c: Option<Vec<f64>>,
}

pub(super) struct Check {
    pub(super) file: PathBuf,
}

impl Check {
    pub(super) fn toml_error(&self, text: &str, e: toml::de::Error) -> DesignFileError {
        let file = self.file.clone();
        let line = e
            .span()
            .map(|s| 1 + text[..s.start.min(text.len())].matches('\n').count());
        // serde's messages for these two cases are "unknown field `k`, expected …" and
        // "missing field `k`".
        let quoted = |prefix: &str| {
            let rest = e.message().strip_prefix(prefix)?;
            let (key, tail) = rest.split_once('`')?;
            Some((key.to_owned(), tail.trim_start_matches([',', ' ']).to_owned()))
        };
        if let Some((key, expected)) = quoted("unknown field `") {
            DesignFileError::UnknownKey {
                file,
                key,
                line,
                expected,
            }
        } else if let Some((key, _)) = quoted("missing field `") {
            DesignFileError::MissingKey {
                file,
                key,
                line,
                hint: String::new(),
            }
        } else {
            DesignFileError::Syntax {
                file,
                source: Box::new(e),
            }
        }
    }

    fn invalid(&self, key: impl Into<String>, problem: impl Into<String>) -> DesignFileError {
        DesignFileError::Invalid {
            file: self.file.clone(),
            key: key.into(),
            problem: problem.into(),
        }
    }

    fn range(
        &self,
        key: &str,
        value: f64,
        ok: bool,
        requirement: &'static str,
    ) -> Result<f64, DesignFileError> {
        if value.is_finite() && ok {
            Ok(value)
        } else {
            Err(DesignFileError::OutOfRange {
                file: self.file.clone(),
                key: key.into(),
                value,
                requirement,
            })
        }
    }

    fn positive(&self, key: &str, value: f64) -> Result<f64, DesignFileError> {
        self.range(key, value, value > 0.0, "finite and > 0")
    }

    fn non_negative(&self, key: &str, value: f64) -> Result<f64, DesignFileError> {
        self.range(key, value, value >= 0.0, "finite and ≥ 0")
    }

    fn length<T>(
        &self,
        key: &str,
        v: &[T],
        expected: usize,
        what: impl Fn() -> String,
    ) -> Result<(), DesignFileError> {
        if v.len() == expected {
            Ok(())
        } else {
            Err(DesignFileError::WrongLength {
                file: self.file.clone(),
                key: key.into(),
                expected,
                got: v.len(),
                what: what(),
            })
        }
    }

    /// A κ×κ matrix of finite entries.
    fn matrix(&self, key: &str, rows: &[Vec<f64>], kappa: usize) -> Result<DMatrix<f64>, DesignFileError> {
        self.length(key, rows, kappa, || {
            format!("rows: the z-block has κ = {kappa} states")
        })?;
        for (i, row) in rows.iter().enumerate() {
            let key = format!("{key}[{i}]");
            self.length(&key, row, kappa, || {
                format!("columns: the z-block has κ = {kappa} states")
            })?;
            for (j, &v) in row.iter().enumerate() {
                self.range(&format!("{key}[{j}]"), v, true, "finite")?;
            }
        }
        Ok(DMatrix::from_fn(kappa, kappa, |i, j| rows[i][j]))
    }

    fn constants(
        &self,
        prefix: &str,
        raw: &RawDesign,
        info: &ModelInfo,
    ) -> Result<Constants, DesignFileError> {
        let key = |k: &str| format!("{prefix}.{k}");
        let scalar = |k: &str, v: Option<f64>| v.map(|v| self.positive(&key(k), v)).transpose();
        let q = match &raw.q {
            None => None,
            Some(rows) => {
                let q = self.matrix(&key("q"), rows, info.kappa)?;
                match symmetric_eigen_range(&q) {
                    Ok((lo, _)) if lo > 0.0 => {}
                    Ok((lo, _)) => {
                        return Err(self.invalid(
                            key("q"),
                            format!("Q must be positive definite, but λmin(Q) = {lo}"),
                        ));
                    }
                    Err(e) => {
                        return Err(
                            self.invalid(key("q"), format!("Q must be symmetric positive definite: {e}"))
                        );
                    }
                }
                Some(q)
            }
        };
        let c = match &raw.c {
            None => None,
            Some(c) => {
                self.length(&key("c"), c, info.r, || {
                    format!("one per chain level: the chain has r = {} states", info.r)
                })?;
                for (m, &v) in c.iter().enumerate() {
                    self.positive(&format!("{}[{m}]", key("c")), v)?;
                }
                Some(c.clone())
            }
        };
        Ok(Constants {
            q,
            epsilon: scalar("epsilon", raw.epsilon)?,
            rho: scalar("rho", raw.rho)?,
            tau: scalar("tau", raw.tau)?,
            l: scalar("l", raw.l)?,
            c,
        })
    }

    /// The override, else the shared value, else a missing-key error.
    fn merged(&self, shared: &Constants, own: Constants, k: usize) -> Result<Design, DesignFileError> {
        fn pick<T: Clone>(
            check: &Check,
            own: Option<T>,
            shared: &Option<T>,
            name: &str,
            k: usize,
        ) -> Result<T, DesignFileError> {
            own.or_else(|| shared.clone()).ok_or_else(|| DesignFileError::MissingKey {
                file: check.file.clone(),
                key: format!("design.{name}"),
                line: None,
                hint: format!(" (a design constant: give it in [design] or in the [machines.design] of machines[{k}])"),
            })
        }
        Ok(Design {
            q: pick(self, own.q, &shared.q, "q", k)?,
            epsilon: pick(self, own.epsilon, &shared.epsilon, "epsilon", k)?,
            rho: pick(self, own.rho, &shared.rho, "rho", k)?,
            tau: pick(self, own.tau, &shared.tau, "tau", k)?,
            l: pick(self, own.l, &shared.l, "l", k)?,
            c: pick(self, own.c, &shared.c, "c", k)?,
        })
    }

    pub(super) fn file(&self, raw: RawFile) -> Result<DesignFile, DesignFileError> {
        let control_loop = LOOPS
            .iter()
            .find(|(name, _)| *name == raw.control_loop)
            .map(|(_, l)| *l)
            .ok_or_else(|| DesignFileError::UnknownLoop {
                file: self.file.clone(),
                name: raw.control_loop.clone(),
                known: LOOPS.map(|(name, _)| format!("\"{name}\"")).join(", "),
            })?;
        let info = loop_info(control_loop);
        let method = match raw.method.as_deref() {
            None | Some("paper") => DesignMethod::Paper,
            Some("practical") => DesignMethod::Practical,
            Some(other) => {
                return Err(self.invalid(
                    "method",
                    format!("unknown method `{other}`: expected \"paper\" or \"practical\""),
                ));
            }
        };
        let omega0 = self.positive("omega0", raw.omega0)?;
        let printed_mu_times_2pi = raw
            .printed
            .mu_times_2pi
            .map(|v| self.range("printed.mu_times_2pi", v, true, "finite"))
            .transpose()?;
        if raw.machines.is_empty() {
            return Err(self.invalid("machines", "no [[machines]] given (need at least one)"));
        }
        let shared = self.constants("design", &raw.design, info)?;
        let n = raw.machines.len();
        let names: Vec<&str> = raw.machines.iter().map(|m| m.name.as_str()).collect();
        let mut machines = Vec::with_capacity(n);
        for (k, m) in raw.machines.iter().enumerate() {
            let key = |field: &str| format!("machines[{k}].{field}");
            if m.name.trim().is_empty() {
                return Err(self.invalid(key("name"), "must not be empty"));
            }
            if names[..k].contains(&m.name.as_str()) {
                return Err(self.invalid(key("name"), format!("duplicate machine name `{}`", m.name)));
            }
            let table1 = m.table1();
            self.table1(&table1, &key)?;
            let bounds = self.bounds(k, &m.bounds, info, &names, control_loop)?;
            let own = self.constants(&key("design"), &m.design, info)?;
            let design = self.merged(&shared, own, k)?;
            let printed = self.printed(k, &m.printed, info, control_loop)?;
            let own_susceptance =
                self.own_susceptance(&key("own_susceptance"), m.own_susceptance, method, control_loop)?;
            let valve_lag = self.valve_lag(&key("valve_lag"), m.valve_lag, control_loop)?;
            machines.push(Machine {
                name: m.name.clone(),
                table1,
                bounds,
                design,
                printed,
                own_susceptance,
                valve_lag,
            });
        }
        Ok(DesignFile {
            source: self.file.clone(),
            title: raw.title,
            control_loop,
            method,
            omega0,
            machines,
            printed_mu_times_2pi,
        })
    }

    /// `own_susceptance`: required of every machine of a practical design of a loop that
    /// cancels the own-speed term (excitation, `steam_valve_accel`; the adapter cancels it
    /// with this `B_ii`), refused elsewhere, where nothing would read it.
    fn own_susceptance(
        &self,
        key: &str,
        value: Option<f64>,
        method: DesignMethod,
        control_loop: ControlLoop,
    ) -> Result<Option<f64>, DesignFileError> {
        let needed = method == DesignMethod::Practical
            && matches!(
                control_loop,
                ControlLoop::Excitation | ControlLoop::SteamValveAccel
            );
        match (value, needed) {
            (Some(v), true) => Ok(Some(self.range(key, v, true, "finite")?)),
            (None, true) => Err(self.invalid(
                key,
                "missing: a practical design cancels each machine's own-speed term with its B_ii (pgdsl design --network --method practical writes it)",
            )),
            (Some(_), false) => Err(self.invalid(
                key,
                "only a practical excitation or steam_valve_accel design (method = \"practical\") cancels the own-speed term; this file would never read it",
            )),
            (None, false) => Ok(None),
        }
    }

    /// `valve_lag`: the time constant `T_f` (s) the valve stage gives the valve
    /// (`docs/theory.md` §9); required of every machine of a `steam_valve_accel` design,
    /// refused elsewhere.
    fn valve_lag(
        &self,
        key: &str,
        value: Option<f64>,
        control_loop: ControlLoop,
    ) -> Result<Option<f64>, DesignFileError> {
        match (value, control_loop == ControlLoop::SteamValveAccel) {
            (Some(v), true) => Ok(Some(self.range(key, v, v.is_finite() && v > 0.0, "finite and > 0 (s)")?)),
            (None, true) => Err(self.invalid(
                key,
                "missing: the steam_valve_accel loop drives the valve as a first-order lag of this time constant T_f (s) toward the law's opening",
            )),
            (Some(_), false) => Err(self.invalid(
                key,
                "only a steam_valve_accel design has a valve stage; this file would never read it",
            )),
            (None, false) => Ok(None),
        }
    }

    /// The machine's Table-1 row against the plant's physical ranges: the checks a case
    /// file's machine passes ([`crate::plant::PARAMETER_RANGES`]), so that no design is
    /// made for a machine no scenario could hold.
    fn table1(&self, row: &Table1, key: &dyn Fn(&str) -> String) -> Result<(), DesignFileError> {
        for (column, value) in row.columns() {
            if let (Some(v), Some(range)) = (value, parameter_range(column)) {
                self.range(&key(column), v, range.holds(v), range.requirement())?;
            }
        }
        if let (Some(x_d), Some(x_d_prime)) = (row.x_d, row.x_d_prime)
            && let Some(problem) = reactance_order_problem(x_d, x_d_prime)
        {
            return Err(self.invalid(
                key("x_d"),
                format!("{problem} = {} (got x_d = {})", Num(x_d_prime), Num(x_d)),
            ));
        }
        Ok(())
    }

    /// Exactly the loop's bound coefficients, one non-negative entry per machine.
    fn bounds(
        &self,
        k: usize,
        raw: &BTreeMap<String, Vec<f64>>,
        info: &ModelInfo,
        names: &[&str],
        control_loop: ControlLoop,
    ) -> Result<BTreeMap<String, Vec<f64>>, DesignFileError> {
        let wanted = coefficient_names(info);
        let quoted = |v: &[&str]| v.iter().map(|w| format!("`{w}`")).collect::<Vec<_>>().join(", ");
        if let Some(extra) = raw.keys().find(|key| !wanted.contains(&key.as_str())) {
            return Err(DesignFileError::UnknownKey {
                file: self.file.clone(),
                key: format!("machines[{k}].bounds.{extra}"),
                line: None,
                expected: format!(
                    "not a bound coefficient of the {} loop, expected {}",
                    loop_name(control_loop),
                    quoted(&wanted)
                ),
            });
        }
        for &name in &wanted {
            let key = format!("machines[{k}].bounds.{name}");
            let values = raw.get(name).ok_or_else(|| DesignFileError::MissingKey {
                file: self.file.clone(),
                key: key.clone(),
                line: None,
                hint: format!(
                    " (the {} loop's bounds need {})",
                    loop_name(control_loop),
                    quoted(&wanted)
                ),
            })?;
            self.length(&key, values, names.len(), || {
                format!("one entry per machine, in file order: {}", names.join(", "))
            })?;
            for (j, &v) in values.iter().enumerate() {
                self.non_negative(&format!("{key}[{j}]"), v)?;
            }
        }
        Ok(raw.clone())
    }

    fn printed(
        &self,
        k: usize,
        raw: &RawPrintedMachine,
        info: &ModelInfo,
        control_loop: ControlLoop,
    ) -> Result<PrintedMachine, DesignFileError> {
        let key = |field: &str| format!("machines[{k}].printed.{field}");
        let p = raw
            .p
            .as_ref()
            .map(|rows| self.matrix(&key("p"), rows, info.kappa))
            .transpose()?;
        let gains = match &raw.gains {
            None => None,
            Some(_) if info.weighting != WeightingKind::Linear => {
                return Err(self.invalid(
                    key("gains"),
                    format!(
                        "the {} law is nonlinear (sin-type weighting, eq. (90)): it has no constant gains",
                        loop_name(control_loop)
                    ),
                ));
            }
            Some(g) => {
                let n = info.states.len();
                self.length(&key("gains"), g, n, || {
                    format!("one per state: {}", info.states.join(", "))
                })?;
                for (j, &v) in g.iter().enumerate() {
                    self.range(&format!("{}[{j}]", key("gains")), v, true, "finite")?;
                }
                Some(g.clone())
            }
        };
        Ok(PrintedMachine { p, gains })
    }
}

/// The distinct coefficient names of a model's bounds, in declaration order.
pub(super) fn coefficient_names(info: &ModelInfo) -> Vec<&'static str> {
    let mut names = Vec::new();
    for term in info.interconnections.iter().flat_map(|i| i.terms) {
        if !names.contains(&term.coefficient) {
            names.push(term.coefficient);
        }
    }
    names
}
