//! How fast GENROU's d-axis damper must be for a law designed on the one-axis model to settle
//! on it (docs/models.md §7, "The derived law on a library machine").
//!
//! `cargo run --release --example genrou_damper [-- SCENARIO.toml]` (default
//! `data/scenarios/ieee39_practical_detailed.toml`) runs the scenario's `derived` controller
//! with every GENROU record's `T''d0` as the `.dyr` file has it, then set to 20, 10, 5 and 1 ms;
//! with `X''d = X'd` (the damper without effect on the d axis); and with the leakage reactance
//! `Xl` set to half of `X''d`; and with the q axis's transient time constant `T'q0` at 0.05 s
//! and at 100 s. Everything else is the scenario's own. For each it prints the
//! simulation's verdict and the closed loop's least stable mode at the steady state
//! (`pgdsl modes`). Each variant's `.dyr` file and scenario are written to a directory under
//! the system's temporary directory, which is removed afterwards.
//!
//! The one-axis model has no damper: its field reaches `E'_q` through `T'd0` alone. IEEE 39's
//! data put `Xl` above `X''d` on 9 of its 10 machines, so that the subtransient flux
//! `ψ''_d = γ_d1 E'_q + (1 − γ_d1) ψ_kd` weighs `E'_q` with a negative `γ_d1`: the air-gap flux
//! first moves against the field and catches up through the damper (T''d0 = 30 ms). The
//! practical law, whose gains are of the order of 1e3, turns that into unstable modes of the
//! field loop; with a faster damper or a leakage below `X''d` they are gone.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use systems::analysis::{design, modes, prepare, simulate_case};
use systems::cases::{Case, ControllerKind, LineReading};

const DEFAULT: &str = "data/scenarios/ieee39_practical_detailed.toml";

/// The GENROU record's fields after `BUS 'GENROU' ID`: T'do, T''do, T'qo, T''qo, H, D, Xd, Xq,
/// X'd, X'q, X''d, Xl, S(1.0), S(1.2).
const T_PP_D0: usize = 1;
const T_P_Q0: usize = 2;
const X_P_D: usize = 8;
const X_PP_D: usize = 10;
const X_L: usize = 11;

/// One variant of the machines' data.
#[derive(Clone, Copy)]
enum Damper {
    AsGiven,
    TimeConstant(f64),
    NoEffect,
    HalfLeakage,
    QAxisTimeConstant(f64),
}

impl Damper {
    fn label(self) -> String {
        match self {
            Damper::AsGiven => "T''d0 as in the .dyr file".into(),
            Damper::TimeConstant(t) => format!("T''d0 = {:.0} ms", t * 1e3),
            Damper::NoEffect => "X''d = X'd".into(),
            Damper::HalfLeakage => "Xl = X''d / 2".into(),
            Damper::QAxisTimeConstant(t) => format!("T'q0 = {t} s"),
        }
    }

    /// The fields of one GENROU record changed for this variant.
    fn apply(self, fields: &mut [String]) -> Result<(), String> {
        if fields.len() < 14 {
            return Err(format!(
                "a GENROU record has {} fields, 14 expected",
                fields.len()
            ));
        }
        match self {
            Damper::AsGiven => {}
            Damper::TimeConstant(t) => fields[T_PP_D0] = format!("{t}"),
            Damper::NoEffect => fields[X_PP_D] = fields[X_P_D].clone(),
            Damper::HalfLeakage => {
                let x = fields[X_PP_D].parse::<f64>().map_err(|e| format!("X''d: {e}"))?;
                fields[X_L] = format!("{}", x / 2.0);
            }
            Damper::QAxisTimeConstant(t) => fields[T_P_Q0] = format!("{t}"),
        }
        Ok(())
    }
}

/// The `.dyr` text with every GENROU record changed by `damper` (records end with `/`).
fn edited_dyr(text: &str, damper: Damper) -> Result<String, String> {
    let mut out = Vec::new();
    for record in text.split('/') {
        let tokens: Vec<&str> = record.split_whitespace().collect();
        if tokens.get(1).is_some_and(|m| m.trim_matches('\'') == "GENROU") {
            let mut fields: Vec<String> = tokens[3..].iter().map(|s| s.to_string()).collect();
            damper.apply(&mut fields)?;
            out.push(format!("\n{} {}", tokens[..3].join(" "), fields.join(" ")));
        } else {
            out.push(record.to_string());
        }
    }
    Ok(out.join("/"))
}

/// A path of the scenario (relative to its directory) made absolute.
fn absolute(dir: &Path, value: &toml::Value) -> Result<PathBuf, String> {
    let path = value.as_str().ok_or("a path in the scenario is not a string")?;
    dir.join(path).canonicalize().map_err(|e| format!("{path}: {e}"))
}

fn run(path: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut scenario: toml::Table = text.parse().map_err(|e| format!("{}: {e}", path.display()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let network = scenario
        .get_mut("network")
        .and_then(|n| n.as_table_mut())
        .ok_or("the scenario has no [network]")?;
    let dynamics = absolute(dir, network.get("dynamics").ok_or("[network] has no dynamics")?)?;
    let file = absolute(dir, network.get("file").ok_or("[network] has no file")?)?;
    network.insert("file".into(), file.display().to_string().into());
    let controller = scenario
        .get_mut("controller")
        .and_then(|c| c.as_table_mut())
        .ok_or("the scenario has no [controller]")?;
    let design_file = absolute(dir, controller.get("design").ok_or("[controller] has no design")?)?;
    controller.insert("design".into(), design_file.display().to_string().into());
    controller.insert("run".into(), toml::Value::Array(vec!["derived".into()]));
    let dyr = std::fs::read_to_string(&dynamics).map_err(|e| format!("{}: {e}", dynamics.display()))?;

    let work = std::env::temp_dir().join(format!("pgdsl_genrou_damper_{}", std::process::id()));
    std::fs::create_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
    println!("{} on GENROU machines, derived law:", path.display());
    println!(
        "{:<28} {:<24} {:>9} {:>11}  least stable mode (1/s, rad/s)",
        "GENROU data", "verdict", "settle s", "max lim s"
    );
    let variants = [
        Damper::AsGiven,
        Damper::TimeConstant(0.02),
        Damper::TimeConstant(0.01),
        Damper::TimeConstant(0.005),
        Damper::TimeConstant(0.001),
        Damper::NoEffect,
        Damper::HalfLeakage,
        Damper::QAxisTimeConstant(0.05),
        Damper::QAxisTimeConstant(100.0),
    ];
    let outcome = variants.iter().try_for_each(|&damper| {
        let dyr_path = work.join("machines.dyr");
        std::fs::write(&dyr_path, edited_dyr(&dyr, damper)?).map_err(|e| e.to_string())?;
        let mut variant = scenario.clone();
        if let Some(n) = variant.get_mut("network").and_then(|n| n.as_table_mut()) {
            n.insert("dynamics".into(), dyr_path.display().to_string().into());
        }
        let scenario_path = work.join("scenario.toml");
        std::fs::write(
            &scenario_path,
            toml::to_string(&variant).map_err(|e| e.to_string())?,
        )
        .map_err(|e| e.to_string())?;
        let case = Case::load(&scenario_path).map_err(|e| e.to_string())?;
        let prepared = prepare(&case, LineReading::Single).map_err(|e| e.to_string())?;
        let designed = design(&case, &case.controller.run).map_err(|e| e.to_string())?;
        let run = simulate_case(&case, &prepared, ControllerKind::Derived, designed.as_ref(), true)
            .map_err(|e| e.to_string())?;
        let m = &run.metrics;
        let settle = m
            .settling_time
            .filter(|_| m.settled)
            .map_or("-".into(), |s| format!("{s:.2}"));
        let limit = m
            .machines
            .iter()
            .map(|k| k.time_on_field_limit)
            .fold(0.0, f64::max);
        let verdict = m.verdict_naming(|k| case.machines[k].name.clone());
        let linear = modes(&case, &prepared, ControllerKind::Derived, designed.as_ref(), 0)
            .map_err(|e| e.to_string())?;
        let least = linear.modes.first().map_or("-".into(), |m| {
            let unstable = linear.unstable().count();
            format!("{:.1} ± j{:.1}; {unstable} unstable", m.real, m.imag)
        });
        println!(
            "{:<28} {verdict:<24} {settle:>9} {limit:>11.2}  {least}",
            damper.label()
        );
        Ok(())
    });
    let _ = std::fs::remove_dir_all(&work);
    outcome
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() > 1 {
        eprintln!("usage: genrou_damper [SCENARIO.toml]");
        return ExitCode::FAILURE;
    }
    let path = PathBuf::from(args.first().map_or(DEFAULT, String::as_str));
    match run(&path) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
