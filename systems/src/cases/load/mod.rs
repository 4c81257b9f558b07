//! Loading a case file: the TOML text into the schema of `super::file`, then validated into
//! the plain types of `super::case` and `super::settings` — ranges, references between buses,
//! lines, machines and the fault — with errors that name the file and key. One file per
//! part: the network and machines, the fault, the run settings.

mod fault;
mod imported;
mod network;
mod settings;

use std::path::Path;

pub(crate) use settings::{resolve, select};

use super::case::{Case, FaultSequence, ImportedNetwork, LineReading};
use super::error::CaseError;
use super::file::{CaseFile, OneOrMany};
use super::settings::ControllerKind;
use crate::design_file::{loop_from_name, loop_names};
use crate::number::Num;
use crate::plant::generator::Generator;
use crate::plant::{Disturbance, MachineData, Network, Setpoint, TerminalState};

/// The plant-side parts of a case, from its own sections or from a network file.
pub(super) struct Parts {
    pub omega0: f64,
    pub network: Network,
    pub machines: Vec<MachineData>,
    pub setpoints: Vec<Setpoint>,
    pub printed: Vec<Option<f64>>,
    pub power_flow: Option<Vec<TerminalState>>,
    pub imported: Option<ImportedNetwork>,
    pub generators: Option<Vec<Generator>>,
    /// The `.dyr` file has exciters or governors (the `standard` run's default).
    pub has_controls: bool,
}

/// Why `name` cannot name output files (`<name>_<reading>_<controller>.csv` in `--out`): it
/// must be a plain file stem — letters, digits, `_`, `-`, `.`, not starting with `.` — so that
/// no output lands outside the output directory.
pub(crate) fn not_a_file_stem(name: &str) -> Option<String> {
    let plain = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.');
    if name.is_empty() {
        Some("must not be empty".into())
    } else if name.starts_with('.') || !name.chars().all(plain) {
        Some(format!(
            "\"{name}\" must be a plain file stem (letters, digits, '_', '-', '.'; not starting with '.'): it names the output files"
        ))
    } else {
        None
    }
}

/// The text of a case or sweep file; an unreadable file is a [`CaseError::Io`] naming it.
pub fn read_text(path: &Path) -> Result<String, CaseError> {
    grid::io::read_to_string(path).map_err(|source| CaseError::Io {
        file: path.to_path_buf(),
        source,
    })
}

impl Case {
    /// Reads and validates a case file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, CaseError> {
        let path = path.as_ref();
        Self::parse(&read_text(path)?, path)
    }

    /// Validates case-file text; `source` names it in errors.
    pub fn parse(text: &str, source: &Path) -> Result<Self, CaseError> {
        let file: CaseFile = toml::from_str(text).map_err(|e| CaseError::Parse {
            file: source.to_path_buf(),
            source: Box::new(e),
        })?;
        Loader { file: source }.case(file, text)
    }
}

/// Validation with the file name at hand.
pub(crate) struct Loader<'a> {
    pub file: &'a Path,
}

impl Loader<'_> {
    pub(super) fn invalid(&self, key: impl Into<String>, problem: impl Into<String>) -> CaseError {
        CaseError::Invalid {
            file: self.file.to_path_buf(),
            key: key.into(),
            problem: problem.into(),
        }
    }

    pub(super) fn positive(&self, key: String, v: f64) -> Result<f64, CaseError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(key, format!("must be positive, got {}", Num(v))))
        }
    }

    /// Every event of the scenario happens within its horizon: a fault that clears after the
    /// horizon, or a disturbance or reclosing that never comes, would silently change the
    /// study (a CCT of a fault never cleared, a "held" run with no fault).
    fn within_horizon(
        &self,
        horizon: f64,
        fault: Option<&FaultSequence>,
        disturbance: &Disturbance,
    ) -> Result<(), CaseError> {
        let late = |key: &str, t: f64| {
            self.invalid(
                key,
                format!(
                    "{} s is not before the horizon ({} s): the run would end before it",
                    Num(t),
                    Num(horizon)
                ),
            )
        };
        if let Some(f) = fault {
            for (key, t) in [("fault.t_on", f.t_on), ("fault.t_open", f.t_open)] {
                if t >= horizon {
                    return Err(late(key, t));
                }
            }
            if let Some(t) = f.t_reclose.filter(|&t| t >= horizon) {
                return Err(late("fault.t_reclose", t));
            }
        }
        if !disturbance.d.is_empty() && disturbance.t_on >= horizon && disturbance.d.iter().any(|&d| d != 0.0)
        {
            return Err(late("disturbance.t_on", disturbance.t_on));
        }
        Ok(())
    }

    /// The network, machines and set-points written out in the file.
    fn written_out(&self, f: &CaseFile) -> Result<Parts, CaseError> {
        let omega0 = f
            .omega0
            .ok_or_else(|| self.invalid("omega0", "missing (ω0 in rad/s; or give a [network] file)"))?;
        let omega0 = self.positive("omega0".into(), omega0)?;
        let network = self.network(f)?;
        if f.machines.is_empty() {
            return Err(self.invalid("machines", "no [[machines]] given (need at least one)"));
        }
        let mut machines = Vec::new();
        let mut setpoints = Vec::new();
        let mut printed = Vec::new();
        for (k, m) in f.machines.iter().enumerate() {
            let key = |field: &str| format!("machines[{k}].{field}");
            if f.machines[..k].iter().any(|o| o.name == m.name) {
                return Err(self.invalid(key("name"), format!("duplicate machine name `{}`", m.name)));
            }
            machines.push(self.machine(k, m, &f.limits, &network)?);
            if !m.p_m.is_finite() {
                return Err(self.invalid(key("p_m"), format!("must be finite, got {}", Num(m.p_m))));
            }
            self.positive(key("v_t"), m.v_t)?;
            setpoints.push(Setpoint {
                p_m: m.p_m,
                v_t: m.v_t,
            });
            printed.push(m.delta0_printed_deg);
        }
        Ok(Parts {
            omega0,
            network,
            machines,
            setpoints,
            printed,
            power_flow: None,
            imported: None,
            generators: None,
            has_controls: false,
        })
    }

    pub fn case(&self, f: CaseFile, text: &str) -> Result<Case, CaseError> {
        if let Some(problem) = not_a_file_stem(&f.name) {
            return Err(self.invalid("name", problem));
        }
        let Some(control_loop) = loop_from_name(&f.control_loop) else {
            return Err(self.invalid(
                "control_loop",
                format!("expected {}, got \"{}\"", loop_names(), f.control_loop),
            ));
        };
        let horizon = self.positive("horizon".into(), f.horizon)?;
        let parts = match &f.network {
            Some(n) => self.imported(n, &f)?,
            None => self.written_out(&f)?,
        };
        let Parts {
            omega0,
            network,
            machines,
            setpoints,
            printed,
            power_flow,
            imported,
            generators,
            has_controls,
        } = parts;
        let disturbance = match &f.disturbance {
            None => Disturbance::none(),
            Some(d) => {
                let values = match &d.d {
                    OneOrMany::One(v) => vec![*v; machines.len()],
                    OneOrMany::Many(v) => v.clone(),
                };
                if values.len() != machines.len() {
                    return Err(self.invalid(
                        "disturbance.d",
                        format!("{} values for {} machines", values.len(), machines.len()),
                    ));
                }
                if values.iter().any(|v| !v.is_finite()) {
                    return Err(self.invalid("disturbance.d", "values must be finite"));
                }
                if !(d.t_on.is_finite() && d.t_on >= 0.0) {
                    return Err(self.invalid("disturbance.t_on", format!("must be ≥ 0, got {}", Num(d.t_on))));
                }
                if let Some(off) = d.t_off
                    && !(off.is_finite() && off > d.t_on)
                {
                    return Err(self.invalid(
                        "disturbance.t_off",
                        format!("must come after t_on, got {}", Num(off)),
                    ));
                }
                Disturbance {
                    d: values,
                    t_on: d.t_on,
                    t_off: d.t_off,
                }
            }
        };
        let (fault, readings) = match &f.fault {
            None => (None, vec![LineReading::Single]),
            Some(fault) => self.fault(fault, &network)?,
        };
        self.within_horizon(horizon, fault.as_ref(), &disturbance)?;
        let events = self.events(&f.events, &network, horizon)?;
        let library = generators.is_some();
        let mut controller = self.controller(f.controller.as_ref(), control_loop, machines.len(), library)?;
        if imported.is_some() && f.controller.as_ref().is_none_or(|c| c.run.is_none()) {
            // No design file describes an imported network's machines by default: the
            // network's own controls beside the open loop, and the derived law where the
            // scenario names its design.
            let designed = f.controller.as_ref().is_some_and(|c| c.design.is_some());
            controller.run = match (library && has_controls, designed) {
                (true, true) => vec![
                    ControllerKind::Standard,
                    ControllerKind::Derived,
                    ControllerKind::OpenLoop,
                ],
                (true, false) => vec![ControllerKind::Standard, ControllerKind::OpenLoop],
                (false, true) => vec![ControllerKind::Derived, ControllerKind::OpenLoop],
                (false, false) => vec![ControllerKind::OpenLoop],
            };
        }
        let (options, metrics) = self.solver(f.solver.as_ref())?;
        Ok(Case {
            power_flow,
            imported,
            generators,
            name: f.name,
            title: f.title,
            source: self.file.to_path_buf(),
            text: text.into(),
            control_loop,
            omega0,
            horizon,
            saturation: f.saturation,
            network,
            machines,
            setpoints,
            printed_delta0_deg: printed,
            disturbance,
            fault,
            events,
            readings,
            controller,
            options,
            metrics,
        })
    }
}
