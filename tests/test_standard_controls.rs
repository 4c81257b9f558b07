//! The shipped scenarios with the networks' own controls: every kind of run each one lists,
//! on the `.dyr` machine models (`machines = "detailed"`, the default when the file has
//! controls), gives the verdict written here. The models themselves are checked against the
//! reference simulator in `test_reference_andes_standard.rs`; these pin what the scenarios show
//! a user (docs/models.md §7).

use std::path::{Path, PathBuf};

use systems::analysis::{prepare, simulate_case};
use systems::cases::{Case, LineReading};
use systems::design_file::DesignedLoop;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// Each run kind of `scenario` in its `run` order, with its verdict.
fn verdicts(scenario: &str) -> Vec<(String, String)> {
    let case = Case::load(root().join("data/scenarios").join(scenario)).unwrap();
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let design: Option<DesignedLoop> = systems::analysis::design(&case, &case.controller.run).unwrap();
    let name = |k: usize| case.machines[k].name.clone();
    case.controller
        .run
        .iter()
        .map(|&kind| {
            let run = simulate_case(&case, &prepared, kind, design.as_ref(), true).unwrap();
            (kind.name().to_string(), run.metrics.verdict_naming(name))
        })
        .collect()
}

fn pairs(expected: &[(&str, &str)]) -> Vec<(String, String)> {
    expected
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// IEEE 39 with IEEEX1 + IEEEST + TGOV1 over 20 s: the standard controls hold the bus-16 fault
/// (unsettled: machine 39's field keeps its 0.3 Hz oscillation); held fields lose it.
#[test]
fn ieee39_standard_controls_hold_the_bus_16_fault() {
    assert_eq!(
        verdicts("ieee39_full.toml"),
        pairs(&[("standard", "held, unsettled"), ("open_loop", "lost 33_1 7.446s")])
    );
}

/// The law designed on the one-axis model, on GENROU machines: the standard controls hold and
/// settle, the law loses synchronism — the robustness test the design fails (on the one-axis
/// machines, `ieee39_excitation.toml`, it holds).
#[test]
fn ieee39_law_designed_on_one_axis_loses_on_genrou() {
    assert_eq!(
        verdicts("ieee39_detailed.toml"),
        pairs(&[
            ("standard", "held, settled"),
            ("derived", "lost 34_1 4.928s"),
            ("open_loop", "lost 33_1 1.350s"),
        ])
    );
}

/// The practical design (gains of the order of 1e3, docs/theory.md §7) on the same GENROU
/// machines: the law holds the fault with smaller swings than the standard controls but does
/// not settle. Its field runs between its limits to the end: the closed loop is unstable at
/// the steady state through GENROU's d-axis damper and the file's leakage reactances above
/// X''d (docs/models.md §7, "The derived law on a library machine"; `tests/test_modes.rs`).
#[test]
fn ieee39_practical_design_on_genrou_holds_and_does_not_settle() {
    assert_eq!(
        verdicts("ieee39_practical_detailed.toml"),
        pairs(&[
            ("derived", "held, unsettled"),
            ("standard", "held, settled"),
            ("open_loop", "lost 33_1 1.350s"),
        ])
    );
}

/// NPCC's practical design on its GENROU machines, whose data have `Xl < X''d` (no
/// right-half-plane zero in the field's path): with the reactive droop and the
/// frequency-following reference of the scenario (docs/theory.md §8) the law holds and settles
/// the fault (measured 4.78 s), where the network's own exciters and governors hold it but do
/// not settle within 10 s. Without those two settings the law holds but does not settle
/// either: 23_1 and 23_2 drift apart.
#[test]
fn npcc_practical_design_on_genrou_holds_and_settles() {
    assert_eq!(
        verdicts("npcc_practical_detailed.toml"),
        pairs(&[
            ("derived", "held, settled"),
            ("standard", "held, unsettled"),
            ("open_loop", "lost 26_1 2.018s"),
        ])
    );
    let mut bare = Case::load(root().join("data/scenarios/npcc_practical_detailed.toml")).unwrap();
    bare.controller.frequency_reference = None;
    bare.controller.voltage_loop.as_mut().unwrap().reactive_droop = 0.0;
    let prepared = prepare(&bare, LineReading::Single).unwrap();
    let design = systems::analysis::design(&bare, &bare.controller.run).unwrap();
    let run = simulate_case(
        &bare,
        &prepared,
        systems::cases::ControllerKind::Derived,
        design.as_ref(),
        true,
    )
    .unwrap();
    assert_eq!(run.metrics.verdict(), "held, unsettled");
}

/// IEEE 39's `.dyr` data put the leakage reactance above X''d on 8 of the 9 GENROU machines a
/// scenario runs: accepted, and named in a warning where the GENROU model runs, not where the
/// one-axis reduction replaces it.
#[test]
fn a_negative_damper_leakage_is_named_where_genrou_runs() {
    let warnings = |scenario: &str| {
        let case = Case::load(root().join("data/scenarios").join(scenario)).unwrap();
        case.imported.map(|i| i.warnings).unwrap_or_default()
    };
    let leakage = |w: &Vec<String>| {
        w.iter()
            .filter(|w| w.contains("Xl above X''d"))
            .cloned()
            .collect::<Vec<_>>()
    };
    let detailed = leakage(&warnings("ieee39_practical_detailed.toml"));
    assert_eq!(detailed.len(), 1, "{detailed:?}");
    assert!(
        detailed[0]
            .contains("on 8 of 9 GENROU/GENSAL machines (30:1, 31:1, 32:1, 33:1, 34:1, 36:1, 37:1, 38:1)"),
        "{detailed:?}"
    );
    assert!(leakage(&warnings("ieee39_practical.toml")).is_empty());
    assert!(leakage(&warnings("npcc.toml")).is_empty());
    assert!(leakage(&warnings("npcc_practical_detailed.toml")).is_empty());
}

/// The other shipped networks with their own controls.
#[test]
fn the_shipped_networks_with_their_own_controls() {
    for (scenario, expected) in [
        (
            "kundur_full.toml",
            [("standard", "held, unsettled"), ("open_loop", "held, unsettled")],
        ),
        (
            "ieee14.toml",
            [("standard", "held, settled"), ("open_loop", "held, settled")],
        ),
        (
            "npcc.toml",
            [("standard", "held, unsettled"), ("open_loop", "lost 26_1 2.018s")],
        ),
        (
            "wecc.toml",
            [("standard", "lost 10_1 0.917s"), ("open_loop", "lost 5_1 0.786s")],
        ),
    ] {
        assert_eq!(verdicts(scenario), pairs(&expected), "{scenario}");
    }
}

/// A stabilizer on accelerating power (IEEEST MODE 4, `P_m − P_e`) leaves the steady state
/// at rest: its output is zero there only if it reads the governor's `P_m` of the same
/// evaluation (it once read 0, and the field drifted off at once). IEEE 14 with its IEEEST
/// switched from MODE 3 to MODE 4 and its lag T4 removed (so that the signal reaches the
/// output at once, through the washout), no disturbance, 2 s.
#[test]
fn an_accelerating_power_stabilizer_keeps_the_steady_state() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("standard-controls-mode4");
    std::fs::create_dir_all(&dir).unwrap();
    let data = root().join("data/networks/psse/ieee14");
    let dyr = std::fs::read_to_string(data.join("ieee14.dyr")).unwrap();
    let mode3 = "3 'IEEEST' 1          3 ";
    assert!(dyr.contains(mode3), "the IEEEST record of ieee14.dyr moved");
    let lag = "0.75000       1.0000       4.2000";
    assert_eq!(
        dyr.matches(lag).count(),
        1,
        "the IEEEST record of ieee14.dyr changed"
    );
    let mode4 = dyr
        .replace(mode3, "3 'IEEEST' 1          4 ")
        .replace(lag, "0.0000       1.0000       4.2000");
    std::fs::write(dir.join("mode4.dyr"), mode4).unwrap();
    let text = format!(
        "name = \"mode4\"\ncontrol_loop = \"excitation\"\nhorizon = 2.0\n\
         [network]\nfile = {:?}\ndynamics = {:?}\n\
         [controller]\nrun = [\"standard\"]\n",
        data.join("ieee14.raw"),
        dir.join("mode4.dyr"),
    );
    let file = dir.join("mode4.toml");
    let case = Case::parse(&text, &file).unwrap();
    let prepared = prepare(&case, LineReading::Single).unwrap();
    let run = simulate_case(
        &case,
        &prepared,
        systems::cases::ControllerKind::Standard,
        None,
        true,
    )
    .unwrap();
    for m in &run.metrics.machines {
        assert!(m.max_abs_delta_dev_deg < 1e-9, "{m:?}");
    }
}
