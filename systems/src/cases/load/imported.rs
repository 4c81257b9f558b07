//! `[network]`: a scenario on a standard network file (`crate::imported`).

use super::settings::resolve;
use super::{Loader, Parts};
use crate::cases::case::ImportedNetwork;
use crate::cases::error::CaseError;
use crate::cases::file::{CaseFile, NetworkFile};
use crate::imported::{ImportOptions, Imported, Islands, MachineModels};
use crate::plant::Setpoint;
use crate::plant::components::registry::Reading;

impl Loader<'_> {
    /// The network, machines and power-flow steady state of the files `[network]` names.
    pub(super) fn imported(&self, n: &NetworkFile, f: &CaseFile) -> Result<Parts, CaseError> {
        for (key, given) in [
            ("buses", !f.buses.is_empty()),
            ("lines", !f.lines.is_empty()),
            ("machines", !f.machines.is_empty()),
            ("omega0", f.omega0.is_some()),
        ] {
            if given {
                return Err(self.invalid(
                    key,
                    "comes from the [network] files: remove it, or remove [network]",
                ));
            }
        }
        let frequency_hz = self.positive("network.frequency".into(), n.frequency.unwrap_or(60.0))?;
        let islands = match n.islands.as_deref() {
            None => Islands::Refuse,
            Some(s) => Islands::parse(s).ok_or_else(|| {
                self.invalid(
                    "network.islands",
                    format!(
                        "{s:?}: must be \"refuse\" (the default) or \"main\" (study the main island alone)"
                    ),
                )
            })?,
        };
        let options = ImportOptions {
            frequency_hz,
            infinite: n.infinite.iter().map(|g| (g.bus, g.id.clone())).collect(),
            islands,
            ..ImportOptions::default()
        };
        let (file, dynamics) = (resolve(self.file, &n.file), resolve(self.file, &n.dynamics));
        let imported =
            Imported::load(&file, &dynamics, &options).map_err(|e| self.invalid("network", e.to_string()))?;
        let plant = &imported.plant;
        let has_controls = imported.has_controls();
        let models = match n.machines.as_deref() {
            None if has_controls => Some(MachineModels::Detailed),
            None | Some("paper") => None,
            Some(s) => Some(MachineModels::parse(s).ok_or_else(|| {
                self.invalid(
                    "network.machines",
                    format!(
                        "{s:?}: must be \"detailed\" (the .dyr machine models with their controls), \"one_axis\" (the design model with the .dyr controls) or \"paper\" (the paper's machines)"
                    ),
                )
            })?),
        };
        let reading = match n.reading.as_deref() {
            None | Some("psse") => Reading::Psse,
            Some("andes") => Reading::Andes,
            Some(s) => {
                return Err(self.invalid(
                    "network.reading",
                    format!("{s:?}: must be \"psse\" (the default) or \"andes\" (ANDES 2.0's reading of the models' data)"),
                ));
            }
        };
        if n.reading.is_some() && models.is_none() {
            return Err(self.invalid(
                "network.reading",
                "reads the .dyr models' data, which the paper's machines do not use: set machines = \"detailed\" or \"one_axis\"",
            ));
        }
        let generators = match models {
            Some(m) => Some(
                imported
                    .generators(m, reading)
                    .map_err(|e| self.invalid("network.dynamics", e.to_string()))?,
            ),
            None => None,
        };
        let mut warnings = imported.warnings.clone();
        if models == Some(MachineModels::Detailed) {
            warnings.extend(imported.negative_damper_leakage());
        }
        if models.is_none() && !imported.machines.controls.is_empty() {
            let records: Vec<String> = imported
                .machines
                .controls
                .iter()
                .map(|(model, n)| format!("{model} ×{n}"))
                .collect();
            warnings.push(format!(
                "{}: its exciter and stabilizer records ({}) are not run: the paper's machines have none (machines = \"detailed\" or \"one_axis\" runs them)",
                dynamics.display(),
                records.join(", ")
            ));
        }
        let mut machines = plant.machines().to_vec();
        let l = &f.limits;
        for (key, given) in [
            ("limits.x_e", l.x_e.is_some()),
            ("limits.x_e_rate", l.x_e_rate.is_some()),
            ("limits.p_c", l.p_c.is_some()),
        ] {
            if given {
                return Err(self.invalid(
                    key,
                    "comes from the governor records (TGOV1 VMAX/VMIN, IEEEG1 PMAX/PMIN) of the [network] dynamics file: remove it",
                ));
            }
        }
        // `[limits] e_f`: the field ceiling of every paper machine (which has no exciter, so no
        // limit otherwise) and of a law's field on a library machine.
        if l.e_f.is_some() {
            let (field, _) = self.limits("limits", l, None)?;
            machines.iter_mut().for_each(|m| m.field_limits = field);
        }
        let setpoints = imported
            .terminals
            .iter()
            .map(|t| Setpoint {
                p_m: t.p_g,
                v_t: t.vm,
            })
            .collect();
        Ok(Parts {
            omega0: plant.omega0(),
            network: plant.network().clone(),
            machines,
            setpoints,
            printed: vec![None; plant.n_machines()],
            power_flow: Some(imported.terminals.clone()),
            imported: Some(ImportedNetwork {
                file,
                dynamics,
                buses: imported.data.buses.len(),
                iterations: imported.flow.iterations,
                max_mismatch: imported.flow.max_mismatch,
                warnings,
                machines: models.map_or("paper", MachineModels::name),
            }),
            generators,
            has_controls,
        })
    }
}
