//! `pgdsl screen <scenario.toml> [--lines A,B] [--tol S] [--upper S] [--scan N]
//! [--threads N] [--shard K/N] [--out DIR] [--json]`: the CCT of a fault at each end of every
//! circuit, cleared by tripping it, for each controller of the scenario
//! (`systems::analysis::screen`), in parallel with a progress bar on standard error. Writes
//! the ranked table (standard output), `screen.csv`, `screen.png` and, with `--json`,
//! `screen.json` into `DIR` (default `out/screen/<name>`); with `--shard K/N` only the K-th of
//! N slices, as `shard-K-of-N.json`, for `pgdsl merge` (`super::merge`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use pgdsl_suite::output::Staged;
use pgdsl_suite::plot::{Bar, BarChart, BarRow, write_bar_chart};
use pgdsl_suite::scenario::ScenarioError;
use systems::analysis::screen::{Outcome, Row, ShardSpec, Status};
use systems::analysis::{Screen, ScreenOptions, Screening};
use systems::cases::Case;

use super::progress::{Plan, Progress};
use super::{CliError, output_dir, write_file, write_warnings};

#[derive(Debug, Args)]
pub struct ScreenArgs {
    /// The scenario file, e.g. data/scenarios/ieee39.toml.
    scenario: PathBuf,
    /// Only these circuits: names or patterns with `*`, comma-separated (`16-17,2-*`).
    #[arg(long)]
    lines: Option<String>,
    /// Width of the final bisection bracket (s).
    #[arg(long, default_value_t = 1e-3)]
    tol: f64,
    /// Longest fault duration tried (s).
    #[arg(long, default_value_t = 1.0)]
    upper: f64,
    /// Scan intervals over [0, upper] before the bisection.
    #[arg(long, default_value_t = 10)]
    scan: usize,
    /// Worker threads (default: one per core). The results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Run only the K-th of N round-robin slices of the contingency list (K from 1) and write
    /// `shard-K-of-N.json`; `pgdsl merge` joins the shards.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Output directory (default: out/screen/<scenario name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write screen.json (every row, full precision).
    #[arg(long)]
    json: bool,
}

/// What `pgdsl screen` and `pgdsl merge` count in the progress lines.
const UNIT: (&str, &str, &str) = ("contingency", "contingencies", "contingency(ies)");

pub fn run(args: &ScreenArgs, out: &mut impl Write) -> Result<(), CliError> {
    let threads = super::sweep::threads(args.threads)?;
    let shard = args
        .shard
        .as_deref()
        .map(ShardSpec::parse)
        .transpose()
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let options = ScreenOptions {
        tolerance: args.tol,
        upper: args.upper,
        scan: args.scan,
    };
    if let Some((option, problem)) = options.cct().problem() {
        return Err(CliError::Usage(format!("--{option}: {problem}")));
    }
    let screen = Screen::new(Case::load(&args.scenario)?, options, args.lines.as_deref())?;
    let dir = out_dir(args.out.as_deref(), &screen.identity().name);
    output_dir(&dir)?;
    let total = screen.contingencies.len();
    let count = shard.map_or(total, |s| s.indices(total).len());
    let name = match shard {
        Some(s) => format!("{} (shard {}/{})", screen.identity().name, s.k, s.n),
        None => screen.identity().name.clone(),
    };
    let progress = Progress::start(&Plan {
        task: "screen",
        name: &name,
        unit: UNIT,
        cells: count,
        runs_per_cell: screen.runs_per_contingency(),
        threads,
    });
    let started = Instant::now();
    let finished = |p: &Progress| {
        p.finish();
        started.elapsed().as_secs_f64()
    };
    let Some(spec) = shard else {
        let screening = screen.run(Some(threads), &|| progress.cell_done());
        let wall_time_s = finished(&progress);
        let screening = screening?;
        let written = write_outputs(&screening, &dir, args.json)?;
        report(out, &screening, &written)?;
        writeln!(out, "in {wall_time_s:.2} s on {threads} thread(s)")?;
        return Ok(());
    };
    let shard = screen.shard(spec, Some(threads), &|| progress.cell_done());
    let wall_time_s = finished(&progress);
    let shard = shard?;
    let mut staged = Staged::new(&dir).map_err(ScenarioError::from)?;
    let file = format!("shard-{}-of-{}.json", spec.k, spec.n);
    write_file(&staged.path(&file), |w| {
        serde_json::to_writer_pretty(&mut *w, &shard)?;
        writeln!(w)
    })?;
    staged.commit().map_err(ScenarioError::from)?;
    writeln!(
        out,
        "shard {}/{} of {}: {count} of {total} contingencies in {wall_time_s:.2} s on {threads} thread(s); wrote {}",
        spec.k,
        spec.n,
        screen.identity().name,
        dir.join(&file).display()
    )?;
    Ok(())
}

/// `--out`, or `out/screen/<name>`.
pub(super) fn out_dir(out: Option<&Path>, name: &str) -> PathBuf {
    out.map_or_else(|| Path::new("out").join("screen").join(name), Path::to_path_buf)
}

/// The files of a screening, all or nothing: `screen.csv`, `screen.png` and (`json`)
/// `screen.json`, in `dir`; their final paths.
pub(super) fn write_outputs(screening: &Screening, dir: &Path, json: bool) -> Result<Vec<PathBuf>, CliError> {
    let mut staged = Staged::new(dir).map_err(ScenarioError::from)?;
    write_file(&staged.path("screen.csv"), |w| screening.write_csv(w))?;
    write_bar_chart(&chart(screening), &staged.path("screen.png"))?;
    let mut names = vec!["screen.csv", "screen.png"];
    if json {
        write_file(&staged.path("screen.json"), |w| {
            serde_json::to_writer_pretty(&mut *w, screening)?;
            writeln!(w)
        })?;
        names.push("screen.json");
    }
    staged.commit().map_err(ScenarioError::from)?;
    Ok(names.into_iter().map(|n| dir.join(n)).collect())
}

/// The header, the ranked table, the count of each outcome and the files written.
pub(super) fn report(out: &mut impl Write, s: &Screening, written: &[PathBuf]) -> Result<(), CliError> {
    let id = &s.identity;
    write_warnings(out, &id.warnings)?;
    if id.post_clearing_s < systems::analysis::MIN_POST_CLEARING {
        write_warnings(
            out,
            &[format!(
                "each run is observed only {} s after its clearing: a loss of synchronism in a later swing is not seen (a CCT needs {} s or more; lengthen the scenario's horizon)",
                id.post_clearing_s,
                systems::analysis::MIN_POST_CLEARING
            )],
        )?;
    }
    writeln!(out, "{} ({})", id.title, id.scenario.display())?;
    writeln!(
        out,
        "contingency screening: a bolted fault at each end of every circuit{} at t_on = {} s, cleared by opening the circuit (no reclosing), observed {} s after the clearing; CCT by bisection to {} s over [0, {}] s after a {}-point scan",
        id.lines
            .as_deref()
            .map_or_else(String::new, |l| format!(" of `{l}`")),
        id.t_on_s,
        id.post_clearing_s,
        id.options.tolerance,
        id.options.upper,
        id.options.scan + 1
    )?;
    s.write_table(&mut *out)?;
    let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    writeln!(out, "{}; wrote {}", s.summary(), names.join(", "))?;
    for line in s.comparison() {
        writeln!(out, "{line}")?;
    }
    Ok(())
}

/// The bar chart: the ranked rows, a bar per controller.
fn chart(s: &Screening) -> BarChart {
    let id = &s.identity;
    let rows = s
        .ranked()
        .into_iter()
        .map(|row| BarRow {
            label: format!("{} at {}", row.contingency.line, row.contingency.bus),
            bars: (0..id.controllers.len())
                .map(|k| {
                    let c = row.controller(k)?;
                    match c.status {
                        Status::Found | Status::AtLeastUpper => Some(Bar {
                            value: c.cct?,
                            at_least: c.status == Status::AtLeastUpper,
                        }),
                        Status::UnstableWithoutFault | Status::Failed => None,
                    }
                })
                .collect(),
            note: chart_note(row),
        })
        .collect();
    BarChart {
        title: format!(
            "{}: critical clearing time per contingency (fault at one end, cleared by tripping the circuit)",
            id.name
        ),
        x_label: "critical clearing time (s)".into(),
        series: id.controllers.clone(),
        rows,
    }
}

/// The short note of a row in the chart: why a bar is missing.
fn chart_note(row: &Row) -> String {
    match &row.outcome {
        Outcome::Islanding(i) => {
            const SHOWN: usize = 4;
            let mut buses = i.cut_off[..i.cut_off.len().min(SHOWN)].join(", ");
            if i.cut_off.len() > SHOWN {
                buses += &format!(", … ({} buses)", i.cut_off.len());
            }
            format!("islanding: cuts off {buses}")
        }
        Outcome::InfiniteBus => "not studied: infinite bus".into(),
        Outcome::Studied { controllers } => controllers
            .iter()
            .filter_map(|c| match c.status {
                Status::UnstableWithoutFault => Some(format!("{}: unstable without fault", c.controller)),
                Status::Failed => Some(format!("{}: failed", c.controller)),
                _ => None,
            })
            .collect::<Vec<_>>()
            .join("; "),
    }
}
