//! The case files and their loader: every paper case loads; bad files give errors that
//! name the file, the key and the problem.

use std::path::Path;

use systems::cases::{Case, CaseError, ControlLoop, LineReading, paper_case, paper_case_path};

fn case1_text() -> String {
    std::fs::read_to_string(paper_case_path(1)).unwrap()
}

fn parse(text: &str) -> Result<Case, CaseError> {
    Case::parse(text, Path::new("edited/case1.toml"))
}

#[test]
fn all_paper_cases_load() {
    for k in 1..=5 {
        let case = paper_case(k).unwrap();
        assert_eq!(case.name, format!("case{k}"));
        assert_eq!(case.machines.len(), 2);
        assert_eq!(case.readings, vec![LineReading::Single, LineReading::Double]);
        let expected = if k <= 3 {
            ControlLoop::Excitation
        } else {
            ControlLoop::SteamValve
        };
        assert_eq!(case.control_loop, expected);
        assert_eq!(case.disturbance.d, vec![0.3, 0.3]);
        let f = case.fault.as_ref().unwrap();
        assert_eq!((f.t_on, f.t_open, f.t_reclose), (0.1, 0.25, Some(1.0)));
        for reading in [LineReading::Single, LineReading::Double] {
            let study = case.study(reading).unwrap();
            assert!(study.faulted_circuit.is_some());
            assert_eq!(study.scenario.events.len(), 4);
        }
    }
}

/// The double reading keeps the equivalent impedance: same prefault network.
#[test]
fn double_reading_has_the_same_intact_network() {
    let case = paper_case(1).unwrap();
    let single = case.study(LineReading::Single).unwrap();
    let double = case.study(LineReading::Double).unwrap();
    let names: Vec<&str> = double
        .plant
        .network()
        .lines()
        .iter()
        .map(|l| l.name.as_str())
        .collect();
    assert_eq!(names, ["1-2/a", "1-2/b", "1-3", "2-3"]);
    assert!((double.plant.network().lines()[0].x - 1.1).abs() < 1e-15);
    let a = single.plant.reduce_intact().unwrap();
    let b = double.plant.reduce_intact().unwrap();
    assert!((&a.b - &b.b).amax() < 1e-12);
}

fn assert_invalid(err: CaseError, key: &str, words: &str) {
    let text = err.to_string();
    assert!(text.starts_with("edited/case1.toml"), "{text}");
    assert_eq!(err.key(), Some(key), "{text}");
    assert!(text.contains(words), "{text}");
}

#[test]
fn unknown_key_is_rejected() {
    let text = case1_text().replace("t_d0 = 6.9", "t_d0 = 6.9\nt_do = 6.9");
    let err = parse(&text).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, CaseError::Parse { .. }));
    assert!(
        msg.starts_with("edited/case1.toml") && msg.contains("unknown field `t_do`"),
        "{msg}"
    );
    let text = case1_text().replace("[fault]", "[fault]\nclearing = 0.2");
    let msg = parse(&text).unwrap_err().to_string();
    assert!(msg.contains("unknown field `clearing`"), "{msg}");
}

#[test]
fn missing_required_key_is_named() {
    let text = case1_text().replace("omega0 = 314.159\n", "");
    let msg = parse(&text).unwrap_err().to_string();
    assert!(msg.contains("omega0"), "{msg}");
}

#[test]
fn missing_machines_are_rejected() {
    let text = case1_text();
    let cut = text.find("[[machines]]").unwrap();
    let end = text.find("[disturbance]").unwrap();
    let without = format!("{}{}", &text[..cut], &text[end..]);
    assert_invalid(parse(&without).unwrap_err(), "machines", "no [[machines]]");
}

#[test]
fn negative_reactance_is_rejected() {
    let text = case1_text().replace("x = 0.53", "x = -0.53");
    assert_invalid(
        parse(&text).unwrap_err(),
        "lines[1].x",
        "must be positive, got -0.53",
    );
    let text = case1_text().replace("x_d_prime = 0.257", "x_d_prime = -0.257");
    assert_invalid(
        parse(&text).unwrap_err(),
        "machines[0].x_d_prime",
        "must be positive",
    );
}

#[test]
fn fault_on_a_missing_line_is_rejected() {
    let text = case1_text().replace("line = \"1-2\"", "line = \"1-4\"");
    assert_invalid(
        parse(&text).unwrap_err(),
        "fault.line",
        "line `1-4` does not exist",
    );
    let text = case1_text().replace("lambda = 0.2", "lambda = 1.2");
    assert_invalid(parse(&text).unwrap_err(), "fault.lambda", "[0, 1]");
}

#[test]
fn other_reference_and_range_errors() {
    let text = case1_text().replace("bus = \"2\"", "bus = \"7\"");
    assert_invalid(
        parse(&text).unwrap_err(),
        "machines[1].bus",
        "bus `7` does not exist",
    );
    let text = case1_text().replace("to = \"inf\"\nx = 0.53", "to = \"nowhere\"\nx = 0.53");
    assert_invalid(
        parse(&text).unwrap_err(),
        "lines[1].to",
        "bus `nowhere` does not exist",
    );
    let text = case1_text().replace("d = 0.3", "d = [0.3]");
    assert_invalid(
        parse(&text).unwrap_err(),
        "disturbance.d",
        "1 values for 2 machines",
    );
    let text = case1_text().replace("e_f = [-3.0, 6.0]", "e_f = [6.0, -3.0]");
    assert_invalid(parse(&text).unwrap_err(), "limits.e_f", "min < max");
    let text = case1_text().replace("readings = [\"single\", \"double\"]", "readings = [\"triple\"]");
    assert_invalid(parse(&text).unwrap_err(), "fault.readings[0]", "\"triple\"");
    let text = case1_text().replace("control_loop = \"excitation\"", "control_loop = \"pss\"");
    assert_invalid(parse(&text).unwrap_err(), "control_loop", "\"pss\"");
}

#[test]
fn unreadable_file_names_the_path() {
    let err = Case::load("no/such/case.toml").unwrap_err();
    assert!(
        err.to_string().starts_with("no/such/case.toml: cannot read"),
        "{err}"
    );
}
