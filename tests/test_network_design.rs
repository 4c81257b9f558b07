//! The decentralized design of a whole network: the bounds (18)–(25) from the network, the
//! design file `pgdsl design --network` writes, and that file on the plant (`docs/networks.md`).

use systems::analysis::{CctOptions, CctStatus, Prepared, Run, case_cct, prepare, simulate_case};
use systems::cases::{Case, ControllerKind, LineReading};
use systems::design_file::{ControlLoop, DesignedLoop, PAPER_EXCITATION, PAPER_STEAM_VALVE};
use systems::imported::{ImportOptions, Imported};
use systems::network_design::bounds::{
    BoundAssumptions, Coupling, Exchange, OwnSpeed, Topologies, bound_constants, exchange_bounds,
};
use systems::network_design::{NetworkDesignError, NetworkDesignOptions, design_network};

mod common;
use common::cli::pgdsl;

fn root() -> std::path::PathBuf {
    env!("CARGO_MANIFEST_DIR").into()
}

fn round4(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| (x * 1e4).round() / 1e4).collect()
}

/// A shipped network scenario's derived-law run and open-loop run (the derived law with its
/// trace when `trace`), with what they were run from.
fn closed_and_open(scenario: &str, trace: bool) -> (Case, Prepared, Option<DesignedLoop>, Run, Run) {
    let case = Case::load(root().join(scenario)).unwrap();
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let design = systems::analysis::design(&case, &case.controller.run).unwrap();
    let closed = simulate_case(&case, &prepared, ControllerKind::Derived, design.as_ref(), trace).unwrap();
    let open = simulate_case(&case, &prepared, ControllerKind::OpenLoop, None, false).unwrap();
    assert!(closed.metrics.stable, "{}", closed.metrics.verdict());
    (case, prepared, design, closed, open)
}

/// The paper's two-machine network: both machines are coupled in every topology of the study
/// (N−1 and every bus fault), and with the assumptions of (19) and the stated 1.4/1.5 the
/// constants are the printed (93) and (101), as the shipped design files hold them.
#[test]
fn the_paper_network_gives_the_printed_93_and_101() {
    let case = Case::load(root().join("data/cases/case2.toml")).unwrap();
    let study = case.study(LineReading::Single).unwrap();
    let coupling = Coupling::of(&study.plant, &[0, 1], Topologies::LineOutagesAndBusFaults).unwrap();
    // Intact, three lines out, faults at buses 1 and 2.
    assert_eq!(coupling.topologies, 6, "{:?}", coupling.skipped);
    assert!(coupling.coupled(0, 1) && coupling.coupled(1, 0));
    let assumptions = BoundAssumptions {
        exchange: Exchange::Stated {
            p_max: vec![1.4, 1.5],
            q_max: vec![1.4, 1.5],
        },
        field_ceiling: 5.0,
        t_d0_uncertainty: 0.1,
        own_speed: OwnSpeed::Bounded,
    };
    let pairs = exchange_bounds(&assumptions.exchange, OwnSpeed::Bounded, None, &[1.0, 1.0]).unwrap();
    let t_d0: Vec<f64> = study.plant.machines().iter().map(|m| m.t_d0).collect();
    let bounds = bound_constants(&assumptions, &pairs, &t_d0, |i, j| coupling.coupled(i, j)).unwrap();
    let excitation = PAPER_EXCITATION.load().unwrap();
    let valve = PAPER_STEAM_VALVE.load().unwrap();
    for (i, b) in bounds.iter().enumerate() {
        let printed = &excitation.machines[i].bounds;
        assert_eq!(round4(&b.gamma1), printed["gamma1"], "γ_{}1j of (93)", i + 1);
        assert_eq!(round4(&b.gamma2), printed["gamma2"], "γ_{}2j of (93)", i + 1);
        assert_eq!(
            round4(&b.g_sin),
            valve.machines[i].bounds["g_sin"],
            "g_{}j of (101)",
            i + 1
        );
    }
    assert_eq!(round4(&bounds[0].gamma1), [0.7817, 0.7817]);
    assert_eq!(round4(&bounds[1].gamma1), [0.9662, 0.9662]);
}

/// `pgdsl design` of IEEE 39 (bus 39 the infinite bus) and of NPCC, as the shipped design
/// files' headers give them.
const IEEE39: [&str; 6] = [
    "--network",
    "data/networks/matpower/case39.m",
    "--dynamics",
    "data/networks/psse/ieee39/ieee39.dyr",
    "--infinite",
    "39:1",
];
const NPCC: [&str; 4] = [
    "--network",
    "data/networks/psse/npcc/npcc.raw",
    "--dynamics",
    "data/networks/psse/npcc/npcc_full.dyr",
];

/// The valve design of `data/design/npcc_practical_valve.toml` but for its lag.
const NPCC_VALVE: [&str; 6] = [
    "--loop",
    "steam_valve_accel",
    "--method",
    "practical",
    "--mu",
    "0.253",
];

/// The shipped design files are what their headers' commands write today: computed, never
/// edited.
#[test]
fn the_shipped_designs_are_what_the_command_writes() {
    let dir = std::env::temp_dir().join(format!("pgdsl-netdesign-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let practical = ["--method", "practical"];
    let valve = [&NPCC_VALVE[..], &["--valve-lag", "0.035"]].concat();
    let designs: [(&str, Vec<&str>); 5] = [
        ("ieee39_excitation", IEEE39.to_vec()),
        ("npcc_excitation", NPCC.to_vec()),
        ("ieee39_practical", [&IEEE39[..], &practical].concat()),
        ("npcc_practical", [&NPCC[..], &practical].concat()),
        ("npcc_practical_valve", [&NPCC[..], &valve[..]].concat()),
    ];
    for (name, args) in designs {
        let shipped = std::fs::read_to_string(root().join(format!("data/design/{name}.toml"))).unwrap();
        let written = dir.join(format!("{name}.toml"));
        let mut all = vec!["design"];
        all.extend_from_slice(&args);
        all.extend(["--write", written.to_str().unwrap()]);
        let o = pgdsl(&all);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(std::fs::read_to_string(&written).unwrap(), shipped, "{name}");
        let command = format!("pgdsl design {} --write FILE", args.join(" "));
        assert!(shipped.contains(&command), "{name}: the header names `{command}`");
    }
    // IEEE 39's GENROU data (Xl > X''d on 8 of its 9 designed machines) give the field's path
    // a right-half-plane zero on the detailed machine; NPCC's do not (docs/models.md §7).
    let header =
        |name: &str| std::fs::read_to_string(root().join(format!("data/design/{name}.toml"))).unwrap();
    let practical = header("ieee39_practical");
    assert_eq!(practical.matches(": zero at ").count(), 8, "{practical}");
    assert!(
        practical.contains("#   33_1: zero at 16.4 1/s, the law's chain at 49.6 1/s"),
        "{practical}"
    );
    assert!(!header("npcc_practical").contains("zero at"));
    let stdout = String::from_utf8_lossy(&pgdsl(&[&["design"][..], &NPCC].concat()).stdout).into_owned();
    // NPCC: the 27 one-axis machines are designed, the 21 classical ones named as left out.
    assert_eq!(stdout.matches("Not designed (open loop)").count(), 21, "{stdout}");
    assert!(stdout.contains("(27 of 48 machines)"), "{stdout}");
    let json = pgdsl(&[&["design"][..], &IEEE39, &["--json"]].concat());
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(v["machines"].as_array().unwrap().len(), 9);
    assert_eq!(v["assumptions"]["field_ceiling"], 5.0);
    assert_eq!(v["design"]["subsystems"].as_array().unwrap().len(), 9);
    std::fs::remove_dir_all(&dir).ok();
}

/// NPCC: the 27 designed machines under the law, the 21 classical ones open loop, hold the
/// scenario's fault that the open loop loses.
#[test]
fn npcc_closed_loop_holds_what_the_open_loop_loses() {
    let (case, prepared, _, _, open) = closed_and_open("data/scenarios/npcc_excitation.toml", false);
    let name = |k: usize| case.machines[k].name.clone();
    // On the GENROU machines (the scenario's default, `machines = "detailed"`). On the paper's
    // one-axis machines the open loop lost 26_1 at 5.139 s.
    assert_eq!(open.metrics.verdict_naming(name), "lost 26_1 2.018s");
    // The network's own IEEEX1 exciters hold it.
    let standard = simulate_case(&case, &prepared, ControllerKind::Standard, None, false).unwrap();
    assert!(standard.metrics.stable, "{}", standard.metrics.verdict());
}

/// The bounds are per pair and cover the true interconnection over the study: every designed
/// machine's own-speed bound is at least `E'_q0² |Y_ii|` of the intact network.
#[test]
fn ieee39_bounds_cover_the_own_speed_term() {
    let import = ImportOptions {
        infinite: vec![(39, "1".into())],
        ..ImportOptions::default()
    };
    let imported = Imported::load(
        &root().join("data/networks/matpower/case39.m"),
        &root().join("data/networks/psse/ieee39/ieee39.dyr"),
        &import,
    )
    .unwrap();
    let design = design_network(&imported, &NetworkDesignOptions::new(ControlLoop::Excitation)).unwrap();
    assert_eq!(design.machines.len(), 9);
    assert!(design.excluded.is_empty());
    let intact = imported.plant.reduce_intact().unwrap();
    for (k, m) in design.machines.iter().enumerate() {
        let i = m.plant_index;
        let y_ii = intact.g[(i, i)].hypot(intact.b[(i, i)]);
        assert!(m.bounds.gamma2[k] >= m.e_q_prime0.powi(2) * y_ii, "{}", m.name);
        // (21): the own-angle term is the sum of the others.
        let others: f64 = (0..9).filter(|&j| j != k).map(|j| m.bounds.gamma1[j]).sum();
        assert!((m.bounds.gamma1[k] - others).abs() <= 1e-12 * others);
    }
}

/// The shipped closed loop: the designed excitation laws hold the 3-cycle fault at bus 16,
/// which the open loop (held field) does not survive, nor even the trip alone; the certificate
/// covers the nine designed machines by name.
#[test]
fn ieee39_closed_loop_holds_what_the_open_loop_loses() {
    let (case, prepared, design, closed, open) =
        closed_and_open("data/scenarios/ieee39_excitation.toml", true);
    // The figures docs/networks.md and the README quote.
    let name = |k: usize| case.machines[k].name.clone();
    assert_eq!(open.metrics.verdict_naming(name), "lost 36_1 1.554s");
    let options = CctOptions::default();
    let cct = case_cct(
        &case,
        &prepared,
        ControllerKind::Derived,
        design.as_ref(),
        &options,
    )
    .unwrap();
    assert_eq!(format!("{:.3}", cct.cct.unwrap()), "0.065");
    let cct = case_cct(&case, &prepared, ControllerKind::OpenLoop, None, &options).unwrap();
    assert_eq!(cct.status, CctStatus::UnstableWithoutFault);
    let cert = systems::analysis::certify(&case, &prepared, design.as_ref(), &closed)
        .unwrap()
        .unwrap();
    let names: Vec<&str> = cert.machines.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "30_1", "31_1", "32_1", "33_1", "34_1", "35_1", "36_1", "37_1", "38_1"
        ]
    );
}

#[test]
fn what_cannot_be_designed_is_named() {
    let load = |file: &str, dyr: &str| {
        Imported::load(&root().join(file), &root().join(dyr), &ImportOptions::default()).unwrap()
    };
    // Every Kundur machine is classical in this file: no field to control.
    let kundur = load(
        "data/networks/psse/kundur/kundur.raw",
        "data/networks/psse/kundur/kundur_gencls.dyr",
    );
    let err = design_network(&kundur, &NetworkDesignOptions::new(ControlLoop::Excitation)).unwrap_err();
    assert!(matches!(err, NetworkDesignError::NothingToDesign { .. }), "{err}");
    assert!(err.to_string().contains("GENCLS"), "{err}");
    let mut options = NetworkDesignOptions::new(ControlLoop::Excitation);
    options.machines = Some(vec!["99_1".into()]);
    let full = load(
        "data/networks/psse/kundur/kundur.raw",
        "data/networks/psse/kundur/kundur_full.dyr",
    );
    let err = design_network(&full, &options).unwrap_err();
    assert!(err.to_string().contains("`99_1` is not in the network"), "{err}");
    let o = pgdsl(&[
        "design",
        "--network",
        "data/networks/psse/kundur/kundur.raw",
        "--dynamics",
        "data/networks/psse/kundur/kundur_full.dyr",
        "--e-q-max",
        "abc",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected a factor like `1.2x`"));
}

/// The practical method (docs/theory.md §7) on IEEE 39 and NPCC: the same bounds' theory with
/// every machine's ε, ρ, c chosen at the paper's L2 level. The largest gain falls from 5e7
/// (IEEE 39, the paper's constants over the same n−1 bounds) and 1e10 (NPCC) to the order of
/// 1e3, and the laws, evaluated continuously on the one-axis machines they were designed on,
/// hold and settle the scenarios' faults, and so do they sampled at 100 Hz; the standard
/// controls on the same machines are the comparison.
#[test]
fn the_practical_designs_settle_with_gains_of_the_order_of_a_thousand() {
    use systems::network_design::constants::largest_gains;
    for (scenario, largest) in [
        ("data/scenarios/ieee39_practical.toml", 1.5e3),
        ("data/scenarios/npcc_practical.toml", 5e3),
    ] {
        // Traced: a run without its trace has no settling time.
        let (case, prepared, design, closed, _) = closed_and_open(scenario, true);
        let design = design.unwrap();
        let gains = largest_gains(&design);
        let max = gains.iter().copied().fold(0.0, f64::max);
        assert!(max < largest, "{scenario}: largest gain {max:e}");
        // At most the level of the paper's constants.
        assert!(design.solution().mu.l2 <= 1.5831434944115277e-2 * (1.0 + 1e-12));
        assert!(closed.metrics.settled, "{scenario}: {}", closed.metrics.verdict());
        assert!(closed.metrics.settling_time.unwrap() < 6.0, "{scenario}");
        let standard = simulate_case(&case, &prepared, ControllerKind::Standard, None, false).unwrap();
        assert!(standard.metrics.stable, "{scenario}");
        // A digital controller at 100 Hz behind a zero-order hold does the same.
        let mut sampled = case.clone();
        sampled.controller.evaluation = systems::plant::Evaluation::Sampled { period: 0.01 };
        let run = simulate_case(&sampled, &prepared, ControllerKind::Derived, Some(&design), true).unwrap();
        assert!(
            run.metrics.settled,
            "{scenario} at 100 Hz: {}",
            run.metrics.verdict()
        );
        assert!(run.metrics.settling_time.unwrap() < 6.0, "{scenario} at 100 Hz");
    }
}

/// The steam-valve loop in accelerating-power coordinates (docs/theory.md §9) on NPCC, a design
/// for each of the 29 machines with a governor, evaluated continuously on the paper's machines
/// and turbines, the valves driven as 0.035 s lags (the design refuses a lag with which a
/// machine's own loop is unstable: 0.1 s names 21_1, stable below 0.061 s):
/// - on unlimited valves it holds and settles the fault that the governors' droop alone
///   (26_1 lost at 8.9 s) and the held mechanical power (5.1 s) lose (measured: settled
///   3.00 s, at most 5.0° from the prefault angles);
/// - on the valves' stops it holds, but as a relay: it does not settle, and most valves sit on
///   a stop for most of the run (measured: 26 of 29 for more than 5 of the 10 s);
/// - the valve command's gains (the opening's times T_e/T_f, plus the droop) stay below 1e4 on
///   the 24 machines with a 0.5 s servo (measured: at most 9.83e3) and reach 2.9e5 on the five
///   whose servo is 10 s, which the stage speeds up 286 times.
#[test]
fn the_valve_design_in_accelerating_power_settles_npcc_on_unlimited_valves_and_is_a_relay_on_stops() {
    let scenario = "data/scenarios/npcc_practical_valve.toml";
    let (case, prepared, design, closed, open) = closed_and_open(scenario, true);
    let design = design.unwrap();
    assert_eq!(design.control_loop(), ControlLoop::SteamValveAccel);
    assert_eq!(design.file.machines.len(), 29);
    assert_eq!(case.controller.evaluation, systems::plant::Evaluation::Continuous);
    let report = pgdsl_suite::report::DesignReport::new(&design.file).unwrap();
    for (s, m) in report.subsystems.iter().zip(&design.file.machines) {
        let largest = (s.valve_command.as_ref().unwrap().0.iter())
            .map(|(_, g)| g.abs())
            .fold(0.0, f64::max);
        match m.table1.t_e.unwrap() {
            t_e if t_e <= 0.5 => assert!(largest < 1e4, "{}: {largest:e}", m.name),
            _ => assert!(largest < 3e5, "{}: {largest:e}", m.name),
        }
    }
    assert!(!open.metrics.stable, "{}", open.metrics.verdict());
    let droop = simulate_case(&case, &prepared, ControllerKind::Droop, None, false).unwrap();
    assert!(!droop.metrics.stable, "{}", droop.metrics.verdict());
    let ideal = simulate_case(
        &case,
        &prepared,
        ControllerKind::DerivedIdeal,
        Some(&design),
        true,
    )
    .unwrap();
    assert!(
        ideal.metrics.settled,
        "unlimited valves: {}",
        ideal.metrics.verdict()
    );
    assert!(ideal.metrics.settling_time.unwrap() < 4.0);
    assert!(
        closed.metrics.stable && !closed.metrics.settled,
        "{}",
        closed.metrics.verdict()
    );
    let on_stop = (closed.metrics.machines.iter())
        .filter(|m| m.time_on_valve_position_limit > 5.0)
        .count();
    assert!(on_stop > 20, "{on_stop} valves on a stop for more than 5 s");
    // A lag with which a machine's own loop is unstable is refused, naming the machine.
    let o = pgdsl(&[&["design"][..], &NPCC, &NPCC_VALVE, &["--valve-lag", "0.1"]].concat());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("`21_1`") && err.contains("stable for T_f below 0.061"),
        "{err}"
    );
}

/// The voltage loop of the practical scenarios (docs/theory.md §8): on IEEE 39 after the bus-16
/// fault, every terminal voltage is back within 0.01 p.u. of its set point from 5 s on
/// (measured: within 0.005 at 5 s, the last excursion beyond 0.01 ends at 3.99 s), where
/// without the loop the law holds the prefault angles and leaves 30_1, 35_1 and 36_1
/// 0.04–0.06 p.u. away; each field is on its limit less than 1 s, never after 3 s.
#[test]
fn the_voltage_loop_brings_the_terminal_voltages_back_to_their_set_points() {
    let (mut case, prepared, design, closed, _) =
        closed_and_open("data/scenarios/ieee39_practical.toml", true);
    assert!(case.controller.voltage_loop.is_some());
    let off = |run: &systems::analysis::Run, from: f64| -> f64 {
        let tr = &run.result.trace;
        let k0 = tr.t.iter().position(|&t| t >= from).unwrap();
        tr.machines
            .iter()
            .map(|m| {
                m.v_t[k0..]
                    .iter()
                    .map(|v| (v - m.v_t[0]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    };
    let with_loop = off(&closed, 5.0);
    assert!(with_loop <= 0.01, "largest |V_t − V_ref| after 5 s: {with_loop}");
    assert!(
        closed.metrics.settled && closed.metrics.settling_time.unwrap() < 5.0,
        "{}",
        closed.metrics.verdict()
    );
    let tr = &closed.result.trace;
    let on_limit = tr.machines.iter().flat_map(|m| {
        m.limits
            .iter()
            .zip(&tr.t)
            .filter(|(l, _)| l.field)
            .map(|(_, &t)| t)
    });
    assert!(on_limit.fold(0.0, f64::max) < 3.0);
    for m in &closed.metrics.machines {
        assert!(m.time_on_field_limit < 1.0, "{m:?}");
    }
    case.controller.voltage_loop = None;
    let without = simulate_case(&case, &prepared, ControllerKind::Derived, design.as_ref(), true).unwrap();
    let without_loop = off(&without, 5.0);
    assert!(without_loop > 0.04, "without the loop: {without_loop}");
}

/// `--mu` belongs to the practical method; `--trade-off` prints the curve, which never rises
/// as the level loosens.
#[test]
fn the_practical_method_options_are_checked_and_the_trade_off_is_printed() {
    let base = [&["design"][..], &IEEE39].concat();
    let o = pgdsl(&[&base[..], &["--mu", "0.1"]].concat());
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--mu sets the L2 level of --method practical"),
        "{err}"
    );
    let o = pgdsl(&[&base[..], &["--method", "practical", "--trade-off"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    let gains: Vec<f64> = out
        .lines()
        .filter(|l| l.trim_start().starts_with("μ ="))
        .filter_map(|l| l.split("largest gain ").nth(1))
        .map(|g| g.trim().parse().unwrap())
        .collect();
    assert_eq!(gains.len(), 6, "{out}");
    assert!(gains.windows(2).all(|w| w[1] <= w[0]), "{gains:?}");
    assert!(gains[2] < 1e3, "at the paper's level: {gains:?}");
}

/// The practical design on its design model (the paper's machines): the dissipation inequality
/// holds wherever its assumptions hold, the bound is exceeded only at the fault's onset, and
/// after the clearing the assumptions hold at least 90 % of the time on every machine (the
/// rest is the field on its limit, never after 1.2 s; measured: last at 1.11 s on 35_1).
#[test]
fn the_practical_certificate_holds_and_says_how_much_of_the_post_fault_time_it_covers() {
    let (case, prepared, design, closed, _) =
        closed_and_open("data/scenarios/ieee39_practical_certified.toml", true);
    assert!(closed.metrics.settled, "{}", closed.metrics.verdict());
    let cert = systems::analysis::certify(&case, &prepared, design.as_ref(), &closed)
        .unwrap()
        .unwrap();
    // With a voltage loop the reference moves: the certificate about δ0 says it does not apply.
    let mut moving = case.clone();
    moving.controller.voltage_loop = Some(systems::controllers::VoltageLoop {
        time_constant: 0.2,
        range: 0.35,
        reactive_droop: 0.0,
    });
    let err = systems::analysis::certify(&moving, &prepared, design.as_ref(), &closed).unwrap_err();
    assert!(err.to_string().contains("voltage loop"), "{err}");
    assert!(cert.holds_where_assumed);
    for m in &cert.machines {
        let a = &m.after_clearing;
        assert_eq!(a.from_s, 0.15, "{}", m.name);
        assert!(a.assumed_fraction >= 0.9, "{}: {a:?}", m.name);
        assert!(
            m.bound_exceeded.iter().all(|i| i.end < 0.15),
            "{}: {:?}",
            m.name,
            m.bound_exceeded
        );
        assert!(
            m.limits_binding.iter().all(|i| i.end < 1.2),
            "{}: {:?}",
            m.name,
            m.limits_binding
        );
    }
}
