//! `pgdsl simulate <scenario.toml> [--out DIR] [--figures] [--json] [--certificate] [--controller NAME]...`:
//! every controller of the scenario on every reading of its faulted line; a CSV per run
//! (`<name>_<reading>_<controller>.csv`) and, with `--figures`, a figure per reading
//! (`<name>_<reading>.png`, `.svg`) in the layout of the paper's Figs 2–6, the open loop
//! dashed. Figures are drawn only on request: they cost more than the runs themselves.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use pgdsl_suite::run_report::{RunReport, delta0_deg as op_delta0_deg, verdict};
use pgdsl_suite::scenario::{Outputs, RunOutput, run_scenario};
use serde::Serialize;
use systems::cases::{Case, ControlLoop};
use systems::plant::RunMetrics;

use super::{CliError, case_warnings, output_dir, per_machine, selected, write_warnings};

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The scenario file (a case file, e.g. data/cases/case3.toml).
    scenario: PathBuf,
    /// Output directory of the CSV traces and figures.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Also draw a figure per reading (PNG and SVG, the layout of Figs 2–6).
    #[arg(long)]
    figures: bool,
    /// Print one JSON object instead of the tables.
    #[arg(long)]
    json: bool,
    /// Check the design's dissipation certificate along every run of the derived law.
    #[arg(long)]
    certificate: bool,
    /// Run this controller (derived, printed94, droop, derived_ideal, open_loop) instead of the scenario's
    /// `[controller] run`; repeatable.
    #[arg(long = "controller")]
    controllers: Vec<String>,
}

#[derive(Serialize)]
struct Report<'a> {
    scenario: &'a PathBuf,
    name: &'a str,
    title: &'a str,
    control_loop: ControlLoop,
    horizon_s: f64,
    runs: Vec<RunReport<'a>>,
    figures: &'a [PathBuf],
    warnings: &'a [String],
}

pub fn run(args: &SimulateArgs, out: &mut impl Write) -> Result<(), CliError> {
    let case = selected(Case::load(&args.scenario)?, &args.controllers)?;
    output_dir(&args.out)?;
    let outputs = Outputs {
        figures: args.figures,
        certificate: args.certificate,
    };
    let done = run_scenario(&case, &args.out, outputs)?;
    let mut warnings = case_warnings(&case).to_vec();
    warnings.extend(done.runs.iter().filter_map(|r| r.accuracy_warning.clone()));
    if args.json {
        let report = Report {
            scenario: &case.source,
            name: &case.name,
            title: &case.title,
            control_loop: case.control_loop,
            horizon_s: case.horizon,
            runs: done
                .runs
                .iter()
                .map(|d| RunReport::new(&case, &d.run, &d.op, d.certificate.as_ref(), Some(&d.csv)))
                .collect(),
            figures: &done.figures,
            warnings: &warnings,
        };
        serde_json::to_writer_pretty(&mut *out, &report)?;
        writeln!(out)?;
        return Ok(());
    }
    write_warnings(out, &warnings)?;
    table(out, &case, &done.runs)?;
    if args.certificate {
        certificate_table(out, &done.runs)?;
    }
    write!(
        out,
        "wrote {} CSV file(s) in {}",
        done.runs.len(),
        args.out.display()
    )?;
    if !done.figures.is_empty() {
        let names: Vec<String> = done.figures.iter().map(|p| p.display().to_string()).collect();
        write!(out, " and the figure(s) {}", names.join(", "))?;
    }
    writeln!(out)?;
    Ok(())
}

fn table(out: &mut impl Write, case: &Case, done: &[RunOutput]) -> Result<(), CliError> {
    writeln!(out, "{} ({})", case.title, case.source.display())?;
    if case.machines.len() > 2 {
        return many_machine_table(out, case, done);
    }
    writeln!(
        out,
        "{:<8} {:<10} {:<16} {:>14} {:>13} {:>13} {:>9} {:>11} {:>8}",
        "reading",
        "controller",
        "verdict",
        "delta0 deg",
        "max|dd| deg",
        "max|w| rad/s",
        "settle s",
        "lim s",
        "wall ms"
    )?;
    for d in done {
        let m = &d.run.metrics;
        let lim = m
            .machines
            .iter()
            .map(|x| case.control_loop.time_on_input_limit(x));
        writeln!(
            out,
            "{:<8} {:<10} {:<16} {:>14} {:>13} {:>13} {:>9} {:>11} {:>8.1}",
            d.run.reading.name(),
            d.run.controller.name(),
            verdict(case, &d.run),
            per_machine(delta0_deg(d), 2),
            per_machine(m.machines.iter().map(|x| x.max_abs_delta_dev_deg), 1),
            per_machine(m.machines.iter().map(|x| x.max_abs_omega), 2),
            settling(m),
            per_machine(lim, 2),
            d.run.wall_time_s * 1e3
        )?;
    }
    writeln!(
        out,
        "dd = delta - delta0; a/b = machine 1/machine 2; held = no |dd| > {} deg within the horizon; lim s: time on the input limit",
        case.options.sync_loss_threshold_deg
    )?;
    Ok(())
}

/// The run's settling time (s), `-` unless it settled.
fn settling(m: &RunMetrics) -> String {
    m.settling_time
        .filter(|_| m.settled)
        .map_or("-".into(), |s| format!("{s:.2}"))
}

/// One line per run for a network of many machines: the machine of the largest angle
/// excursion and the extremes over all machines, instead of a value per machine (the JSON
/// report and the CSV keep every machine).
fn many_machine_table(out: &mut impl Write, case: &Case, done: &[RunOutput]) -> Result<(), CliError> {
    writeln!(
        out,
        "{:<8} {:<10} {:<18} {:>10} {:>11} {:>13} {:>9} {:>9} {:>8}",
        "reading",
        "controller",
        "verdict",
        "worst",
        "max|dd| deg",
        "max|w| rad/s",
        "settle s",
        "max lim s",
        "wall ms"
    )?;
    for d in done {
        let m = &d.run.metrics;
        let worst = m
            .machines
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.max_abs_delta_dev_deg.total_cmp(&b.1.max_abs_delta_dev_deg));
        let max_omega = m.machines.iter().map(|x| x.max_abs_omega).fold(0.0, f64::max);
        let lim = m
            .machines
            .iter()
            .map(|x| case.control_loop.time_on_input_limit(x))
            .fold(0.0, f64::max);
        writeln!(
            out,
            "{:<8} {:<10} {:<18} {:>10} {:>11.1} {:>13.2} {:>9} {:>9.2} {:>8.1}",
            d.run.reading.name(),
            d.run.controller.name(),
            verdict(case, &d.run),
            worst.map_or("-", |(k, _)| case.machines[k].name.as_str()),
            worst.map_or(0.0, |(_, x)| x.max_abs_delta_dev_deg),
            max_omega,
            settling(m),
            lim,
            d.run.wall_time_s * 1e3
        )?;
    }
    let frame = if done.iter().any(|d| d.run.result.trace.coi.is_some()) {
        "relative to the centre of inertia"
    } else {
        "relative to the infinite bus"
    };
    writeln!(
        out,
        "{} machines; dd = delta - delta0, angles {frame}; worst = the machine of largest max|dd|; held = no |dd| > {} deg within the horizon; every machine is in the JSON report and the CSV",
        case.machines.len(),
        case.options.sync_loss_threshold_deg
    )?;
    Ok(())
}

/// `0.152 s in 3: [0.100, 0.251], …` (at most three intervals).
fn intervals(total: f64, list: &[systems::certificate::Interval]) -> String {
    if list.is_empty() {
        return "never".into();
    }
    let shown: Vec<String> = list
        .iter()
        .take(3)
        .map(|i| format!("[{:.3}, {:.3}]", i.start, i.end))
        .collect();
    let more = if list.len() > 3 { ", …" } else { "" };
    format!("{total:.3} s in {}: {}{more}", list.len(), shown.join(", "))
}

fn certificate_table(out: &mut impl Write, done: &[RunOutput]) -> Result<(), CliError> {
    writeln!(out)?;
    writeln!(
        out,
        "certificate of the derived law along each run: slack = (bound - dW/dt)/scale of (50)/(83), >= 0 where it holds;"
    )?;
    writeln!(
        out,
        "'assumed' = the declared interconnection bound holds and the applied input is the law at the state (no limit, no sample-and-hold)"
    )?;
    for d in done {
        let Some(c) = &d.certificate else { continue };
        writeln!(
            out,
            "{} {}: holds where assumed: {}",
            d.run.reading.name(),
            d.run.controller.name(),
            if c.holds_where_assumed { "yes" } else { "NO" }
        )?;
        for m in &c.machines {
            writeln!(
                out,
                "  {:<6} {} samples; worst slack where assumed {} ({} violation(s)); overall {:.3e} ({} violation(s)); {} within round-off",
                m.name,
                m.samples,
                m.worst_slack
                    .map_or("- (never assumed)".into(), |s| format!("{s:.3e}")),
                m.violations,
                m.worst_slack_all,
                m.violations_all,
                m.within_round_off
            )?;
            let by = &m.bound_exceeded_by;
            let why = if by.interconnection + by.saturation + by.round_off == 0 {
                String::new()
            } else {
                format!(
                    "; why (instants): interconnection {}, saturation {}, round-off {}",
                    by.interconnection, by.saturation, by.round_off
                )
            };
            writeln!(
                out,
                "         bound exceeded: {}{why}",
                intervals(m.bound_exceeded_s, &m.bound_exceeded)
            )?;
            writeln!(
                out,
                "         limits bind:    {}",
                intervals(m.limits_binding_s, &m.limits_binding)
            )?;
            writeln!(
                out,
                "         input ≠ law:    {}",
                intervals(m.input_deviates_s, &m.input_deviates)
            )?;
            let a = &m.after_clearing;
            writeln!(
                out,
                "         after {:.3} s (the last switching): assumptions hold {:.1} % of the time; bound exceeded {:.3} s, input ≠ law {:.3} s",
                a.from_s,
                100.0 * a.assumed_fraction,
                a.bound_exceeded_s,
                a.input_deviates_s
            )?;
        }
        let l2 = &c.l2;
        writeln!(
            out,
            "  L2: (int|y|^2 {:.3e} - W(0) term {:.3e}) / int|d|^2 {:.3e} = ratio {:.3e} beside mu = {:.3e} (L2 level; paper's (60): {:.4} = {:.3}/(2 pi))",
            l2.output_energy,
            l2.initial_term,
            l2.disturbance_energy,
            l2.ratio,
            l2.mu,
            c.mu_paper,
            c.mu_paper * 2.0 * std::f64::consts::PI
        )?;
    }
    Ok(())
}

fn delta0_deg(d: &RunOutput) -> impl Iterator<Item = f64> + '_ {
    op_delta0_deg(&d.op)
}
