//! Import a network (and optionally a `.dyr`), solve its power flow, and print the sizes, the
//! convergence and the wall time of each step:
//!
//! ```text
//! cargo run --release -p grid --example solve -- data/networks/psse/kundur/kundur.raw \
//!     data/networks/psse/kundur/kundur_full.dyr
//! ```

use std::process::ExitCode;
use std::time::Instant;

use grid::powerflow::{Options, solve};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(network_path) = args.first() else {
        eprintln!("usage: solve <network.m|network.raw> [machines.dyr] [--flat] [--q-limits]");
        return ExitCode::FAILURE;
    };
    let options = Options {
        flat_start: args.iter().any(|a| a == "--flat"),
        q_limits: args.iter().any(|a| a == "--q-limits"),
        ..Options::default()
    };
    match run(
        network_path,
        args.get(1).filter(|a| !a.starts_with("--")),
        &options,
    ) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(network_path: &str, dyr: Option<&String>, options: &Options) -> grid::Result<()> {
    let t0 = Instant::now();
    let network = grid::read_network(network_path)?;
    let t_import = t0.elapsed();
    let machines = match dyr {
        Some(path) => {
            let d = grid::dyr::read_dyr(path)?;
            Some(grid::machines::reduce(&network, &d, &[])?)
        }
        None => None,
    };
    let t_dyr = t0.elapsed() - t_import;
    let t1 = Instant::now();
    let flow = solve(&network, options)?;
    let t_flow = t1.elapsed();
    println!(
        "{network_path}: {} buses, {} generators in service ({} elements skipped)",
        network.buses.len(),
        network.generators.len(),
        network.skipped.total()
    );
    if let Some(m) = &machines {
        println!("  machines: {}", m.machines.len());
        if let Some(w) = &m.warning {
            println!("  {w}");
        }
    }
    println!(
        "  power flow: {} iterations, largest mismatch {:.2e} p.u. (bus {})",
        flow.iterations, flow.max_mismatch, flow.max_mismatch_bus
    );
    println!(
        "  wall time: import {:.2} ms, .dyr {:.2} ms, power flow {:.2} ms",
        t_import.as_secs_f64() * 1e3,
        t_dyr.as_secs_f64() * 1e3,
        t_flow.as_secs_f64() * 1e3
    );
    Ok(())
}
