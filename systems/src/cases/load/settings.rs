//! Loading `[controller]` and `[solver]` into [`ControllerSettings`], [`SimOptions`] and
//! [`MetricsOptions`].

use std::path::{Path, PathBuf};

use super::Loader;
use crate::cases::error::CaseError;
use crate::cases::file::{ControllerFile, SolverFile};
use crate::cases::{Case, ControllerKind, ControllerSettings};
use crate::controllers::{ParameterCheck, VoltageLoop, paper_design_file};
use crate::design_file::{ControlLoop, DesignFile, DesignFileError, loop_name};
use crate::number::Num;
use crate::plant::{Evaluation, MetricsOptions, SYNC_LOSS_THRESHOLD_MAX_DEG, SimError, SimOptions, Solver};

/// `controller.voltage_loop.range_deg` when not given: the angle reference moves at most 20°
/// from the prefault angle, a change of operating point the size of a line outage's.
const DEFAULT_VOLTAGE_LOOP_RANGE_DEG: f64 = 20.0;

impl Loader<'_> {
    pub(super) fn controller(
        &self,
        f: Option<&ControllerFile>,
        control_loop: ControlLoop,
        machines: usize,
        library: bool,
    ) -> Result<ControllerSettings, CaseError> {
        let design = self.design(f.and_then(|f| f.design.as_deref()), control_loop)?;
        let mut s = ControllerSettings::defaults(control_loop, design);
        let Some(f) = f else {
            return Ok(s);
        };
        if let Some(run) = &f.run {
            if run.is_empty() {
                return Err(self.invalid("controller.run", "name at least one controller"));
            }
            s.run = select(run, control_loop, machines, &s.design, library, |k| {
                format!("controller.run[{k}]")
            })
            .map_err(|(key, problem)| self.invalid(key, problem))?;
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
        if let Some(v) = &f.voltage_loop {
            if control_loop != ControlLoop::Excitation {
                return Err(self.invalid(
                    "controller.voltage_loop",
                    "the voltage loop moves the excitation law's angle reference; this scenario's loop drives the steam valve",
                ));
            }
            if !s.run.contains(&ControllerKind::Derived) {
                return Err(self.invalid(
                    "controller.voltage_loop",
                    "the voltage loop moves the derived law's angle reference; `controller.run` has no \"derived\"",
                ));
            }
            let time_constant =
                self.positive("controller.voltage_loop.time_constant".into(), v.time_constant)?;
            let range_deg = v.range_deg.unwrap_or(DEFAULT_VOLTAGE_LOOP_RANGE_DEG);
            if !(range_deg > 0.0 && range_deg <= 90.0) {
                return Err(self.invalid(
                    "controller.voltage_loop.range_deg",
                    format!(
                        "must lie in (0, 90] degrees (the angle reference may move that far), got {}",
                        Num(range_deg)
                    ),
                ));
            }
            let reactive_droop = v.reactive_droop.unwrap_or(0.0);
            if !(reactive_droop.is_finite() && reactive_droop >= 0.0) {
                return Err(self.invalid(
                    "controller.voltage_loop.reactive_droop",
                    format!(
                        "must be finite and at least 0 (p.u. of voltage per p.u. of reactive power), got {}",
                        Num(reactive_droop)
                    ),
                ));
            }
            s.voltage_loop = Some(VoltageLoop {
                time_constant,
                range: range_deg.to_radians(),
                reactive_droop,
            });
        }
        if let Some(r) = &f.frequency_reference {
            if control_loop != ControlLoop::Excitation || !s.run.contains(&ControllerKind::Derived) {
                return Err(self.invalid(
                    "controller.frequency_reference",
                    "the frequency-following reference is the derived excitation law's; this scenario runs no derived excitation law",
                ));
            }
            s.frequency_reference = Some(self.positive(
                "controller.frequency_reference.time_constant".into(),
                r.time_constant,
            )?);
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
        if o.sync_loss_threshold_deg > SYNC_LOSS_THRESHOLD_MAX_DEG {
            return Err(self.invalid(
                "solver.sync_loss_threshold_deg",
                format!(
                    "must lie in (0, {SYNC_LOSS_THRESHOLD_MAX_DEG}] degrees (beyond a full turn a machine has slipped a pole), got {}",
                    Num(o.sync_loss_threshold_deg)
                ),
            ));
        }
        if let Some(band) = f.settle_band_deg {
            m.settle_band_deg = self.positive("solver.settle_band_deg".into(), band)?;
            // A band as wide as the loss-of-synchronism threshold calls every held run settled.
            if band >= o.sync_loss_threshold_deg {
                return Err(self.invalid(
                    "solver.settle_band_deg",
                    format!(
                        "must be below sync_loss_threshold_deg ({} degrees), got {}",
                        Num(o.sync_loss_threshold_deg),
                        Num(band)
                    ),
                ));
            }
        }
        if let Some(w) = f.settle_window {
            m.settle_window = self.positive("solver.settle_window".into(), w)?;
        }
        Ok((o, m))
    }
}

impl Loader<'_> {
    /// The design file of the scenario: `path` (relative to the scenario), or the paper's
    /// design of the loop; it must declare the scenario's loop.
    fn design(&self, path: Option<&str>, control_loop: ControlLoop) -> Result<DesignFile, CaseError> {
        let wrap = |e: DesignFileError| CaseError::Design {
            file: self.file.to_path_buf(),
            source: Box::new(e),
        };
        let file = match path {
            None => paper_design_file(control_loop).map_err(wrap)?,
            Some(path) => {
                let path = resolve(self.file, path);
                if !path.is_file() {
                    return Err(self.invalid(
                        "controller.design",
                        format!("design file {} does not exist", path.display()),
                    ));
                }
                DesignFile::load(&path).map_err(wrap)?
            }
        };
        match other_loop(&file, control_loop) {
            Some(problem) => Err(self.invalid("controller.design", problem)),
            None => Ok(file),
        }
    }
}

/// Why `design` cannot serve a `control_loop` scenario: it designs another loop.
fn other_loop(design: &DesignFile, control_loop: ControlLoop) -> Option<String> {
    (design.control_loop != control_loop).then(|| {
        format!(
            "{} designs the {} loop, the scenario's control_loop is {}",
            design.source.display(),
            loop_name(design.control_loop),
            loop_name(control_loop)
        )
    })
}

/// The controllers named by `names`, each known, supported by the scenario and listed once;
/// an error is `(key, problem)` with `key(k)` naming entry `k`.
pub(crate) fn select(
    names: &[String],
    control_loop: ControlLoop,
    machines: usize,
    design: &DesignFile,
    library: bool,
    key: impl Fn(usize) -> String,
) -> Result<Vec<ControllerKind>, (String, String)> {
    if names.is_empty() {
        return Err((key(0), "name at least one controller".into()));
    }
    let mut run = Vec::new();
    for (k, name) in names.iter().enumerate() {
        let kind = ControllerKind::from_name(name).ok_or_else(|| {
            let all: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.name()).collect();
            let problem = format!(
                "unknown controller \"{name}\" (expected one of {})",
                all.join(", ")
            );
            (key(k), problem)
        })?;
        if let Some(problem) = kind.unsupported(control_loop, machines, design, library) {
            return Err((key(k), problem));
        }
        if run.contains(&kind) {
            return Err((key(k), format!("\"{name}\" is listed twice")));
        }
        run.push(kind);
    }
    Ok(run)
}

impl Case {
    /// The case with `design` as its design file instead of `controller.design`, checked as
    /// the loader checks that key (its loop, and the controllers it must support).
    pub fn with_design(mut self, design: DesignFile) -> Result<Case, CaseError> {
        let invalid = |key: String, problem: String| CaseError::Invalid {
            file: self.source.clone(),
            key,
            problem,
        };
        if let Some(problem) = other_loop(&design, self.control_loop) {
            return Err(invalid("controller.design".into(), problem));
        }
        let names: Vec<String> = self.controller.run.iter().map(|k| k.name().to_string()).collect();
        let key = |k| format!("controller.run[{k}]");
        let library = self.generators.is_some();
        self.controller.run = select(
            &names,
            self.control_loop,
            self.machines.len(),
            &design,
            library,
            key,
        )
        .map_err(|(key, problem)| invalid(key, problem))?;
        self.controller.design = design;
        Ok(self)
    }

    /// The case with `names` as its controllers (e.g. from the command line) instead of its
    /// `[controller] run`, checked as the loader checks that list; `key(k)` names entry `k`
    /// in errors (e.g. `--controller`).
    pub fn with_controllers(
        mut self,
        names: &[String],
        key: impl Fn(usize) -> String,
    ) -> Result<Case, CaseError> {
        let c = &self.controller;
        let library = self.generators.is_some();
        self.controller.run = select(
            names,
            self.control_loop,
            self.machines.len(),
            &c.design,
            library,
            key,
        )
        .map_err(|(key, problem)| CaseError::Invalid {
            file: self.source.clone(),
            key,
            problem,
        })?;
        Ok(self)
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
