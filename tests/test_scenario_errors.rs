//! Bad scenario files, through every stage a run meets — loading, the study, the steady state,
//! the design and the controls — give errors that name the file, the key and the problem, and
//! nothing panics. (The loader's own reference and range checks are in
//! `tests/test_plant_loader.rs`; these tests follow a scenario to a run.)

use std::path::Path;

use systems::analysis::{AnalysisError, controls, design, prepare};
use systems::cases::{Case, LineReading, paper_case_path};

const FILE: &str = "edited/scenario.toml";

fn case_text(k: usize) -> String {
    std::fs::read_to_string(paper_case_path(k)).unwrap()
}

/// Loads the text as a scenario and prepares every run it asks for: the study and steady state
/// of each reading, the design, the controls of each controller.
fn run_stages(text: &str) -> Result<(), AnalysisError> {
    let case = Case::parse(text, Path::new(FILE))?;
    let design = design(&case, &case.controller.run)?;
    for &reading in &case.readings {
        let prepared = prepare(&case, reading)?;
        for &kind in &case.controller.run {
            controls(&case, &prepared, kind, design.as_ref())?;
        }
    }
    Ok(())
}

/// The error of `text`: it names the file, the key (in backquotes, as every message does)
/// and contains `words`.
fn error(text: &str, key: &str, words: &str) -> String {
    let err = run_stages(text).expect_err("the scenario must be rejected");
    let msg = err.to_string();
    assert!(msg.starts_with(FILE), "names the file: {msg}");
    assert!(msg.contains(key), "names the key {key}: {msg}");
    assert!(msg.contains(words), "says `{words}`: {msg}");
    println!("{msg}");
    msg
}

#[test]
fn unknown_keys_are_named_with_their_line() {
    let text = case_text(1).replace("horizon = 6.0", "horizn = 6.0");
    error(&text, "unknown field `horizn`", "line");
    let text = case_text(1).replace(
        "evaluation = \"continuous\"",
        "evaluation = \"continuous\"\nperiode = 1e-3",
    );
    error(&text, "unknown field `periode`", "expected one of");
    let text = format!("{}\n[solver]\nrtoll = 1e-8\n", case_text(2));
    error(&text, "unknown field `rtoll`", "expected one of `method`, `rtol`");
}

#[test]
fn missing_machines_are_named() {
    let text = case_text(1);
    let cut = text.find("[[machines]]").unwrap();
    let end = text.find("[disturbance]").unwrap();
    error(
        &format!("{}{}", &text[..cut], &text[end..]),
        "`machines`",
        "no [[machines]]",
    );
    // A scenario whose design file lacks a machine: the derived law cannot be put on it.
    let design = std::fs::read_to_string(systems::design_file::PAPER_EXCITATION.file_path()).unwrap();
    let one = &design[..design.rfind("[[machines]]").unwrap()];
    let one = one
        .replace("[0.7817, 0.7817]", "[0.7817]")
        .replace("[1.4, 1.4]", "[1.4]");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scenario-errors");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("one_machine.toml");
    std::fs::write(&path, &one).unwrap();
    let text = case_text(1).replace(
        "evaluation = \"continuous\"",
        &format!("evaluation = \"continuous\"\ndesign = \"{}\"", path.display()),
    );
    // The printed law of that file is for one machine: rejected at load.
    error(
        &text,
        "`controller.run[1]`",
        "\"printed94\" is printed for 1 machines",
    );
    let text = text.replace("\"printed94\", ", "");
    // A design of gen1 alone is placed on gen1 by name (gen2 runs open loop): it loads.
    run_stages(&text).expect("a design of some machines by name");
    // A design machine the plant does not have is named.
    std::fs::write(&path, one.replace("name = \"gen1\"", "name = \"gen9\"")).unwrap();
    error(
        &text,
        "`controller.design`",
        "the design's machine `gen9` is not a machine of the plant (its machines: gen1, gen2); designs are placed by name",
    );
}

#[test]
fn negative_reactances_are_named() {
    error(
        &case_text(1).replace("x = 0.6", "x = -0.6"),
        "`lines[2].x`",
        "must be positive, got -0.6",
    );
    error(
        &case_text(3).replace("x_t = 0.11", "x_t = -0.11"),
        "`machines[1].x_t`",
        "non-negative",
    );
    error(
        &case_text(1).replace("x_d = 1.863", "x_d = 0.1"),
        "`machines[0].x_d`",
        "at least x'_d",
    );
}

#[test]
fn a_fault_on_a_line_that_does_not_exist_is_named() {
    error(
        &case_text(1).replace("line = \"1-2\"", "line = \"1-4\""),
        "`fault.line`",
        "line `1-4` does not exist (lines: 1-2, 1-3, 2-3)",
    );
    // λ = 1 on line 1-3 is the infinite bus itself.
    let text = case_text(1)
        .replace("line = \"1-2\"", "line = \"1-3\"")
        .replace("lambda = 0.2", "lambda = 1.0");
    error(&text, "`fault.lambda`", "infinite bus");
    error(
        &case_text(1).replace("line = \"1-2\"\nlambda = 0.2", "bus = \"7\""),
        "`fault.bus`",
        "bus `7` does not exist",
    );
}

#[test]
fn infeasible_initialization_is_named() {
    // No steady state: gen 1 cannot deliver 5 p.u. over this network.
    let text = case_text(1).replace("p_m = 1.10", "p_m = 5.0");
    error(
        &text,
        "`machines`",
        "infeasible initialization (`gen1` p_m = 5, v_t = 1",
    );
    // A steady state whose field voltage the exciter cannot supply.
    let text = case_text(1).replace("e_f = [-3.0, 6.0]", "e_f = [-3.0, 1.5]");
    error(&text, "`machines[0]`", "E_f0 = 2.");
    // A steam-valve case whose steady valve opening P_m0/K_m lies beyond the stroke.
    let text = case_text(4).replace("p_m = 0.57", "p_m = 1.2");
    error(&text, "`machines[0].p_m`", "X_e0 = P_m0/K_m = 1.2000");
}

#[test]
fn bad_controller_and_solver_sections_are_named() {
    let exc = case_text(1);
    let steam = case_text(4);
    let run = "run = [\"derived\", \"printed94\", \"open_loop\"]";
    error(
        &exc.replace(run, "run = [\"derivd\"]"),
        "`controller.run[0]`",
        "unknown controller \"derivd\"",
    );
    error(
        &exc.replace(run, "run = [\"droop\"]"),
        "`controller.run[0]`",
        "control_loop is excitation",
    );
    error(
        &steam.replace(
            "run = [\"derived\", \"droop\", \"open_loop\"]",
            "run = [\"printed94\"]",
        ),
        "`controller.run[0]`",
        "excitation law",
    );
    error(
        &exc.replace(run, "run = [\"derived\", \"derived\"]"),
        "`controller.run[1]`",
        "listed twice",
    );
    error(
        &steam.replace("period = 1e-3\n", ""),
        "`controller.period`",
        "needs its period",
    );
    error(
        &steam.replace("period = 1e-3", "period = -1e-3"),
        "`controller.period`",
        "must be positive",
    );
    error(
        &exc.replace("\"continuous\"", "\"analog\""),
        "`controller.evaluation`",
        "\"analog\"",
    );
    error(
        &exc.replace("evaluation = \"continuous\"", "design = \"nowhere.toml\""),
        "`controller.design`",
        "edited/nowhere.toml does not exist",
    );
    let voltage_loop = |body: &str| format!("{exc}\n[controller.voltage_loop]\n{body}\n");
    error(
        &voltage_loop("time_constant = 0.0"),
        "`controller.voltage_loop.time_constant`",
        "must be positive, got 0",
    );
    error(
        &voltage_loop("time_constant = 0.2\nrange_deg = 120.0"),
        "`controller.voltage_loop.range_deg`",
        "must lie in (0, 90] degrees",
    );
    error(
        &voltage_loop("time_constant = 0.2\nreactive_droop = -0.05"),
        "`controller.voltage_loop.reactive_droop`",
        "must be finite and at least 0",
    );
    error(
        &voltage_loop("time_constant = 0.2\n[controller.frequency_reference]\ntime_constant = 0.0"),
        "`controller.frequency_reference.time_constant`",
        "must be positive",
    );
    error(
        &voltage_loop("gain = 1.0"),
        "unknown field `gain`",
        "time_constant",
    );
    error(
        &voltage_loop("time_constant = 0.2").replace(run, "run = [\"printed94\", \"open_loop\"]"),
        "`controller.voltage_loop`",
        "has no \"derived\"",
    );
    error(
        &format!("{steam}\n[controller.voltage_loop]\ntime_constant = 0.2\n"),
        "`controller.voltage_loop`",
        "steam valve",
    );
    error(
        &format!("{exc}\n[solver]\nrtol = -1e-8\n"),
        "`solver.rtol`",
        "must lie in [1e-14, 0.1], got -1e-8",
    );
    error(
        &format!("{exc}\n[solver]\nmethod = \"euler\"\n"),
        "`solver.method`",
        "\"euler\"",
    );
}

#[test]
fn a_fault_clearing_that_cannot_happen_is_named() {
    let bus = case_text(1).replace("line = \"1-2\"\nlambda = 0.2", "bus = \"1\"");
    let bus = bus.replace("readings = [\"single\", \"double\"]", "readings = [\"single\"]");
    error(
        &bus.replace("t_reclose = 1.0", "clear_by = \"open_line\""),
        "`fault.clear_by`",
        "no line to open",
    );
    error(&bus, "`fault.t_reclose`", "nothing is reclosed");
    error(
        &case_text(1).replace("t_reclose = 1.0", "clear_by = \"trip\""),
        "`fault.clear_by`",
        "\"trip\"",
    );
}

/// Deleting any one line of a scenario file either leaves a valid scenario or gives an error
/// with the file's name — never a panic, at any stage up to the controls.
#[test]
fn no_single_deleted_line_makes_a_stage_panic() {
    for k in [1, 4] {
        let text = case_text(k);
        let lines: Vec<&str> = text.lines().collect();
        let mut rejected = 0;
        for skip in 0..lines.len() {
            let edited: String = lines
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != skip)
                .map(|(_, l)| format!("{l}\n"))
                .collect();
            let outcome = std::panic::catch_unwind(|| run_stages(&edited).map_err(|e| e.to_string()));
            match outcome {
                Ok(Ok(())) => {}
                Ok(Err(msg)) => {
                    assert!(msg.starts_with(FILE), "line {}: {msg}", skip + 1);
                    rejected += 1;
                }
                Err(_) => panic!("case {k}: deleting line {} (`{}`) panics", skip + 1, lines[skip]),
            }
        }
        assert!(
            rejected > 20,
            "case {k}: most required lines are caught ({rejected})"
        );
    }
}

#[test]
fn an_unreadable_scenario_names_its_path() {
    let err = Case::load("no/such/scenario.toml").unwrap_err();
    assert!(
        err.to_string().starts_with("no/such/scenario.toml: cannot read"),
        "{err}"
    );
    assert!(run_stages(&case_text(2)).is_ok());
    assert!(
        prepare(
            &Case::parse(&case_text(2), Path::new(FILE)).unwrap(),
            LineReading::Double
        )
        .is_ok()
    );
}

/// Event times outside the horizon, and names that are not plain file stems, are rejected at
/// load (they used to give a silently wrong CCT, a "held" run with no fault, or files written
/// outside `--out`).
#[test]
fn events_after_the_horizon_and_path_names_are_named() {
    error(
        &case_text(1).replace("horizon = 6.0", "horizon = 0.2"),
        "`fault.t_open`",
        "is not before the horizon (0.2 s)",
    );
    let late = case_text(1).replace(
        "t_on = 0.1\nt_open = 0.25\nt_reclose = 1.0",
        "t_on = 10.0\nt_open = 10.15\nt_reclose = 10.9",
    );
    assert_ne!(late, case_text(1));
    error(&late, "`fault.t_on`", "is not before the horizon");
    error(
        &case_text(1).replace("name = \"case1\"", "name = \"../escaped\""),
        "`name`",
        "plain file stem",
    );
}
