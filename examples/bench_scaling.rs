//! Time per simulated second against the number of machines: one open-loop fault run of each
//! scenario, no trace recorded, the median of `RUNS` runs (default 5), and the exponent `p`
//! of a least-squares fit `time ∝ n^p`; then the closed loops of the shipped designs
//! (docs/performance.md):
//!
//! ```text
//! cargo run --release --example bench_scaling [-- RUNS]
//! ```
//!
//! Two exponents: of the time per simulated second (what a user waits for; the step count
//! depends on each network's dynamics) and of the time per right-hand-side evaluation (the
//! cost of the plant model itself, `n²` machine pairs plus `n` machines).

use std::error::Error;
use std::path::PathBuf;

use systems::analysis::{design, prepare, simulate_case};
use systems::cases::{Case, ControllerKind};

/// The scenarios, by number of machines: case 2 (2), Kundur (4), IEEE 39 (10), WECC (29),
/// NPCC (48), ACTIVSg2000 (432, typical machine data).
const SCENARIOS: [&str; 6] = [
    "cases/case2.toml",
    "scenarios/kundur_full.toml",
    "scenarios/ieee39.toml",
    "scenarios/wecc.toml",
    "scenarios/npcc.toml",
    "scenarios/large/activsg2000.toml",
];

/// The closed loops: the shipped network designs (`pgdsl design --network`), the derived
/// excitation law sampled at 1 kHz on every designed machine.
const CLOSED: [&str; 3] = [
    "cases/case2.toml",
    "scenarios/ieee39_excitation.toml",
    "scenarios/npcc_excitation.toml",
];

/// One scenario's figures.
struct Row {
    name: String,
    machines: usize,
    t_simulated: f64,
    evaluations: u64,
    wall_s: f64,
}

impl Row {
    fn ms_per_simulated_s(&self) -> f64 {
        1e3 * self.wall_s / self.t_simulated
    }

    fn us_per_evaluation(&self) -> f64 {
        1e6 * self.wall_s / self.evaluations as f64
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let runs: usize = match std::env::args().nth(1) {
        Some(arg) => arg.parse()?,
        None => 5,
    };
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data");
    let mut rows = Vec::new();
    for scenario in SCENARIOS {
        rows.push(measure(
            &data.join(scenario),
            runs.max(1),
            ControllerKind::OpenLoop,
        )?);
    }
    let mut closed = Vec::new();
    for scenario in CLOSED {
        closed.push(measure(
            &data.join(scenario),
            runs.max(1),
            ControllerKind::Derived,
        )?);
    }
    println!("open loop:");
    table(&rows);
    let n: Vec<f64> = rows.iter().map(|r| r.machines as f64).collect();
    let per_second: Vec<f64> = rows.iter().map(Row::ms_per_simulated_s).collect();
    let per_evaluation: Vec<f64> = rows.iter().map(Row::us_per_evaluation).collect();
    println!(
        "exponent p of time ∝ n^p: {:.2} per simulated second, {:.2} per evaluation (median of {runs} runs)",
        exponent(&n, &per_second),
        exponent(&n, &per_evaluation)
    );
    println!("\nclosed loop (derived law on every designed machine):");
    table(&closed);
    Ok(())
}

fn table(rows: &[Row]) {
    println!(
        "| scenario | machines | simulated s | evaluations | wall ms | ms per simulated s | µs per evaluation |"
    );
    println!("|---|---|---|---|---|---|---|");
    for r in rows {
        println!(
            "| {} | {} | {:.3} | {} | {:.2} | {:.3} | {:.2} |",
            r.name,
            r.machines,
            r.t_simulated,
            r.evaluations,
            1e3 * r.wall_s,
            r.ms_per_simulated_s(),
            r.us_per_evaluation()
        );
    }
}

/// The median of `runs` runs of `kind` on the scenario's first reading, without a trace.
fn measure(path: &std::path::Path, runs: usize, kind: ControllerKind) -> Result<Row, Box<dyn Error>> {
    let case = Case::load(path)?;
    let prepared = prepare(&case, case.readings[0])?;
    let laws = design(&case, &[kind])?;
    let mut samples = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs {
        let run = simulate_case(&case, &prepared, kind, laws.as_ref(), false)?;
        samples.push(run.wall_time_s);
        last = Some(run);
    }
    let run = last.expect("at least one run");
    samples.sort_by(f64::total_cmp);
    Ok(Row {
        name: case.name.clone(),
        machines: case.machines.len(),
        t_simulated: run.result.t_final - prepared.study.scenario.t_start,
        evaluations: run.result.stats.evaluations,
        wall_s: samples[samples.len() / 2],
    })
}

/// The slope of the least-squares line through `(ln n, ln y)`.
fn exponent(n: &[f64], y: &[f64]) -> f64 {
    let (x, y): (Vec<f64>, Vec<f64>) = n.iter().zip(y).map(|(n, y)| (n.ln(), y.ln())).unzip();
    let k = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / k, y.iter().sum::<f64>() / k);
    let sxy: f64 = x.iter().zip(&y).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = x.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}
