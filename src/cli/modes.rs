//! `pgdsl modes <scenario.toml> [--controller K]... [--count N] [--json]`: the small-signal
//! modes of each controller's closed loop at the scenario's steady state, the least stable
//! first, with the states that take part in each (`docs/analysis.md`, "`pgdsl modes`: modes of
//! the closed loop").

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use serde::Serialize;
use systems::analysis::{ModalAnalysis, case_modes};
use systems::cases::Case;

use super::{CliError, case_warnings, selected, write_warnings};

#[derive(Debug, Args)]
pub struct ModesArgs {
    /// The scenario file, e.g. data/scenarios/ieee39_practical_detailed.toml.
    scenario: PathBuf,
    /// Only this controller (derived, standard, open_loop, …); repeatable.
    #[arg(long = "controller")]
    controllers: Vec<String>,
    /// How many modes to list per controller, the least stable first, with their participation
    /// factors (`--json` lists every eigenvalue, the factors of these).
    #[arg(long, default_value_t = 10)]
    count: usize,
    /// Print one JSON object instead of the tables.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Report<'a> {
    scenario: &'a PathBuf,
    name: &'a str,
    analyses: &'a [ModalAnalysis],
    warnings: &'a [String],
}

pub fn run(args: &ModesArgs, out: &mut impl Write) -> Result<(), CliError> {
    let case = selected(Case::load(&args.scenario)?, &args.controllers)?;
    let analyses = case_modes(&case, args.count)?;
    let warnings = case_warnings(&case);
    if args.json {
        let report = Report {
            scenario: &case.source,
            name: &case.name,
            analyses: &analyses,
            warnings,
        };
        serde_json::to_writer_pretty(&mut *out, &report)?;
        writeln!(out)?;
        return Ok(());
    }
    write_warnings(out, warnings)?;
    writeln!(out, "{} ({})", case.title, case.source.display())?;
    writeln!(
        out,
        "modes at the steady state on the intact network, disturbance off, laws evaluated continuously"
    )?;
    for a in &analyses {
        let unstable = a.unstable().count();
        writeln!(out)?;
        writeln!(
            out,
            "{}: {} states ({} frozen left out), |f(x0)| = {:.1e}; {}",
            a.controller.name(),
            a.states,
            a.frozen_states,
            a.residual,
            match unstable {
                0 => "every mode stable".to_string(),
                1 => "1 unstable mode".to_string(),
                n => format!("{n} unstable modes"),
            }
        )?;
        writeln!(
            out,
            "  {:>12} {:>11} {:>8} {:>9}  participation (largest three)",
            "Re λ (1/s)", "Im λ (rad/s)", "f (Hz)", "damping"
        )?;
        for m in a.modes.iter().take(args.count) {
            let who: Vec<String> = (m.participation.iter())
                .map(|p| format!("{} {} {:.2}", p.machine, p.state, p.factor))
                .collect();
            let damping = m.damping_ratio.map_or("-".into(), |z| format!("{z:.4}"));
            writeln!(
                out,
                "  {:>12.4} {:>11.4} {:>8.3} {damping:>9}  {}",
                m.real,
                m.imag,
                m.frequency_hz,
                who.join(", ")
            )?;
        }
    }
    Ok(())
}
