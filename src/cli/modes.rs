//! `pgdsl modes <scenario.toml> [--controller K]... [--count N] [--period H | --sampling-bound]
//! [--json]`: the small-signal modes of each controller's closed loop at the scenario's steady
//! state, the least stable first, with the states that take part in each (`docs/analysis.md`,
//! "`pgdsl modes`: modes of the closed loop"); with `--period`, of the loop whose laws are
//! sampled every H s, and with `--sampling-bound`, the longest period that keeps it stable.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use serde::Serialize;
use systems::analysis::sampling::{LONGEST, SHORTEST};
use systems::analysis::{
    HeldInput, ModalAnalysis, Mode, SampledModes, SamplingBound, case_modes, case_sampled_modes,
    case_sampling_bounds,
};
use systems::cases::Case;
use systems::plant::{Evaluation, SampleKind};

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
    /// Sample every law every H seconds (a zero-order hold), whatever the scenario says, and
    /// give the modes of that sampled loop.
    #[arg(long, value_name = "H", conflicts_with = "sampling_bound")]
    period: Option<f64>,
    /// Give, for each controller, the longest sampling period at which its sampled loop is
    /// stable (periods 1e-4 s · 2^k and 1 s tried, then the first unstable bracket refined to
    /// 1 %).
    #[arg(long)]
    sampling_bound: bool,
    /// Print one JSON object instead of the tables.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Report<'a, T> {
    scenario: &'a PathBuf,
    name: &'a str,
    analyses: &'a [T],
    warnings: &'a [String],
}

pub fn run(args: &ModesArgs, out: &mut impl Write) -> Result<(), CliError> {
    let case = selected(Case::load(&args.scenario)?, &args.controllers)?;
    let warnings = case_warnings(&case);
    if let Some(h) = args.period {
        let analyses = case_sampled_modes(&case, h, args.count)?;
        return report(args, out, &case, warnings, &analyses, sampled_table);
    }
    if args.sampling_bound {
        let bounds = case_sampling_bounds(&case)?;
        return report(args, out, &case, warnings, &bounds, bound_table);
    }
    let analyses = case_modes(&case, args.count)?;
    report(args, out, &case, warnings, &analyses, continuous_table)
}

/// The JSON object of `analyses`, or the warnings, the scenario's title and `table`.
fn report<T: Serialize, W: Write>(
    args: &ModesArgs,
    out: &mut W,
    case: &Case,
    warnings: &[String],
    analyses: &[T],
    table: fn(&ModesArgs, &mut W, &Case, &[T]) -> std::io::Result<()>,
) -> Result<(), CliError> {
    if args.json {
        let report = Report {
            scenario: &case.source,
            name: &case.name,
            analyses,
            warnings,
        };
        serde_json::to_writer_pretty(&mut *out, &report)?;
        writeln!(out)?;
        return Ok(());
    }
    write_warnings(out, warnings)?;
    writeln!(out, "{} ({})", case.title, case.source.display())?;
    table(args, out, case, analyses)?;
    Ok(())
}

/// What the scenario itself does with its laws, when it samples them.
fn scenario_sampling(case: &Case) -> String {
    match case.controller.evaluation {
        Evaluation::Sampled { period } => format!(" (the scenario samples its laws every {period} s)"),
        Evaluation::Continuous => String::new(),
    }
}

fn continuous_table(
    args: &ModesArgs,
    out: &mut impl Write,
    case: &Case,
    analyses: &[ModalAnalysis],
) -> std::io::Result<()> {
    writeln!(
        out,
        "modes at the steady state on the intact network, disturbance off, laws evaluated continuously{}",
        scenario_sampling(case)
    )?;
    for a in analyses {
        writeln!(out)?;
        writeln!(
            out,
            "{}: {} states ({} frozen left out), |f(x0)| = {:.1e}; {}",
            a.controller.name(),
            a.states,
            a.frozen_states,
            a.residual,
            unstable_count(a.unstable().count())
        )?;
        mode_table(out, &a.modes, args.count)?;
    }
    Ok(())
}

fn sampled_table(
    args: &ModesArgs,
    out: &mut impl Write,
    _case: &Case,
    analyses: &[SampledModes],
) -> std::io::Result<()> {
    let h = args.period.unwrap_or_default();
    writeln!(
        out,
        "modes at the steady state on the intact network, disturbance off, laws sampled every {h} s ({:.1} Hz, zero-order hold): λ = ln z / h of the one-period map's multipliers z",
        1.0 / h
    )?;
    for a in analyses {
        writeln!(out)?;
        writeln!(
            out,
            "{}: {} states ({} frozen left out), {}; spectral radius {:.6}; {}",
            a.controller.name(),
            a.states,
            a.frozen_states,
            held_inputs(&a.inputs),
            a.spectral_radius,
            unstable_count(a.unstable().count())
        )?;
        mode_table(out, &a.modes, args.count)?;
    }
    Ok(())
}

fn bound_table(
    _args: &ModesArgs,
    out: &mut impl Write,
    case: &Case,
    bounds: &[SamplingBound],
) -> std::io::Result<()> {
    writeln!(
        out,
        "the longest sampling period (zero-order hold) that keeps the closed loop stable at its steady state, searched from {SHORTEST} s to {LONGEST} s{}",
        scenario_sampling(case)
    )?;
    writeln!(out)?;
    for b in bounds {
        let verdict = match (b.stable_up_to, b.unstable_from) {
            (_, _) if b.inputs.is_empty() => {
                "nothing sampled: no bound (the continuous modes apply)".to_string()
            }
            (Some(s), None) => format!("stable at every period tried, up to {s} s"),
            (None, Some(_)) => format!("unstable already at {SHORTEST} s"),
            (Some(s), Some(u)) => format!(
                "stable up to {s:.4e} s (sampled at {:.1} Hz or faster), unstable from {u:.4e} s",
                1.0 / s
            ),
            (None, None) => "no period searched".to_string(),
        };
        writeln!(
            out,
            "{}: {}; {verdict}",
            b.controller.name(),
            held_inputs(&b.inputs)
        )?;
        if let Some(m) = &b.failing_mode {
            writeln!(out, "  the mode that fails there:")?;
            mode_table(out, std::slice::from_ref(m), 1)?;
        }
    }
    Ok(())
}

/// "n held commands (k fields, j valves)".
fn held_inputs(inputs: &[HeldInput]) -> String {
    let fields = inputs.iter().filter(|i| i.kind == SampleKind::Field).count();
    format!(
        "{} held commands ({fields} fields, {} valves)",
        inputs.len(),
        inputs.len() - fields
    )
}

fn unstable_count(n: usize) -> String {
    match n {
        0 => "every mode stable".to_string(),
        1 => "1 unstable mode".to_string(),
        n => format!("{n} unstable modes"),
    }
}

/// The first `count` of `modes`, with their participation.
fn mode_table(out: &mut impl Write, modes: &[Mode], count: usize) -> std::io::Result<()> {
    writeln!(
        out,
        "  {:>12} {:>11} {:>8} {:>9}  participation (largest three)",
        "Re λ (1/s)", "Im λ (rad/s)", "f (Hz)", "damping"
    )?;
    for m in modes.iter().take(count) {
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
    Ok(())
}
