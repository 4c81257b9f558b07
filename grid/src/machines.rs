//! Dynamic-model reduction: `.dyr` machine and governor records to the plant's one-axis
//! machine and steam-valve loop, on the system base.
//!
//! # Machines
//! - **GENCLS** becomes a classical machine: `H`, `D` from the record, `x'_d` from the
//!   generator's ZSORCE reactance in the network data (PSS/E's convention for the classical
//!   model). It has no `T'_d0`.
//! - **GENROU** and **GENSAL** become the one-axis (flux-decay) model: `T'_d0`, `H`, `D`,
//!   `x_d`, `x'_d` and `x_q` are kept. Dropped: the subtransient circuits (`T''_d0`, `T''_q0`,
//!   `X''_d`, `X_l`), saturation (`S(1.0)`, `S(1.2)`), and GENROU's q-axis transient circuit
//!   (`T'_q0`, `X'_q`): the one-axis model has `E'_q` only, with `x_q` behind it in the q axis.
//!
//! Conversion from the machine base MBASE to the system base `S_base`:
//! `H_sys = H·MBASE/S_base`, `D_sys = D·MBASE/S_base`, `x_sys = x·S_base/MBASE`. Time
//! constants do not change. An MBASE of 0 (MATPOWER's "not given") is read as `S_base`.
//!
//! # Governors (the plant's steam-valve loop)
//! The plant's loop is `ΔP_m' = −ΔP_m/T_m + (K_m/T_m) ΔX_e`,
//! `ΔX_e' = −ΔX_e/T_e − ω/(T_e R ω0) + u/T_e`: one valve lag and one turbine lag.
//! - **TGOV1** (`R, T1, VMAX, VMIN, T2, T3, Dt`): `T_e = T1` (the valve), `T_m = T3` (the
//!   turbine lag; the lead `T2` of its `(1 + sT2)/(1 + sT3)` block, the part of the power the
//!   high-pressure stage delivers at once, is dropped), `K_m = 1`, `R = R`. `VMAX/VMIN` are kept
//!   as valve limits; the turbine damping `Dt` is dropped.
//! - **IEEEG1** (`K, T1..T7, K1..K8, …`): `R = 1/K`, `T_e = T3` (the servo), `T_m = T4` (the
//!   steam chest), `K_m = K1 + K3 + K5 + K7` (the stage fractions of the high-pressure shaft,
//!   all delivered through the steam chest). Dropped: the governor lead-lag `T1/T2`, the rate
//!   limits `Uo/Uc`, the reheater and crossover lags `T5, T6, T7`, the low-pressure shaft's
//!   fractions `K2, K4, K6, K8`. `PMAX/PMIN` are kept as valve limits.
//!
//! The droop is per unit speed per unit power on MBASE; on the system base
//! `R_sys = R·S_base/MBASE`.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::dyr::{DyrData, GovernorData, MachineData, unused_line};
use crate::error::{GridError, Result};
use crate::model::{Generator, Network};

/// The reduced machine model, on the system base.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum MachineModel {
    /// Constant voltage behind `x'_d`.
    Classical,
    /// One-axis (flux-decay) model.
    OneAxis {
        /// Open-circuit d-axis transient time constant (s).
        td0p: f64,
        xd: f64,
        xq: f64,
    },
    /// A bus the caller marked as infinite: no dynamics.
    InfiniteBus,
}

/// Steam-valve loop parameters (system base).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Turbine {
    /// `TGOV1` or `IEEEG1`.
    pub source: &'static str,
    /// Turbine time constant (s).
    pub t_m: f64,
    /// Valve / servo time constant (s).
    pub t_e: f64,
    /// Droop (p.u. speed per p.u. power on the system base).
    pub r: f64,
    /// Turbine gain.
    pub k_m: f64,
    /// Valve limits (p.u. on MBASE, as stated).
    pub valve_max: f64,
    pub valve_min: f64,
}

/// One machine with its network generator.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Machine {
    pub bus: usize,
    pub id: String,
    /// The `.dyr` model the data came from (`GENCLS`, `GENROU`, `GENSAL`, or `infinite`).
    pub source_model: &'static str,
    pub model: MachineModel,
    /// Inertia constant H (s) on the system base.
    pub h: f64,
    /// Damping D (p.u. on the system base).
    pub d: f64,
    /// Transient reactance x'_d (p.u. on the system base).
    pub xdp: f64,
    pub turbine: Option<Turbine>,
}

/// The machines of a network and the one warning about records not used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Machines {
    pub machines: Vec<Machine>,
    /// Records of model types not used, and records of used types that match no in-service
    /// generator, in one line; `None` when every record was used.
    pub warning: Option<String>,
}

/// Match every in-service generator of `network` with its `.dyr` machine (and governor, if
/// any) and reduce them. Generators at the `(bus, id)` pairs in `infinite` need no record and
/// become [`MachineModel::InfiniteBus`].
pub fn reduce(network: &Network, dyr: &DyrData, infinite: &[(usize, &str)]) -> Result<Machines> {
    let sbase = network.base_mva;
    let key = |bus: usize, id: &str| (bus, id.trim().to_string());
    let mut records = BTreeMap::new();
    for m in &dyr.machines {
        records.insert(key(m.bus, &m.id), m);
    }
    let mut governors = BTreeMap::new();
    for g in &dyr.governors {
        governors.insert(key(g.bus, &g.id), g);
    }
    let mut used_machines = std::collections::BTreeSet::new();
    let mut used_governors = std::collections::BTreeSet::new();
    let mut machines = Vec::with_capacity(network.generators.len());
    for g in &network.generators {
        let k = key(g.bus, &g.id);
        let mbase = if g.mbase > 0.0 { g.mbase } else { sbase };
        let is_infinite = infinite
            .iter()
            .any(|(b, i)| *b == g.bus && i.trim() == g.id.trim());
        let element = |model: &str| format!("generator at bus {} id {:?} ({model})", g.bus, g.id);
        let Some(rec) = records.get(&k) else {
            if is_infinite {
                machines.push(infinite_bus(g, sbase, mbase));
                continue;
            }
            return Err(GridError::MissingDynamics {
                bus: g.bus,
                id: g.id.clone(),
            });
        };
        used_machines.insert(k.clone());
        if is_infinite {
            machines.push(infinite_bus(g, sbase, mbase));
            continue;
        }
        let (source_model, model, h, d, xdp) = match &rec.data {
            MachineData::Gencls { h, d } => ("GENCLS", MachineModel::Classical, *h, *d, g.zsorce_x),
            MachineData::Detailed {
                model,
                td0p,
                h,
                d,
                xd,
                xq,
                xdp,
                ..
            } => {
                positive(&element(model), "T'do", *td0p)?;
                (
                    *model,
                    MachineModel::OneAxis {
                        td0p: *td0p,
                        xd: xd * sbase / mbase,
                        xq: xq * sbase / mbase,
                    },
                    *h,
                    *d,
                    *xdp,
                )
            }
        };
        positive(&element(source_model), "H", h)?;
        let xdp_field = if source_model == "GENCLS" {
            "ZSORCE X (x'd)"
        } else {
            "X'd"
        };
        positive(&element(source_model), xdp_field, xdp)?;
        let turbine = match governors.get(&k) {
            Some(gov) => {
                used_governors.insert(k.clone());
                Some(turbine(&gov.data, sbase, mbase, &element)?)
            }
            None => None,
        };
        machines.push(Machine {
            bus: g.bus,
            id: g.id.clone(),
            source_model,
            model,
            h: h * mbase / sbase,
            d: d * mbase / sbase,
            xdp: xdp * sbase / mbase,
            turbine,
        });
    }
    let mut unused = dyr.unused.clone();
    for (k, m) in &records {
        if !used_machines.contains(k) {
            let name = match m.data {
                MachineData::Gencls { .. } => "GENCLS".to_string(),
                MachineData::Detailed { model, .. } => model.to_string(),
            };
            *unused.entry(format!("{name} (no such generator)")).or_insert(0) += 1;
        }
    }
    for (k, g) in &governors {
        if !used_governors.contains(k) {
            let name = match g.data {
                GovernorData::Tgov1 { .. } => "TGOV1",
                GovernorData::Ieeeg1 { .. } => "IEEEG1",
            };
            *unused.entry(format!("{name} (no such machine)")).or_insert(0) += 1;
        }
    }
    Ok(Machines {
        machines,
        warning: unused_line(&unused),
    })
}

fn infinite_bus(g: &Generator, sbase: f64, mbase: f64) -> Machine {
    Machine {
        bus: g.bus,
        id: g.id.clone(),
        source_model: "infinite",
        model: MachineModel::InfiniteBus,
        h: 0.0,
        d: 0.0,
        xdp: g.zsorce_x * sbase / mbase,
        turbine: None,
    }
}

fn turbine(data: &GovernorData, sbase: f64, mbase: f64, element: &dyn Fn(&str) -> String) -> Result<Turbine> {
    let t = match *data {
        GovernorData::Tgov1 {
            r,
            t1,
            vmax,
            vmin,
            t3,
            ..
        } => {
            let e = element("TGOV1");
            positive(&e, "R", r)?;
            positive(&e, "T1", t1)?;
            positive(&e, "T3", t3)?;
            Turbine {
                source: "TGOV1",
                t_m: t3,
                t_e: t1,
                r: r * sbase / mbase,
                k_m: 1.0,
                valve_max: vmax,
                valve_min: vmin,
            }
        }
        GovernorData::Ieeeg1 {
            k,
            t3,
            t4,
            pmax,
            pmin,
            fractions,
            ..
        } => {
            let e = element("IEEEG1");
            positive(&e, "K", k)?;
            positive(&e, "T3", t3)?;
            positive(&e, "T4", t4)?;
            let k_m = fractions[0] + fractions[2] + fractions[4] + fractions[6];
            positive(&e, "K1+K3+K5+K7", k_m)?;
            Turbine {
                source: "IEEEG1",
                t_m: t4,
                t_e: t3,
                r: sbase / (k * mbase),
                k_m,
                valve_max: pmax,
                valve_min: pmin,
            }
        }
    };
    Ok(t)
}

fn positive(element: &str, field: &'static str, value: f64) -> Result<()> {
    if value > 0.0 {
        Ok(())
    } else {
        Err(GridError::NonPositive {
            element: element.to_string(),
            field,
            value,
        })
    }
}
