//! Validation of a parsed case file: ranges, references between buses, lines, machines and
//! the fault, with errors that name the file and key.

use std::path::Path;

use super::case::{Case, Clearing, ControlLoop, FaultPlace, FaultSequence, LineReading};
use super::error::CaseError;
use super::file::{CaseFile, FaultFile, LimitsFile, MachineFile, OneOrMany};
use crate::plant::{
    BusId, Disturbance, FieldLimits, LineData, MachineData, Network, NetworkBuilder, Saturation, Setpoint,
    ValveLimits,
};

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
            Err(self.invalid(key, format!("must be positive, got {v}")))
        }
    }

    pub fn case(&self, f: CaseFile) -> Result<Case, CaseError> {
        if f.name.trim().is_empty() {
            return Err(self.invalid("name", "must not be empty"));
        }
        let control_loop = match f.control_loop.as_str() {
            "excitation" => ControlLoop::Excitation,
            "steam_valve" => ControlLoop::SteamValve,
            other => {
                return Err(self.invalid(
                    "control_loop",
                    format!("expected \"excitation\" or \"steam_valve\", got \"{other}\""),
                ));
            }
        };
        let omega0 = self.positive("omega0".into(), f.omega0)?;
        let horizon = self.positive("horizon".into(), f.horizon)?;
        let network = self.network(&f)?;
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
                return Err(self.invalid(key("p_m"), format!("must be finite, got {}", m.p_m)));
            }
            self.positive(key("v_t"), m.v_t)?;
            setpoints.push(Setpoint {
                p_m: m.p_m,
                v_t: m.v_t,
            });
            printed.push(m.delta0_printed_deg);
        }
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
                    return Err(self.invalid("disturbance.t_on", format!("must be ≥ 0, got {}", d.t_on)));
                }
                if let Some(off) = d.t_off
                    && !(off.is_finite() && off > d.t_on)
                {
                    return Err(self.invalid("disturbance.t_off", format!("must come after t_on, got {off}")));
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
        let controller = self.controller(f.controller.as_ref(), control_loop, machines.len())?;
        let (options, metrics) = self.solver(f.solver.as_ref())?;
        Ok(Case {
            name: f.name,
            title: f.title,
            source: self.file.to_path_buf(),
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
            readings,
            controller,
            options,
            metrics,
        })
    }

    fn network(&self, f: &CaseFile) -> Result<Network, CaseError> {
        if f.buses.is_empty() {
            return Err(self.invalid("buses", "no [[buses]] given"));
        }
        let mut nb = NetworkBuilder::new();
        for (k, b) in f.buses.iter().enumerate() {
            let id = match &b.infinite {
                None => nb.add_bus(&b.name),
                Some(inf) => nb.add_infinite_bus(&b.name, inf.v, inf.angle_deg.to_radians()),
            }
            .map_err(|e| self.invalid(format!("buses[{k}]"), e.to_string()))?;
            nb.set_shunt(id, b.shunt_g, b.shunt_b)
                .map_err(|e| self.invalid(format!("buses[{k}]"), e.to_string()))?;
        }
        let bus_names: Vec<&str> = f.buses.iter().map(|b| b.name.as_str()).collect();
        let find = |key: String, name: &str| -> Result<BusId, CaseError> {
            bus_names
                .iter()
                .position(|b| *b == name)
                .map(BusId)
                .ok_or_else(|| {
                    self.invalid(
                        key,
                        format!("bus `{name}` does not exist (buses: {})", bus_names.join(", ")),
                    )
                })
        };
        for (k, l) in f.lines.iter().enumerate() {
            let key = |field: &str| format!("lines[{k}].{field}");
            if !(l.x.is_finite() && l.x > 0.0) {
                return Err(self.invalid(key("x"), format!("reactance must be positive, got {}", l.x)));
            }
            if !(l.r.is_finite() && l.r >= 0.0) {
                return Err(self.invalid(key("r"), format!("resistance must be ≥ 0, got {}", l.r)));
            }
            let line = LineData {
                name: l.name.clone(),
                from: find(key("from"), &l.from)?,
                to: find(key("to"), &l.to)?,
                r: l.r,
                x: l.x,
                b_charging: l.b_charging,
            };
            nb.add_line(line)
                .map_err(|e| self.invalid(format!("lines[{k}]"), e.to_string()))?;
        }
        nb.build().map_err(|e| self.invalid("buses", e.to_string()))
    }

    fn limits(
        &self,
        key: &str,
        base: &LimitsFile,
        over: Option<&LimitsFile>,
    ) -> Result<(FieldLimits, ValveLimits), CaseError> {
        let pick = |a: Option<[f64; 2]>, b: Option<[f64; 2]>| b.or(a);
        let o = over.copied().unwrap_or_default();
        let mut field = FieldLimits::default();
        let mut valve = ValveLimits::default();
        let ordered = |name: &str, r: [f64; 2]| -> Result<[f64; 2], CaseError> {
            if r[0].is_nan() || r[1].is_nan() || r[0] >= r[1] {
                Err(self.invalid(
                    format!("{key}.{name}"),
                    format!("need [min, max] with min < max, got {r:?}"),
                ))
            } else {
                Ok(r)
            }
        };
        if let Some(r) = pick(base.e_f, o.e_f) {
            let [lo, hi] = ordered("e_f", r)?;
            field = FieldLimits {
                e_f_min: lo,
                e_f_max: hi,
            };
        }
        if let Some(r) = pick(base.x_e, o.x_e) {
            let [lo, hi] = ordered("x_e", r)?;
            valve.x_e_min = lo;
            valve.x_e_max = hi;
        }
        if let Some(r) = pick(base.x_e_rate, o.x_e_rate) {
            let [close, open] = ordered("x_e_rate", r)?;
            if !(close < 0.0 && open > 0.0) {
                return Err(self.invalid(
                    format!("{key}.x_e_rate"),
                    format!("need [closing < 0, opening > 0] in p.u./s, got {r:?}"),
                ));
            }
            valve.rate_close = -close;
            valve.rate_open = open;
        }
        if let Some(r) = pick(base.p_c, o.p_c) {
            let [lo, hi] = ordered("p_c", r)?;
            valve.p_c_min = lo;
            valve.p_c_max = hi;
        }
        Ok((field, valve))
    }

    fn machine(
        &self,
        k: usize,
        m: &MachineFile,
        limits: &LimitsFile,
        network: &Network,
    ) -> Result<MachineData, CaseError> {
        let key = |field: &str| format!("machines[{k}].{field}");
        let bus = network
            .bus_id(&m.bus)
            .ok_or_else(|| self.invalid(key("bus"), format!("bus `{}` does not exist", m.bus)))?;
        let saturation = match &m.saturation {
            None => None,
            Some(s) => Some(
                Saturation::new(&m.name, s.a, s.b, s.n)
                    .map_err(|e| self.invalid(key("saturation"), e.to_string()))?,
            ),
        };
        let lim_key = if m.limits.is_some() {
            key("limits")
        } else {
            "limits".to_string()
        };
        let (field_limits, valve_limits) = self.limits(&lim_key, limits, m.limits.as_ref())?;
        let data = MachineData {
            name: m.name.clone(),
            bus,
            x_d: m.x_d,
            x_d_prime: m.x_d_prime,
            x_t: m.x_t,
            x_ad: m.x_ad,
            t_d0: m.t_d0,
            h: m.h,
            d: m.d,
            t_m: m.t_m,
            t_e: m.t_e,
            r: m.r,
            k_m: m.k_m,
            k_e: m.k_e,
            k_c: m.k_c,
            saturation,
            field_limits,
            valve_limits,
        };
        data.validate()
            .map_err(|e| self.invalid(key(e.parameter), e.to_string()))?;
        Ok(data)
    }

    fn fault(
        &self,
        f: &FaultFile,
        network: &Network,
    ) -> Result<(Option<FaultSequence>, Vec<LineReading>), CaseError> {
        let place = match (&f.line, f.lambda, &f.bus) {
            (Some(line), Some(lambda), None) => {
                let Some(id) = network.line_id(line) else {
                    let names: Vec<&str> = network.lines().iter().map(|l| l.name.as_str()).collect();
                    return Err(self.invalid(
                        "fault.line",
                        format!("line `{line}` does not exist (lines: {})", names.join(", ")),
                    ));
                };
                if !(lambda.is_finite() && (0.0..=1.0).contains(&lambda)) {
                    return Err(self.invalid("fault.lambda", format!("must lie in [0, 1], got {lambda}")));
                }
                // λ = 0 or 1 puts the fault on an end bus, which must not be an infinite bus.
                crate::plant::Fault::on_line(id, lambda)
                    .validate(network)
                    .map_err(|e| self.invalid("fault.lambda", e.to_string()))?;
                FaultPlace::Line {
                    line: line.clone(),
                    lambda,
                }
            }
            (Some(_), None, None) => {
                return Err(self.invalid("fault.lambda", "a line fault needs its location lambda"));
            }
            (None, _, Some(bus)) => {
                if f.lambda.is_some() {
                    return Err(self.invalid("fault.lambda", "a bus fault takes no lambda"));
                }
                let Some(id) = network.bus_id(bus) else {
                    return Err(self.invalid("fault.bus", format!("bus `{bus}` does not exist")));
                };
                crate::plant::Fault::at_bus(id)
                    .validate(network)
                    .map_err(|e| self.invalid("fault.bus", e.to_string()))?;
                FaultPlace::Bus { bus: bus.clone() }
            }
            _ => {
                return Err(self.invalid("fault", "give either `line` and `lambda`, or `bus`"));
            }
        };
        let times_ok = f.t_on.is_finite() && f.t_on >= 0.0 && f.t_open.is_finite() && f.t_open > f.t_on;
        if !times_ok {
            return Err(self.invalid(
                "fault.t_open",
                format!(
                    "need 0 ≤ t_on < t_open, got t_on = {}, t_open = {}",
                    f.t_on, f.t_open
                ),
            ));
        }
        if let Some(t) = f.t_reclose
            && !(t.is_finite() && t > f.t_open)
        {
            return Err(self.invalid("fault.t_reclose", format!("must come after t_open, got {t}")));
        }
        let clear_by = match (f.clear_by.as_deref(), &place) {
            (None | Some("open_line"), FaultPlace::Line { .. }) => Clearing::OpenLine,
            (None | Some("remove_fault"), FaultPlace::Bus { .. }) => Clearing::RemoveFault,
            (Some("remove_fault"), FaultPlace::Line { .. }) => Clearing::RemoveFault,
            (Some("open_line"), FaultPlace::Bus { .. }) => {
                return Err(self.invalid(
                    "fault.clear_by",
                    "a bus fault has no line to open: it is cleared by \"remove_fault\"",
                ));
            }
            (Some(other), _) => {
                return Err(self.invalid(
                    "fault.clear_by",
                    format!("expected \"open_line\" or \"remove_fault\", got \"{other}\""),
                ));
            }
        };
        if clear_by == Clearing::RemoveFault && f.t_reclose.is_some() {
            return Err(self.invalid(
                "fault.t_reclose",
                "nothing is reclosed when the fault is removed without opening a line",
            ));
        }
        let mut readings = Vec::new();
        for (k, r) in f.readings.iter().enumerate() {
            let reading = match r.as_str() {
                "single" => LineReading::Single,
                "double" => LineReading::Double,
                other => {
                    return Err(self.invalid(
                        format!("fault.readings[{k}]"),
                        format!("expected \"single\" or \"double\", got \"{other}\""),
                    ));
                }
            };
            if matches!(place, FaultPlace::Bus { .. }) && reading == LineReading::Double {
                return Err(self.invalid(format!("fault.readings[{k}]"), "\"double\" needs a line fault"));
            }
            if !readings.contains(&reading) {
                readings.push(reading);
            }
        }
        if readings.is_empty() {
            readings.push(LineReading::Single);
        }
        Ok((
            Some(FaultSequence {
                place,
                t_on: f.t_on,
                t_open: f.t_open,
                t_reclose: f.t_reclose,
                clear_by,
            }),
            readings,
        ))
    }
}
