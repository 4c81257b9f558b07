//! The sweep parameters and how one value edits a case (or the design file it runs).

use crate::cases::{Case, CaseError, FaultPlace};
use crate::number::Num;
use crate::plant::LineData;

use super::super::cct::Reclosing;

/// A design constant of docs/theory.md §1, set for every machine of the design file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignConstant {
    Epsilon,
    Rho,
    Tau,
    L,
    /// Every `c_m` of the chain.
    C,
    /// `Q = q·I`.
    Q,
}

/// What a sweep axis varies.
#[derive(Debug, Clone, PartialEq)]
pub enum Parameter {
    /// λ of the line fault, from the line's `from` bus.
    Lambda,
    /// The fault duration `τ = t_open − t_on` (s); the reclosing moves with the clearing as the
    /// sweep's `[cct] reclosing` says, and the post-clearing window is kept (as for the CCT).
    Duration,
    /// Factor on the `P_m` set-point of every machine, or of one (index).
    PmScale { machine: Option<usize> },
    /// The `V_t` set-point (p.u.) of every machine, or of one.
    Vt { machine: Option<usize> },
    /// Factor on the reactance `x` of every line, or of one (name).
    XScale { line: Option<String> },
    /// A design constant of the derived law.
    Design(DesignConstant),
}

/// `(file name, constant)` of the design constants.
const DESIGN_NAMES: [(&str, DesignConstant); 6] = [
    ("epsilon", DesignConstant::Epsilon),
    ("rho", DesignConstant::Rho),
    ("tau", DesignConstant::Tau),
    ("l", DesignConstant::L),
    ("c", DesignConstant::C),
    ("q", DesignConstant::Q),
];

/// The parameter names of a sweep file.
pub const PARAMETER_NAMES: [&str; 11] = [
    "lambda",
    "duration",
    "p_m_scale",
    "v_t",
    "x_scale",
    "epsilon",
    "rho",
    "tau",
    "l",
    "c",
    "q",
];

impl Parameter {
    /// The parameter of a name, without its machine or line.
    pub(super) fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "lambda" => Parameter::Lambda,
            "duration" => Parameter::Duration,
            "p_m_scale" => Parameter::PmScale { machine: None },
            "v_t" => Parameter::Vt { machine: None },
            "x_scale" => Parameter::XScale { line: None },
            other => Parameter::Design(DESIGN_NAMES.iter().find(|(n, _)| *n == other)?.1),
        })
    }

    pub fn name(&self) -> &'static str {
        match self {
            Parameter::Lambda => "lambda",
            Parameter::Duration => "duration",
            Parameter::PmScale { .. } => "p_m_scale",
            Parameter::Vt { .. } => "v_t",
            Parameter::XScale { .. } => "x_scale",
            Parameter::Design(c) => DESIGN_NAMES.iter().find(|(_, k)| k == c).map_or("?", |(n, _)| n),
        }
    }

    /// An axis label for figures.
    pub fn label(&self, case: &Case) -> String {
        let machine =
            |m: &Option<usize>| m.map_or_else(|| "all machines".into(), |k| case.machines[k].name.clone());
        match self {
            Parameter::Lambda => "fault location λ (fraction of the line from its `from` bus)".into(),
            Parameter::Duration => "fault duration (s)".into(),
            Parameter::PmScale { machine: m } => format!("P_m scale ({})", machine(m)),
            Parameter::Vt { machine: m } => format!("V_t set-point, p.u. ({})", machine(m)),
            Parameter::XScale { line } => match line {
                None => "line reactance scale (all lines)".into(),
                Some(l) => format!("reactance scale of line {l}"),
            },
            Parameter::Design(c) => format!("design constant {}", Parameter::Design(*c).name()),
        }
    }

    /// Whether the parameter changes the design (only the derived law sees it).
    pub fn is_design(&self) -> bool {
        matches!(self, Parameter::Design(_))
    }

    /// Why `v` is not a value of this parameter.
    pub(super) fn value_problem(&self, v: f64) -> Option<String> {
        let ok = match self {
            Parameter::Lambda => v.is_finite() && (0.0..=1.0).contains(&v),
            Parameter::Duration => v.is_finite() && v >= 0.0,
            Parameter::PmScale { .. } => v.is_finite(),
            _ => v.is_finite() && v > 0.0,
        };
        (!ok).then(|| {
            let need = match self {
                Parameter::Lambda => "in [0, 1]",
                Parameter::Duration => "≥ 0",
                Parameter::PmScale { .. } => "finite",
                _ => "positive",
            };
            format!("{} values must be {need}, got {}", self.name(), Num(v))
        })
    }
}

/// Sets parameter `p` to `v` on `case` (a design constant: on its design file,
/// `case.controller.design`).
pub(super) fn apply(case: &mut Case, p: &Parameter, v: f64, reclosing: Reclosing) -> Result<(), CaseError> {
    let invalid = |key: &str, problem: String| CaseError::Invalid {
        file: case.source.clone(),
        key: key.into(),
        problem,
    };
    match p {
        Parameter::Lambda => match case.fault.as_mut().map(|f| &mut f.place) {
            Some(FaultPlace::Line { lambda, .. }) => *lambda = v,
            _ => return Err(invalid("fault.lambda", "λ needs a line fault".into())),
        },
        Parameter::Duration => {
            let Some(f) = case.fault.as_mut() else {
                return Err(invalid("fault", "a fault duration needs a [fault]".into()));
            };
            let shift = f.t_on + v - f.t_open;
            f.t_open += shift;
            case.horizon += shift;
            match (f.t_reclose.as_mut(), reclosing) {
                (Some(t), Reclosing::KeepOpenInterval) => *t += shift,
                (Some(t), Reclosing::KeepTime) if *t <= f.t_open => {
                    let problem =
                        format!("a duration of {v} s clears after the reclosing at t_reclose = {t} s");
                    return Err(invalid("fault.t_reclose", problem));
                }
                _ => {}
            }
        }
        Parameter::PmScale { machine } => {
            for (k, s) in case.setpoints.iter_mut().enumerate() {
                if machine.is_none_or(|m| m == k) {
                    s.p_m *= v;
                }
            }
        }
        Parameter::Vt { machine } => {
            for (k, s) in case.setpoints.iter_mut().enumerate() {
                if machine.is_none_or(|m| m == k) {
                    s.v_t = v;
                }
            }
        }
        Parameter::XScale { line } => {
            let scaled = case.network.with_lines(|_, l| {
                let scale = if line.as_ref().is_none_or(|name| *name == l.name) {
                    v
                } else {
                    1.0
                };
                vec![LineData {
                    x: l.x * scale,
                    ..l.clone()
                }]
            });
            case.network = scaled.map_err(|e| invalid("lines", e.to_string()))?.0;
        }
        Parameter::Design(c) => {
            for m in &mut case.controller.design.machines {
                let d = &mut m.design;
                match c {
                    DesignConstant::Epsilon => d.epsilon = v,
                    DesignConstant::Rho => d.rho = v,
                    DesignConstant::Tau => d.tau = v,
                    DesignConstant::L => d.l = v,
                    DesignConstant::C => d.c.iter_mut().for_each(|c| *c = v),
                    DesignConstant::Q => {
                        let k = d.q.nrows();
                        d.q = pgdsl::Design::scaled_identity(k, v);
                    }
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cases::paper_case;

    const KEEP: Reclosing = Reclosing::KeepOpenInterval;

    #[test]
    fn each_parameter_edits_its_field_only() {
        let base = paper_case(1).unwrap();
        let mut c = base.clone();
        apply(&mut c, &Parameter::Design(DesignConstant::Epsilon), 5.0, KEEP).unwrap();
        apply(&mut c, &Parameter::Design(DesignConstant::Q), 0.5, KEEP).unwrap();
        apply(&mut c, &Parameter::Design(DesignConstant::C), 0.2, KEEP).unwrap();
        for m in &c.controller.design.machines {
            assert_eq!((m.design.epsilon, m.design.c.as_slice()), (5.0, &[0.2][..]));
            assert_eq!(m.design.q, pgdsl::Design::scaled_identity(2, 0.5));
        }
        let mut only_design = c.clone();
        only_design.controller.design = base.controller.design.clone();
        assert_eq!(
            only_design, base,
            "a design constant leaves the rest of the case alone"
        );

        // Duration 0.3 s: cleared at 0.4 s, the 0.75 s open interval and 5.75 s window kept.
        apply(&mut c, &Parameter::Duration, 0.3, KEEP).unwrap();
        let f = c.fault.as_ref().unwrap();
        assert!((f.t_open - 0.4).abs() < 1e-12 && (f.t_reclose.unwrap() - 1.15).abs() < 1e-12);
        assert!((c.horizon - 6.15).abs() < 1e-12);
        let err = apply(&mut base.clone(), &Parameter::Duration, 0.95, Reclosing::KeepTime).unwrap_err();
        assert_eq!(err.key(), Some("fault.t_reclose"));

        let mut c = base.clone();
        apply(
            &mut c,
            &Parameter::XScale {
                line: Some("1-3".into()),
            },
            2.0,
            KEEP,
        )
        .unwrap();
        let x: Vec<f64> = c.network.lines().iter().map(|l| l.x).collect();
        assert_eq!(x, [0.55, 1.06, 0.6]);
        apply(&mut c, &Parameter::PmScale { machine: Some(1) }, 0.5, KEEP).unwrap();
        apply(&mut c, &Parameter::Vt { machine: None }, 1.05, KEEP).unwrap();
        apply(&mut c, &Parameter::Lambda, 0.7, KEEP).unwrap();
        assert_eq!(c.setpoints[0].p_m, base.setpoints[0].p_m);
        assert_eq!(c.setpoints[1].p_m, 0.5 * base.setpoints[1].p_m);
        assert!(c.setpoints.iter().all(|s| s.v_t == 1.05));
        assert!(matches!(c.fault.as_ref().unwrap().place, FaultPlace::Line { lambda, .. } if lambda == 0.7));
    }
}
