//! `pgdsl design <file.toml> [--json]` and
//! `pgdsl design --network <file> --dynamics <dyr> [--write FILE] [--json]`.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use pgdsl_suite::report::DesignReport;
use serde::Serialize;
use systems::design_file::{ControlLoop, DesignFile, loop_from_name, loop_info, loop_name, loop_names};
use systems::imported::{ImportOptions, Imported, Islands};
use systems::network_design::bounds::{BoundAssumptions, EqMax, Exchange, SubsystemBounds, Topologies};
use systems::network_design::constants::trade_off;
use systems::network_design::{
    ChosenSummary, DesignedMachine, Excluded, Method, NetworkDesign, NetworkDesignError,
    NetworkDesignOptions, design_network,
};

use super::{CliError, write_file, write_warnings};

#[derive(Debug, Args)]
pub struct DesignArgs {
    /// The design file (TOML), e.g. data/design/paper_excitation.toml; or `--network`.
    #[arg(required_unless_present = "network", conflicts_with = "network")]
    file: Option<PathBuf>,
    /// Design every machine of a network file (MATPOWER `.m` or PSS/E `.raw`) instead.
    #[arg(long, requires = "dynamics")]
    network: Option<PathBuf>,
    /// The machines' dynamic data (PSS/E `.dyr`) of `--network`.
    #[arg(long)]
    dynamics: Option<PathBuf>,
    /// `excitation`, `steam_valve` or `steam_valve_accel` (the valve loop in
    /// accelerating-power coordinates, docs/theory.md §9).
    #[arg(long = "loop", default_value = "excitation", value_parser = parse_loop)]
    control_loop: ControlLoop,
    /// Generators `BUS:ID` that are infinite buses (the reference), e.g. `39:1`.
    #[arg(long, value_delimiter = ',', value_parser = parse_generator)]
    infinite: Vec<(usize, String)>,
    /// Nominal frequency (Hz).
    #[arg(long, default_value_t = 60.0)]
    frequency: f64,
    /// A network of several islands: `refuse` it (naming them), or study the `main` one alone.
    #[arg(long, default_value = "refuse", value_parser = parse_islands)]
    islands: Islands,
    /// Machines to design, by name (`30_1,31_1`); default every machine that can carry the loop.
    #[arg(long, value_delimiter = ',')]
    machines: Vec<String>,
    /// (18): the largest E'_q, `1.2x` (times its operating value) or `1.3` (p.u., every machine).
    #[arg(long, default_value = "1.2x", value_parser = parse_e_q_max)]
    e_q_max: EqMax,
    /// (18): the topologies the couplings are taken over: `intact`, `n-1`, `n-1+faults`;
    /// default `n-1+faults` for `--method paper`, `n-1` for `--method practical`.
    #[arg(long, value_parser = parse_topologies)]
    topologies: Option<Topologies>,
    /// `paper` (the shared constants as given) or `practical` (every machine's ε, ρ, c chosen
    /// for the smallest largest gain at the L2 level `--mu`; docs/theory.md §7).
    #[arg(long, default_value = "paper", value_parser = parse_method)]
    method: String,
    /// `--method practical`: the L2 level μ (eq. (59)) to meet; default the level of the
    /// starting constants (the paper's: 1.583e-2).
    #[arg(long)]
    mu: Option<f64>,
    /// `--method practical`: also print the trade-off, the largest gain the search reaches at
    /// 1/4, 1/2, 1, 2, 4 and 16 times the level.
    #[arg(long)]
    trade_off: bool,
    /// `--loop steam_valve_accel` (required there): the time constant T_f (s) the valve stage
    /// gives every valve; it must be shorter than the law's own loop (docs/theory.md §9).
    #[arg(long)]
    valve_lag: Option<f64>,
    /// (19): the field rises at most to this multiple of E_q.
    #[arg(long, default_value_t = 5.0)]
    field_ceiling: f64,
    /// (19): relative uncertainty of T'd0, |T'd0|min = (1 − u) T'd0.
    #[arg(long, default_value_t = 0.1)]
    t_d0_uncertainty: f64,
    /// Take the shared design constants (Q, ε, ρ, τ, l, c) from this design file's first
    /// machine instead of the paper's.
    #[arg(long)]
    constants: Option<PathBuf>,
    /// Write the design as a design file that `pgdsl simulate` runs.
    #[arg(long)]
    write: Option<PathBuf>,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    json: bool,
}

fn parse_loop(s: &str) -> Result<ControlLoop, String> {
    loop_from_name(s).ok_or_else(|| format!("`{s}`: expected {}", loop_names()))
}

fn parse_generator(s: &str) -> Result<(usize, String), String> {
    let (bus, id) = s.split_once(':').unwrap_or((s, "1"));
    let bus = bus
        .trim()
        .parse()
        .map_err(|_| format!("`{s}`: expected BUS:ID, e.g. 39:1"))?;
    Ok((bus, id.trim().to_string()))
}

pub(crate) fn parse_islands(s: &str) -> Result<Islands, String> {
    Islands::parse(s).ok_or_else(|| format!("`{s}`: expected `refuse` or `main`"))
}

fn parse_e_q_max(s: &str) -> Result<EqMax, String> {
    let bad = || format!("`{s}`: expected a factor like `1.2x` or a value in p.u. like `1.3`");
    let value = |t: &str| t.trim().parse::<f64>().map_err(|_| bad());
    match s.strip_suffix('x') {
        Some(f) => Ok(EqMax::OperatingPointTimes(value(f)?)),
        None => Ok(EqMax::Absolute(value(s)?)),
    }
}

fn parse_method(s: &str) -> Result<String, String> {
    match s {
        "paper" | "practical" => Ok(s.to_string()),
        _ => Err(format!("`{s}`: expected `paper` or `practical`")),
    }
}

impl DesignArgs {
    fn method(&self) -> Result<Method, CliError> {
        match (self.method.as_str(), self.mu) {
            ("practical", mu_l2) => Ok(Method::Practical { mu_l2 }),
            (_, Some(_)) => Err(CliError::Usage(
                "--mu sets the L2 level of --method practical; the paper's method takes its constants as given".into(),
            )),
            _ => Ok(Method::Paper),
        }
    }

    fn topologies(&self) -> Result<Topologies, CliError> {
        Ok(self.topologies.unwrap_or(self.method()?.default_topologies()))
    }
}

fn parse_topologies(s: &str) -> Result<Topologies, String> {
    Topologies::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = Topologies::ALL.iter().map(|t| t.name()).collect();
        format!("`{s}`: expected one of {}", names.join(", "))
    })
}

pub fn run(args: &DesignArgs, out: &mut impl Write) -> Result<(), CliError> {
    let (Some(network), Some(dynamics)) = (&args.network, &args.dynamics) else {
        let file = args
            .file
            .as_ref()
            .ok_or_else(|| CliError::Usage("give a design file or --network and --dynamics".into()))?;
        if args.valve_lag.is_some() {
            return Err(CliError::Usage(
                "--valve-lag sets the valve stage of a --network design; a design file carries its own valve_lag".into(),
            ));
        }
        let file = DesignFile::load(file)?;
        let report = DesignReport::new(&file)?;
        if args.json {
            serde_json::to_writer_pretty(&mut *out, &report)?;
            writeln!(out)?;
        } else {
            write!(out, "{report}")?;
        }
        return Ok(());
    };
    let import = ImportOptions {
        frequency_hz: args.frequency,
        infinite: args.infinite.clone(),
        islands: args.islands,
        ..ImportOptions::default()
    };
    let imported = Imported::load(network, dynamics, &import).map_err(NetworkDesignError::from)?;
    let constants = match &args.constants {
        None => None,
        Some(path) => {
            let file = DesignFile::load(path)?;
            let first = file.machines.first().ok_or_else(|| {
                CliError::Usage(format!(
                    "{}: has no machine to take the constants from",
                    path.display()
                ))
            })?;
            // One c per chain level of the loop designed, not of the file's own loop.
            let r = loop_info(args.control_loop).r;
            if first.design.c.len() != r {
                return Err(CliError::Usage(format!(
                    "{}: its constants have {} c's, the {} loop has {r} chain level(s) (one c each)",
                    path.display(),
                    first.design.c.len(),
                    loop_name(args.control_loop)
                )));
            }
            Some(first.design.clone())
        }
    };
    let options = NetworkDesignOptions {
        control_loop: args.control_loop,
        assumptions: BoundAssumptions {
            exchange: Exchange::Network {
                e_q_max: args.e_q_max,
                topologies: args.topologies()?,
            },
            field_ceiling: args.field_ceiling,
            t_d0_uncertainty: args.t_d0_uncertainty,
            own_speed: args.method()?.own_speed(args.control_loop),
        },
        constants,
        machines: (!args.machines.is_empty()).then(|| args.machines.clone()),
        method: args.method()?,
        valve_lag: args.valve_lag,
    };
    let design = design_network(&imported, &options)?;
    let report = DesignReport::new(&design.file)?;
    if let Some(path) = &args.write {
        let command = command_line(args);
        let text = design.file.to_toml(&design.header(&command));
        write_file(path, |w| w.write_all(text.as_bytes()))?;
    }
    if args.json {
        let json = NetworkJson {
            network: network.clone(),
            dynamics: dynamics.clone(),
            assumptions: &design.assumptions,
            topologies_reduced: design.coupling.as_ref().map(|c| c.topologies),
            topologies_skipped: design.coupling.as_ref().map_or(&[][..], |c| &c.skipped),
            machines: &design.machines,
            excluded: &design.excluded,
            design: &report,
            written: args.write.clone(),
            warnings: &imported.warnings,
            method: design.method,
            chosen: design.chosen,
        };
        serde_json::to_writer_pretty(&mut *out, &json)?;
        writeln!(out)?;
    } else {
        write_warnings(out, &imported.warnings)?;
        write_table(out, &design, &report, args)?;
    }
    Ok(())
}

/// The command that reproduces the design, for the written file's header.
fn command_line(args: &DesignArgs) -> String {
    let mut c = format!(
        "pgdsl design --network {} --dynamics {}",
        args.network
            .as_ref()
            .map_or(String::new(), |p| p.display().to_string()),
        args.dynamics
            .as_ref()
            .map_or(String::new(), |p| p.display().to_string())
    );
    if args.control_loop != ControlLoop::Excitation {
        c.push_str(&format!(" --loop {}", loop_name(args.control_loop)));
    }
    if !args.infinite.is_empty() {
        let g: Vec<String> = args.infinite.iter().map(|(b, i)| format!("{b}:{i}")).collect();
        c.push_str(&format!(" --infinite {}", g.join(",")));
    }
    if args.frequency != 60.0 {
        c.push_str(&format!(" --frequency {}", args.frequency));
    }
    if args.islands == Islands::Main {
        c.push_str(" --islands main");
    }
    if !args.machines.is_empty() {
        c.push_str(&format!(" --machines {}", args.machines.join(",")));
    }
    match args.e_q_max {
        EqMax::OperatingPointTimes(1.2) => {}
        EqMax::OperatingPointTimes(f) => c.push_str(&format!(" --e-q-max {f}x")),
        EqMax::Absolute(v) => c.push_str(&format!(" --e-q-max {v}")),
    }
    if args.method != "paper" {
        c.push_str(&format!(" --method {}", args.method));
    }
    if let Some(mu) = args.mu {
        c.push_str(&format!(" --mu {mu}"));
    }
    if let Some(t) = args.topologies {
        c.push_str(&format!(" --topologies {}", t.name()));
    }
    if args.field_ceiling != 5.0 {
        c.push_str(&format!(" --field-ceiling {}", args.field_ceiling));
    }
    if args.t_d0_uncertainty != 0.1 {
        c.push_str(&format!(" --t-d0-uncertainty {}", args.t_d0_uncertainty));
    }
    if let Some(p) = &args.constants {
        c.push_str(&format!(" --constants {}", p.display()));
    }
    if let (ControlLoop::SteamValveAccel, Some(t)) = (args.control_loop, args.valve_lag) {
        c.push_str(&format!(" --valve-lag {t}"));
    }
    c.push_str(" --write FILE");
    c
}

#[derive(Serialize)]
struct NetworkJson<'a> {
    network: PathBuf,
    dynamics: PathBuf,
    assumptions: &'a BoundAssumptions,
    topologies_reduced: Option<usize>,
    topologies_skipped: &'a [String],
    machines: &'a [DesignedMachine],
    excluded: &'a [Excluded],
    design: &'a DesignReport,
    written: Option<PathBuf>,
    warnings: &'a [String],
    method: Method,
    chosen: Option<ChosenSummary>,
}

fn write_table(
    out: &mut impl Write,
    design: &NetworkDesign,
    report: &DesignReport,
    args: &DesignArgs,
) -> Result<(), CliError> {
    for line in design.header("pgdsl design --network") {
        writeln!(out, "{line}")?;
    }
    writeln!(out)?;
    let sum = |v: &[f64]| v.iter().sum::<f64>();
    let excitation = args.control_loop == ControlLoop::Excitation;
    let accelerating = args.control_loop == ControlLoop::SteamValveAccel;
    let bound_head = match (excitation, accelerating) {
        (true, _) => "Σγ_i1j   Σγ_i2j",
        (_, true) => "Σh_lin,ij",
        _ => "Σg_ij",
    };
    writeln!(
        out,
        "{:<10} {:>9} {:>9} {bound_head:>17} {:>12}  gains / du/dx at 0",
        "machine", "|P_e|max", "|Q_e|max", "φ'(0)"
    )?;
    for ((m, s), row) in design
        .machines
        .iter()
        .zip(&report.subsystems)
        .zip(&design.file.machines)
    {
        let SubsystemBounds {
            p_max,
            q_max,
            gamma1,
            gamma2,
            g_sin,
        } = &m.bounds;
        let bounds = match (excitation, accelerating) {
            (true, _) => format!("{:>8.3} {:>8.3}", sum(gamma1), sum(gamma2)),
            (_, true) => format!("{:>17.3}", row.bounds.get("h_lin").map_or(0.0, |h| sum(h))),
            _ => format!("{:>17.3}", sum(g_sin)),
        };
        // What drives the input: a linear law's gains, a nonlinear law's gradient at the
        // origin, or the valve command through the valve stage.
        let named = (s.valve_command.as_ref())
            .or(s.gains.as_ref())
            .or(s.jacobian.as_ref().map(|j| &j.components));
        let gains = named.map_or_else(String::new, |g| {
            g.0.iter()
                .map(|(_, v)| format!("{v:.4e}"))
                .collect::<Vec<_>>()
                .join(" ")
        });
        writeln!(
            out,
            "{:<10} {p_max:>9.4} {q_max:>9.4} {bounds:>17} {:>12.4e}  {gains}",
            m.name, s.phi_prime
        )?;
    }
    writeln!(
        out,
        "\nμ (L2, eq. (59)) = {:.6e}; μ (paper's (60)) = {:.6e}; Σρ = {}",
        report.mu.l2, report.mu.paper, report.sum_rho
    )?;
    if let Some(path) = &args.write {
        writeln!(out, "design file written: {}", path.display())?;
    }
    if let (true, Some(chosen)) = (args.trade_off, &design.chosen) {
        let levels: Vec<f64> = TRADE_OFF_LEVELS.iter().map(|f| f * chosen.mu_l2).collect();
        let curve = trade_off(&design.file, &levels)?;
        writeln!(
            out,
            "\ntrade-off (docs/theory.md §7): L2 level μ and the largest gain the search reaches"
        )?;
        for (f, p) in TRADE_OFF_LEVELS.iter().zip(&curve) {
            writeln!(
                out,
                "  μ = {:.4e} ({f} x): largest gain {:.4e}",
                p.mu_l2, p.largest_gain
            )?;
        }
    }
    Ok(())
}

/// The levels of `--trade-off`, as multiples of the design's.
const TRADE_OFF_LEVELS: [f64; 6] = [0.25, 0.5, 1.0, 2.0, 4.0, 16.0];
