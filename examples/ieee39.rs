//! The IEEE 39-bus system with the paper's decentralized excitation controller on every
//! machine — design, simulation and critical clearing times in one program:
//!
//! ```text
//! cargo run --release --example ieee39 [-- --out DIR]
//! ```
//!
//! 1. designs all nine controllable machines from the network files, bus 39 (the New York
//!    equivalent) the infinite bus, with the interconnection bounds (21) computed from the
//!    reduced network over N−1 and every bus fault (`systems::network_design`, the same as
//!    `pgdsl design --network … --infinite 39:1`), and prints each machine's bounds and gains;
//! 2. runs `data/scenarios/ieee39_excitation.toml` — a 3-cycle fault at bus 16 cleared by
//!    tripping line 16–17 — with that design against the open loop: verdicts, CSVs and the
//!    figure `DIR/ieee39_excitation_single.png`;
//! 3. prints the CCT of the fault for both, closed loop and open loop.

use std::error::Error;
use std::path::PathBuf;

use pgdsl_suite::scenario::{Outputs, run_scenario};
use systems::analysis::{CctOptions, CctStatus, case_cct, design, prepare};
use systems::cases::Case;
use systems::design_file::ControlLoop;
use systems::imported::{ImportOptions, Imported};
use systems::network_design::{NetworkDesignOptions, design_network};

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let mut out = PathBuf::from("out/ieee39");
    while let Some(a) = args.next() {
        match (a.as_str(), args.next()) {
            ("--out", Some(dir)) => out = PathBuf::from(dir),
            _ => return Err(format!("usage: ieee39 [--out DIR]; got `{a}`").into()),
        }
    }
    std::fs::create_dir_all(&out)?;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let data = |p: &str| root.join("data").join(p);

    // 1. The design, from the network files alone.
    let import = ImportOptions {
        frequency_hz: 60.0,
        infinite: vec![(39, "1".into())],
        ..ImportOptions::default()
    };
    let imported = Imported::load(
        &data("networks/matpower/case39.m"),
        &data("networks/psse/ieee39/ieee39.dyr"),
        &import,
    )?;
    let network = design_network(&imported, &NetworkDesignOptions::new(ControlLoop::Excitation))?;
    let designed = &network.designed;
    println!(
        "design: {} machines, bounds over {} reduced topologies, μ (L2) = {:.4e}",
        network.machines.len(),
        network.coupling.as_ref().map_or(0, |c| c.topologies),
        designed.solution().mu.l2
    );
    println!(
        "{:<6} {:>9} {:>9} {:>9} {:>11} {:>11} {:>11}",
        "gen", "|P_e|max", "|Q_e|max", "φ'", "g_δ", "g_ω", "g_P"
    );
    for (m, (s, c)) in network
        .machines
        .iter()
        .zip(designed.solution().subsystems.iter().zip(designed.controllers()))
    {
        // The law is linear: its gains are the control at the unit states.
        let gains: Vec<f64> = (0..3)
            .map(|k| {
                let mut x = [0.0; 3];
                x[k] = 1.0;
                c.control(&x)
            })
            .collect();
        println!(
            "{:<6} {:>9.4} {:>9.4} {:>9.3e} {:>11.4e} {:>11.4e} {:>11.4e}",
            m.name,
            m.bounds.p_max,
            m.bounds.q_max,
            s.weighting.derivative(1, 0.0),
            gains[0],
            gains[1],
            gains[2]
        );
    }
    let file = out.join("ieee39_excitation.toml");
    std::fs::write(&file, network.file.to_toml(&network.header("examples/ieee39")))?;

    // 2. The scenario with this design, closed loop against open loop.
    let case = Case::load(data("scenarios/ieee39_excitation.toml"))?.with_design(network.file.clone())?;
    let result = run_scenario(
        &case,
        &out,
        Outputs {
            figures: true,
            certificate: false,
        },
    )?;
    println!("\n{}", case.title);
    for r in &result.runs {
        let m = &r.run.metrics;
        let (worst, dev) = m
            .machines
            .iter()
            .enumerate()
            .map(|(k, mm)| (k, mm.max_abs_delta_dev_deg))
            .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
        println!(
            "  {:<10} {:<22} worst {:<6} max|Δδ| {:>7.2}°  wall {:>7.1} ms",
            r.run.controller.name(),
            m.verdict_naming(|k| case.machines[k].name.clone()),
            case.machines[worst].name,
            dev,
            r.run.wall_time_s * 1e3
        );
    }
    for f in &result.figures {
        println!("  figure: {}", f.display());
    }

    // 3. The critical clearing time of the fault, both controllers.
    let prepared = prepare(&case, case.readings[0])?;
    let laws = design(&case, &case.controller.run)?;
    println!("\ncritical clearing time of the fault (bisection to 1 ms):");
    for &kind in &case.controller.run {
        let cct = case_cct(&case, &prepared, kind, laws.as_ref(), &CctOptions::default())?;
        let shown = match cct.status {
            CctStatus::UnstableWithoutFault => "none: the trip alone loses synchronism".into(),
            CctStatus::AtLeastUpper => format!("≥ {:.3} s", cct.upper),
            CctStatus::Found => format!("{:.4} s", cct.cct.unwrap_or(0.0)),
        };
        println!("  {:<10} {shown}  ({} runs)", kind.name(), cct.runs());
    }
    Ok(())
}
