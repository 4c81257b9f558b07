//! The TOML schema as deserialized, before validation.

use super::*;

// ---------------------------------------------------------------------------------------------
// The TOML schema as deserialized.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFile {
    pub(super) title: Option<String>,
    pub(super) control_loop: String,
    pub(super) method: Option<String>,
    pub(super) omega0: f64,
    #[serde(default)]
    pub(super) design: RawDesign,
    #[serde(default)]
    pub(super) printed: RawPrinted,
    #[serde(default)]
    pub(super) machines: Vec<RawMachine>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDesign {
    pub(super) q: Option<Vec<Vec<f64>>>,
    pub(super) epsilon: Option<f64>,
    pub(super) rho: Option<f64>,
    pub(super) tau: Option<f64>,
    pub(super) l: Option<f64>,
    pub(super) c: Option<Vec<f64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPrinted {
    pub(super) mu_times_2pi: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMachine {
    pub(super) name: String,
    pub(super) x_d: Option<f64>,
    pub(super) x_d_prime: Option<f64>,
    pub(super) x_t: Option<f64>,
    pub(super) x_ad: Option<f64>,
    pub(super) t_d0: Option<f64>,
    pub(super) h: Option<f64>,
    pub(super) d: Option<f64>,
    pub(super) t_m: Option<f64>,
    pub(super) t_e: Option<f64>,
    pub(super) r: Option<f64>,
    pub(super) k_m: Option<f64>,
    pub(super) k_e: Option<f64>,
    pub(super) k_c: Option<f64>,
    pub(super) own_susceptance: Option<f64>,
    pub(super) valve_lag: Option<f64>,
    #[serde(default)]
    pub(super) bounds: BTreeMap<String, Vec<f64>>,
    #[serde(default)]
    pub(super) design: RawDesign,
    #[serde(default)]
    pub(super) printed: RawPrintedMachine,
}

impl RawMachine {
    pub(super) fn table1(&self) -> Table1 {
        Table1 {
            x_d: self.x_d,
            x_d_prime: self.x_d_prime,
            x_t: self.x_t,
            x_ad: self.x_ad,
            t_d0: self.t_d0,
            h: self.h,
            d: self.d,
            t_m: self.t_m,
            t_e: self.t_e,
            r: self.r,
            k_m: self.k_m,
            k_e: self.k_e,
            k_c: self.k_c,
        }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPrintedMachine {
    pub(super) p: Option<Vec<Vec<f64>>>,
    pub(super) gains: Option<Vec<f64>>,
}
