//! Against ANDES 2.0 (`data/reference/andes/`): the networks' own models and controls
//! (GENROU/GENCLS machines with their `.dyr` exciters, stabilizers and governors), read as
//! ANDES reads their data (`reading = "andes"`), on the same events as
//! `test_reference_andes.rs` (a bus fault of `x = 1e-4` p.u. removed after five cycles; a
//! line tripped for good).
//!
//! The figures: `cargo test --release -p pgdsl-suite --test test_reference_andes_standard --
//! --nocapture` (the table of the acceptance test), and per machine with
//! `ANDES_MACHINES=1 … -- --ignored --nocapture` (`ANDES_SYSTEMS`, `ANDES_RUNS` select).

use std::collections::BTreeMap;
use std::path::PathBuf;

use systems::analysis::{controls, prepare, simulate_case};
use systems::cases::{Case, ControllerKind, LineReading};
use systems::plant::closed_loop_derivative;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A reference CSV: its columns by name.
struct Reference {
    columns: BTreeMap<String, Vec<f64>>,
}

impl Reference {
    fn load(name: &str) -> Self {
        let text = std::fs::read_to_string(root().join("data/reference/andes").join(name)).unwrap();
        let mut lines = text.lines();
        let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
        let mut columns: BTreeMap<String, Vec<f64>> =
            header.iter().map(|h| (h.clone(), Vec::new())).collect();
        for l in lines {
            for (h, v) in header.iter().zip(l.split(',')) {
                columns.get_mut(h).unwrap().push(v.parse().unwrap());
            }
        }
        Self { columns }
    }

    fn get(&self, name: &str) -> &[f64] {
        self.columns
            .get(name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }
}

/// `v` at time `t` by linear interpolation in the trace `(ts, vs)`; at an instant the trace
/// holds twice (an event), the value before it, as the reference stores.
fn at(ts: &[f64], vs: &[f64], t: f64) -> f64 {
    let k = ts.partition_point(|&x| x < t);
    if k == 0 {
        return vs[0];
    }
    if k >= ts.len() {
        return vs[ts.len() - 1];
    }
    let (t0, t1) = (ts[k - 1], ts[k]);
    if t1 == t0 {
        return vs[k];
    }
    vs[k - 1] + (vs[k] - vs[k - 1]) * (t - t0) / (t1 - t0)
}

/// A system of the reference: its files (relative to `data/scenarios/`), its fault bus and
/// its tripped line.
struct System {
    name: &'static str,
    network: &'static str,
    dynamics: &'static str,
    bus: &'static str,
    line: &'static str,
}

const SYSTEMS: &[System] = &[
    System {
        name: "kundur_full",
        network: "../networks/psse/kundur/kundur.raw",
        dynamics: "../networks/psse/kundur/kundur_full.dyr",
        bus: "10",
        line: "7-8",
    },
    // Kundur with typical SEXS or IEEET1 exciters in place of EXDC2: the library's exciters
    // that no shipped network has (data/networks/README.md).
    System {
        name: "kundur_sexs",
        network: "../networks/psse/kundur/kundur.raw",
        dynamics: "../networks/psse/kundur/kundur_sexs.dyr",
        bus: "10",
        line: "7-8",
    },
    System {
        name: "kundur_ieeet1",
        network: "../networks/psse/kundur/kundur.raw",
        dynamics: "../networks/psse/kundur/kundur_ieeet1.dyr",
        bus: "10",
        line: "7-8",
    },
    System {
        name: "ieee14",
        network: "../networks/psse/ieee14/ieee14.raw",
        dynamics: "../networks/psse/ieee14/ieee14.dyr",
        bus: "4",
        line: "1-2",
    },
    System {
        name: "npcc_full",
        network: "../networks/psse/npcc/npcc.raw",
        dynamics: "../networks/psse/npcc/npcc_full.dyr",
        bus: "52",
        line: "127-132",
    },
    System {
        name: "wecc_full",
        network: "../networks/psse/wecc/wecc.raw",
        dynamics: "../networks/psse/wecc/wecc_full.dyr",
        bus: "75",
        line: "63-141",
    },
    System {
        name: "ieee39_full",
        network: "../networks/matpower/case39.m",
        dynamics: "../networks/psse/ieee39/ieee39_full.dyr",
        bus: "22",
        line: "16-21",
    },
];

const BUS_FAULT: &str = "[fault]\nbus = \"BUS\"\nt_on = 1.0\nt_open = 1.0833333333333333\nclear_by = \"remove_fault\"\nx = 1e-4\n";
const LINE_TRIP: &str = "[[events]]\nt = 1.0\ntrip = \"LINE\"\n";

/// The scenario of `system`'s `run` (`flat`, `busfault`, `linetrip`): the `.dyr` models and
/// controls in ANDES's reading.
fn scenario(system: &System, run: &str) -> Case {
    let (events, horizon) = match run {
        "flat" => (String::new(), 2.0),
        "busfault" => (BUS_FAULT.replace("BUS", system.bus), 10.0),
        "linetrip" => (LINE_TRIP.replace("LINE", system.line), 10.0),
        _ => unreachable!(),
    };
    let text = format!(
        "name = \"{}_{run}\"\ncontrol_loop = \"excitation\"\nhorizon = {horizon}\n\
         [network]\nfile = \"{}\"\ndynamics = \"{}\"\nmachines = \"detailed\"\nreading = \"andes\"\n\
         {events}\n\
         [controller]\nrun = [\"standard\"]\n\
         [solver]\nrtol = 1e-8\natol = 1e-10\nmax_step = 2e-3\nmax_steps_per_segment = 5000000\n",
        system.name, system.network, system.dynamics,
    );
    let path = root()
        .join("data/scenarios")
        .join(format!("{}_{run}.toml", system.name));
    Case::parse(&text, &path).unwrap()
}

/// The worst difference of one quantity: its size, the machine and the time.
#[derive(Debug, Clone, Default)]
struct Worst {
    value: f64,
    machine: String,
    t: f64,
}

impl Worst {
    fn see(&mut self, value: f64, machine: &str, t: f64) {
        if value > self.value {
            *self = Self {
                value,
                machine: machine.to_string(),
                t,
            };
        }
    }
}

/// The comparison of one run.
#[derive(Debug, Default)]
struct Comparison {
    /// Relative rotor angle (degrees), against the first machine.
    angle: Worst,
    /// Terminal voltage (p.u.).
    v_t: Worst,
    /// Field voltage, as a fraction of the reference's range over the run.
    e_f: Worst,
    /// Field voltage (p.u.), absolute.
    e_f_abs: Worst,
    /// Per machine: (angle, v_t, e_f fraction, e_f abs, p_m, p_e) worst.
    per_machine: Vec<(String, [Worst; 6])>,
    wall_s: f64,
}

/// `system`'s `run` simulated here and compared with the reference at its sample times.
fn compare(system: &System, run: &str) -> Comparison {
    let case = scenario(system, run);
    let reference = Reference::load(&format!("{}_{run}.csv", system.name));
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let started = std::time::Instant::now();
    let out = simulate_case(&case, &prepared, ControllerKind::Standard, None, true).unwrap();
    let wall_s = started.elapsed().as_secs_f64();
    let tr = &out.result.trace;
    let names: Vec<&str> = case.machines.iter().map(|m| m.name.as_str()).collect();
    let t_ref = reference.get("t");
    let first = reference.get(&format!("delta_deg_{}", names[0]));
    let ours_first = &tr.machines[0].delta_deg;
    let mut c = Comparison {
        wall_s,
        ..Default::default()
    };
    for (i, name) in names.iter().enumerate() {
        let m = &tr.machines[i];
        let mut w: [Worst; 6] = Default::default();
        let delta = reference.get(&format!("delta_deg_{name}"));
        let v_t = reference.get(&format!("v_t_{name}"));
        let e_f = reference.get(&format!("e_f_{name}"));
        let p_m = reference.get(&format!("p_m_{name}"));
        let p_e = reference.get(&format!("p_e_{name}"));
        let (lo, hi) = e_f
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        let range = hi - lo;
        for (k, &t) in t_ref.iter().enumerate() {
            let ours = at(&tr.t, &m.delta_deg, t) - at(&tr.t, ours_first, t);
            w[0].see((ours - (delta[k] - first[k])).abs(), name, t);
            w[1].see((at(&tr.t, &m.v_t, t) - v_t[k]).abs(), name, t);
            let d_ef = (at(&tr.t, &m.e_f, t) - e_f[k]).abs();
            if range > 1e-9 {
                w[2].see(d_ef / range, name, t);
            }
            w[3].see(d_ef, name, t);
            w[4].see((at(&tr.t, &m.p_m, t) - p_m[k]).abs(), name, t);
            w[5].see((at(&tr.t, &m.p_e, t) - p_e[k]).abs(), name, t);
        }
        for (all, one) in [&mut c.angle, &mut c.v_t, &mut c.e_f, &mut c.e_f_abs]
            .into_iter()
            .zip(&w)
        {
            all.see(one.value, &one.machine, one.t);
        }
        c.per_machine.push((name.to_string(), w));
    }
    c
}

/// The acceptance of the component library's standard models (the targets): over
/// 10 s of a bus fault and of a line trip, on every system of the reference, the relative rotor
/// angles agree within 0.5°, the terminal voltages within 5e-3 p.u. and the field voltages
/// within 2 % of their range (the reference's max − min over the run, per machine).
#[test]
fn standard_models_agree_with_the_reference() {
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for system in SYSTEMS {
        for run in ["busfault", "linetrip"] {
            let c = compare(system, run);
            report.push(format!(
                "{:<12} {run:<9} Δangle {:.4}° ({} t = {} s)  ΔV_t {:.1e} p.u. ({} t = {} s)  ΔE_f {:.2} % of range ({} t = {} s)  [{:.2} s]",
                system.name,
                c.angle.value,
                c.angle.machine,
                c.angle.t,
                c.v_t.value,
                c.v_t.machine,
                c.v_t.t,
                100.0 * c.e_f.value,
                c.e_f.machine,
                c.e_f.t,
                c.wall_s,
            ));
            if c.angle.value > 0.5 || c.v_t.value > 5e-3 || c.e_f.value > 0.02 {
                failures.push(report.last().unwrap().clone());
            }
        }
    }
    println!("{}", report.join("\n"));
    assert!(
        failures.is_empty(),
        "beyond the targets:\n{}",
        failures.join("\n")
    );
}

/// The steady state is the reference's and an equilibrium: at t = 0 every derivative of the
/// closed loop (machines, exciters, stabilizers, governors) vanishes, a 2 s run without an
/// event stays where it started, and the initial angles, voltages and field voltages are
/// ANDES's (its flat runs are bit-constant).
#[test]
fn standard_models_start_in_the_reference_s_equilibrium() {
    let mut report = Vec::new();
    for system in SYSTEMS {
        let case = scenario(system, "flat");
        let prepared = prepare(&case, LineReading::Single).unwrap();
        let plant = &prepared.study.plant;
        let net = plant.reduce_intact().unwrap();
        let laws = controls(&case, &prepared, ControllerKind::Standard, None).unwrap();
        let op = &prepared.op;
        let mut dx = vec![0.0; op.state.len()];
        let d = vec![0.0; plant.n_machines()];
        closed_loop_derivative(plant, &net, op, &laws, &d, 0.0, &op.state, &mut dx).unwrap();
        let derivative = dx.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let out = simulate_case(&case, &prepared, ControllerKind::Standard, None, true).unwrap();
        let tr = &out.result.trace;
        let drift = |f: &dyn Fn(usize, usize) -> f64| {
            (0..tr.machines.len())
                .flat_map(|i| (0..tr.t.len()).map(move |k| (i, k)))
                .fold(0.0_f64, |m, (i, k)| m.max((f(i, k) - f(i, 0)).abs()))
        };
        let angle = drift(&|i, k| tr.machines[i].delta_deg[k] - tr.machines[0].delta_deg[k]);
        let v_t = drift(&|i, k| tr.machines[i].v_t[k]);
        let e_f = drift(&|i, k| tr.machines[i].e_f[k]);
        let c = compare(system, "flat");
        report.push(format!(
            "{:<12} max |x'(0)| {derivative:.1e}; drift over 2 s: angle {angle:.1e}°, V_t {v_t:.1e}, E_f {e_f:.1e}; \
             against ANDES: angle {:.1e}° ({}), V_t {:.1e}, E_f {:.1e} ({})",
            system.name, c.angle.value, c.angle.machine, c.v_t.value, c.e_f_abs.value, c.e_f_abs.machine,
        ));
        assert!(derivative < 1e-8, "{}", report.last().unwrap());
        assert!(
            angle < 1e-6 && v_t < 1e-8 && e_f < 1e-8,
            "{}",
            report.last().unwrap()
        );
        assert!(
            c.angle.value < 1e-3 && c.v_t.value < 1e-8 && c.e_f_abs.value < 1e-4,
            "{}",
            report.last().unwrap()
        );
    }
    println!("{}", report.join("\n"));
}

/// Prints the worst differences per system, run, quantity and machine:
/// `cargo test --release -p pgdsl-suite --test test_reference_andes_standard -- --ignored --nocapture`.
#[test]
#[ignore = "a report, not a check"]
fn print_standard_model_differences() {
    let only = std::env::var("ANDES_SYSTEMS").ok();
    let runs = std::env::var("ANDES_RUNS").unwrap_or_else(|_| "flat busfault linetrip".into());
    for system in SYSTEMS {
        if let Some(only) = &only
            && !only.split_whitespace().any(|s| s == system.name)
        {
            continue;
        }
        for run in runs.split_whitespace() {
            let c = compare(system, run);
            println!(
                "{} {run}: Δangle {:.4}° ({} t={}), ΔV_t {:.2e} ({} t={}), ΔE_f {:.2}% of range ({} t={}), |ΔE_f| {:.3e} ({} t={}), {:.2} s",
                system.name,
                c.angle.value,
                c.angle.machine,
                c.angle.t,
                c.v_t.value,
                c.v_t.machine,
                c.v_t.t,
                100.0 * c.e_f.value,
                c.e_f.machine,
                c.e_f.t,
                c.e_f_abs.value,
                c.e_f_abs.machine,
                c.e_f_abs.t,
                c.wall_s,
            );
            if std::env::var("ANDES_MACHINES").is_ok() {
                for (name, w) in &c.per_machine {
                    println!(
                        "    {name:>8}: Δδ {:.4} @{:.2}  ΔV {:.2e} @{:.2}  ΔEf {:.2}% {:.2e} @{:.2}  ΔPm {:.2e} @{:.2}  ΔPe {:.2e} @{:.2}",
                        w[0].value,
                        w[0].t,
                        w[1].value,
                        w[1].t,
                        100.0 * w[2].value,
                        w[3].value,
                        w[3].t,
                        w[4].value,
                        w[4].t,
                        w[5].value,
                        w[5].t,
                    );
                }
            }
        }
    }
}
