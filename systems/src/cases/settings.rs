//! The run settings of a scenario file: `[controller]` (which controllers run, how their laws
//! are evaluated, which design they come from) and `[solver]` (tolerances and verdict
//! thresholds). Both sections are optional; their defaults are the main runs of
//! `examples/paper_cases`.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::case::ControlLoop;
use super::error::CaseError;
use super::file::{ControllerFile, SolverFile};
use super::load::Loader;
use crate::controllers::{EXCITATION_EVALUATION, ParameterCheck, STEAM_VALVE_EVALUATION};
use crate::plant::{Evaluation, MetricsOptions, SimError, SimOptions, Solver};

/// One way of driving the machines' inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Constant `E_f = E_f0` and constant `P_m = P_m0`: the paper's reference.
    OpenLoop,
    /// The generated law of the case's loop: excitation (49) through (62), or steam valve (84)
    /// as `P_c = P_c0 + u` on the case's physical valve.
    Derived,
    /// The printed excitation gains (94) as a plain linear law through (62) (two machines).
    Printed94,
    /// The governor (4)–(5) with its droop and `P_c = P_c0` held (steam-valve cases).
    Droop,
}

impl ControllerKind {
    pub const ALL: [ControllerKind; 4] = [
        ControllerKind::Derived,
        ControllerKind::Printed94,
        ControllerKind::Droop,
        ControllerKind::OpenLoop,
    ];

    /// The name used in scenario files, output file names and reports.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::OpenLoop => "open_loop",
            ControllerKind::Derived => "derived",
            ControllerKind::Printed94 => "printed94",
            ControllerKind::Droop => "droop",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// A generated controller (the closed loop the design certifies).
    pub fn is_derived(self) -> bool {
        self == ControllerKind::Derived
    }

    /// Why this controller cannot run on a case of `control_loop` with `machines` machines.
    pub fn unsupported(self, control_loop: ControlLoop, machines: usize) -> Option<String> {
        match (self, control_loop) {
            (ControllerKind::Printed94, ControlLoop::SteamValve) => {
                Some("\"printed94\" is an excitation law (the case's control_loop is steam_valve)".into())
            }
            (ControllerKind::Printed94, _)
                if machines != crate::cases::paper::printed_excitation_gains_94().len() =>
            {
                Some(format!(
                    "\"printed94\" is printed for {} machines, the case has {machines}",
                    crate::cases::paper::printed_excitation_gains_94().len()
                ))
            }
            (ControllerKind::Droop, ControlLoop::Excitation) => {
                Some("\"droop\" drives the steam valve (the case's control_loop is excitation)".into())
            }
            _ => None,
        }
    }
}

/// `[controller]` of a scenario file.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSettings {
    /// The controllers to run, in order (default: `["derived", "open_loop"]`).
    pub run: Vec<ControllerKind>,
    /// How the laws (`derived`, `printed94`) are evaluated; default
    /// [`EXCITATION_EVALUATION`] or [`STEAM_VALVE_EVALUATION`] by the case's loop.
    pub evaluation: Evaluation,
    /// The design file of the derived law; `None`: the paper's design of the loop
    /// (`data/design/`).
    pub design: Option<PathBuf>,
    pub parameter_check: ParameterCheck,
}

impl ControllerSettings {
    /// The defaults for a case of `control_loop`.
    pub fn defaults(control_loop: ControlLoop) -> Self {
        Self {
            run: vec![ControllerKind::Derived, ControllerKind::OpenLoop],
            evaluation: match control_loop {
                ControlLoop::Excitation => EXCITATION_EVALUATION,
                ControlLoop::SteamValve => STEAM_VALVE_EVALUATION,
            },
            design: None,
            parameter_check: ParameterCheck::Exact,
        }
    }
}

impl Loader<'_> {
    pub(super) fn controller(
        &self,
        f: Option<&ControllerFile>,
        control_loop: ControlLoop,
        machines: usize,
    ) -> Result<ControllerSettings, CaseError> {
        let mut s = ControllerSettings::defaults(control_loop);
        let Some(f) = f else {
            return Ok(s);
        };
        if let Some(run) = &f.run {
            if run.is_empty() {
                return Err(self.invalid("controller.run", "name at least one controller"));
            }
            s.run.clear();
            for (k, name) in run.iter().enumerate() {
                let key = format!("controller.run[{k}]");
                let kind = ControllerKind::from_name(name).ok_or_else(|| {
                    let names: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.name()).collect();
                    self.invalid(
                        key.clone(),
                        format!(
                            "unknown controller \"{name}\" (expected one of {})",
                            names.join(", ")
                        ),
                    )
                })?;
                if let Some(problem) = kind.unsupported(control_loop, machines) {
                    return Err(self.invalid(key, problem));
                }
                if s.run.contains(&kind) {
                    return Err(self.invalid(key, format!("\"{name}\" is listed twice")));
                }
                s.run.push(kind);
            }
        }
        match (f.evaluation.as_deref(), f.period) {
            (None, None) => {}
            (Some("continuous"), None) => s.evaluation = Evaluation::Continuous,
            (Some("continuous"), Some(_)) => {
                return Err(self.invalid("controller.period", "a continuous law has no sampling period"));
            }
            (Some("sampled"), Some(period)) => {
                let period = self.positive("controller.period".into(), period)?;
                s.evaluation = Evaluation::Sampled { period };
            }
            (Some("sampled"), None) => {
                return Err(self.invalid(
                    "controller.period",
                    "a sampled law needs its period (s), e.g. period = 1e-3",
                ));
            }
            (None, Some(_)) => {
                return Err(self.invalid("controller.period", "a period needs evaluation = \"sampled\""));
            }
            (Some(other), _) => {
                return Err(self.invalid(
                    "controller.evaluation",
                    format!("expected \"continuous\" or \"sampled\", got \"{other}\""),
                ));
            }
        }
        if let Some(design) = &f.design {
            let path = resolve(self.file, design);
            if !path.is_file() {
                return Err(self.invalid(
                    "controller.design",
                    format!("design file {} does not exist", path.display()),
                ));
            }
            s.design = Some(path);
        }
        s.parameter_check = match f.parameter_check.as_deref() {
            None | Some("exact") => ParameterCheck::Exact,
            Some("model_error") => ParameterCheck::ModelError,
            Some(other) => {
                return Err(self.invalid(
                    "controller.parameter_check",
                    format!("expected \"exact\" or \"model_error\", got \"{other}\""),
                ));
            }
        };
        Ok(s)
    }

    pub(super) fn solver(&self, f: Option<&SolverFile>) -> Result<(SimOptions, MetricsOptions), CaseError> {
        let mut o = SimOptions::default();
        let mut m = MetricsOptions::default();
        let Some(f) = f else {
            return Ok((o, m));
        };
        o.solver = match f.method.as_deref() {
            None | Some("dopri5") => Solver::Dopri5,
            Some("dop853") => Solver::Dop853,
            Some(other) => {
                return Err(self.invalid(
                    "solver.method",
                    format!("expected \"dopri5\" or \"dop853\", got \"{other}\""),
                ));
            }
        };
        let set = |slot: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *slot = v;
            }
        };
        set(&mut o.rtol, f.rtol);
        set(&mut o.atol, f.atol);
        set(&mut o.max_step, f.max_step);
        set(&mut o.sync_loss_threshold_deg, f.sync_loss_threshold_deg);
        set(&mut o.record_interval, f.record_interval);
        if let Some(n) = f.max_steps_per_segment {
            o.max_steps_per_segment = n;
        }
        if let Some(n) = f.stiffness_check_interval {
            o.stiffness_check_interval = (n > 0).then_some(n);
        }
        if let Err(SimError::InvalidOption { option, problem }) = o.validate() {
            return Err(self.invalid(format!("solver.{option}"), problem));
        }
        if let Some(band) = f.settle_band_deg {
            m.settle_band_deg = self.positive("solver.settle_band_deg".into(), band)?;
        }
        if let Some(w) = f.settle_window {
            m.settle_window = self.positive("solver.settle_window".into(), w)?;
        }
        Ok((o, m))
    }
}

/// `path` as written in the file `file`: relative paths are relative to its directory
/// (`a/b/../c` is shortened to `a/c` for messages; symbolic links are not resolved).
pub(crate) fn resolve(file: &Path, path: &str) -> PathBuf {
    use std::path::Component;
    let p = Path::new(path);
    let joined = if p.is_absolute() {
        p.to_path_buf()
    } else {
        file.parent().unwrap_or(Path::new("")).join(p)
    };
    let mut out = PathBuf::new();
    for c in joined.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.components().next_back(), Some(Component::Normal(_))) => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}
