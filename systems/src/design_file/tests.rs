//! Unit tests of the design-file loader.
use super::*;
use crate::models::{excitation, steam_valve};

/// The excitation reference with the first occurrence of `from` replaced by `to`.
fn edited(from: &str, to: &str) -> Result<DesignFile, DesignFileError> {
    edited_in(PAPER_EXCITATION, from, to)
}

/// Replaces the first line that starts with `from` (comments never do).
fn edited_in(reference: Reference, from: &str, to: &str) -> Result<DesignFile, DesignFileError> {
    let (from, to) = (format!("\n{from}"), format!("\n{to}"));
    assert!(
        reference.text.contains(&from),
        "`{from}` is not in {}",
        reference.path
    );
    DesignFile::parse(&reference.text.replacen(&from, &to, 1), reference.path)
}

fn message(e: &DesignFileError) -> String {
    let m = e.to_string();
    assert!(
        m.starts_with(PAPER_EXCITATION.path) || m.starts_with(PAPER_STEAM_VALVE.path),
        "{m}"
    );
    m
}

#[test]
fn the_paper_files_load_with_the_constants_of_section_5() {
    let exc = PAPER_EXCITATION.load().unwrap();
    assert_eq!(exc.control_loop, ControlLoop::Excitation);
    assert_eq!(exc.omega0, 314.159);
    assert_eq!(exc.machines.len(), 2);
    for m in &exc.machines {
        assert_eq!(m.design, excitation::paper_design(), "{}", m.name);
    }
    assert_eq!(exc.machines[1].bounds["gamma1"], vec![0.9662, 0.9662]);
    assert_eq!(
        exc.machines[0].printed.gains.as_deref(),
        Some(&[19.68, 20.60, -93.81][..])
    );

    let sv = PAPER_STEAM_VALVE.load().unwrap();
    assert_eq!(sv.control_loop, ControlLoop::SteamValve);
    for m in &sv.machines {
        assert_eq!(m.design, steam_valve::paper_design(), "{}", m.name);
    }
    assert_eq!(sv.machines[0].bounds["g_sin"], vec![1.4, 1.4]);
    assert_eq!(sv.printed_mu_times_2pi, Some(0.94));
}

#[test]
fn the_embedded_references_are_the_files_on_disk() {
    for r in REFERENCES {
        assert_eq!(
            std::fs::read_to_string(r.file_path()).unwrap(),
            r.text,
            "{}",
            r.path
        );
        assert_eq!(
            DesignFile::load(r.file_path()).unwrap().machines,
            r.load().unwrap().machines
        );
    }
}

#[test]
fn inputs_carry_the_table_1_columns_the_loop_needs() {
    let exc = PAPER_EXCITATION.load().unwrap();
    let inputs = exc.inputs::<Excitation>().unwrap();
    assert_eq!(inputs[1].0, ExcitationParams::new(5.1, 3.0, 314.159, 7.96));
    assert_eq!(inputs[0].2.gamma2, vec![1.4, 1.4]);
    let sv = PAPER_STEAM_VALVE.load().unwrap();
    let inputs = sv.inputs::<SteamValve>().unwrap();
    assert_eq!(
        (inputs[0].0.t_m, inputs[0].0.k_e, inputs[0].0.r),
        (0.35, 1.0, 0.05)
    );
    assert_eq!(inputs[1].2.g_sin, vec![1.5, 1.5]);
}

#[test]
fn both_paper_designs_run() {
    for r in REFERENCES {
        let designed = r.load().unwrap().design().unwrap();
        assert_eq!(designed.controllers().len(), 2, "{}", r.path);
        assert!(designed.ops() > 0);
    }
}

#[test]
fn asking_for_the_other_loop_is_an_error() {
    let e = PAPER_EXCITATION
        .load()
        .unwrap()
        .inputs::<SteamValve>()
        .unwrap_err();
    assert_eq!(e.key(), Some("control_loop"));
    assert!(message(&e).contains("declares the excitation loop, not steam_valve"));
}

#[test]
fn per_machine_overrides_replace_the_shared_constants() {
    let f = edited(
        "[machines.printed]\np = [[0.8055",
        "[machines.design]\nepsilon = 15\nc = [0.2]\n\n[machines.printed]\np = [[0.8055",
    )
    .unwrap();
    assert_eq!(
        (f.machines[0].design.epsilon, f.machines[1].design.epsilon),
        (14.0, 15.0)
    );
    assert_eq!(f.machines[1].design.c, vec![0.2]);
    assert_eq!(f.machines[1].design.rho, 0.1);
}

#[test]
fn integers_are_accepted_where_numbers_are_expected() {
    assert_eq!(
        edited("h = 4.0", "h = 4").unwrap().machines[0].table1.h,
        Some(4.0)
    );
}

#[test]
fn an_unknown_key_names_the_key_and_its_line() {
    let e = edited("epsilon = 14.0", "epsilom = 14.0").unwrap_err();
    let line = 1 + PAPER_EXCITATION.text[..PAPER_EXCITATION.text.find("epsilon = 14.0").unwrap()]
        .matches('\n')
        .count();
    match &e {
        DesignFileError::UnknownKey {
            key,
            line: Some(l),
            expected,
            ..
        } => {
            assert_eq!((key.as_str(), *l), ("epsilom", line));
            assert!(expected.contains("`epsilon`"), "{expected}");
        }
        other => panic!("{other:?}"),
    }
    assert!(message(&e).contains(&format!(
        "{}:{line}: unknown key `epsilom`",
        PAPER_EXCITATION.path
    )));
    let e = edited("x_t = 0.129", "xt = 0.129").unwrap_err();
    assert_eq!(e.key(), Some("xt"));
}

#[test]
fn a_bound_of_another_loop_is_an_unknown_key() {
    let e = edited("gamma2 = [1.4, 1.4]", "gamma2 = [1.4, 1.4]\ng_sin = [1.0, 1.0]").unwrap_err();
    assert!(matches!(e, DesignFileError::UnknownKey { .. }), "{e:?}");
    assert_eq!(e.key(), Some("machines[0].bounds.g_sin"));
    assert!(message(&e).contains("not a bound coefficient of the excitation loop"));
}

#[test]
fn a_missing_machine_parameter_names_machine_and_column() {
    let e = edited("t_d0 = 7.96\n", "").unwrap_err();
    match &e {
        DesignFileError::MissingParameter {
            machine, column, key, ..
        } => {
            assert_eq!(
                (machine.as_str(), *column, key.as_str()),
                ("gen2", "t_d0", "machines[1].t_d0")
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(message(&e).contains("missing machine parameter `t_d0` of machine `gen2`"));
    // The steam-valve loop does not need T'd0 …
    assert!(edited_in(PAPER_STEAM_VALVE, "t_d0 = 7.96\n", "").is_ok());
    // … but it needs T_m.
    let e = edited_in(PAPER_STEAM_VALVE, "t_m = 0.35\n", "").unwrap_err();
    assert_eq!(e.key(), Some("machines[0].t_m"));
}

#[test]
fn a_missing_bound_or_design_constant_is_a_missing_key() {
    let e = edited("gamma2 = [1.4, 1.4]\n", "").unwrap_err();
    assert!(matches!(e, DesignFileError::MissingKey { .. }), "{e:?}");
    assert_eq!(e.key(), Some("machines[0].bounds.gamma2"));
    let e = edited("tau = 0.5\n", "").unwrap_err();
    assert_eq!(e.key(), Some("design.tau"));
    assert!(message(&e).contains("missing key `design.tau`"));
    let e = edited("omega0 = 314.159\n", "").unwrap_err();
    assert!(
        matches!(&e, DesignFileError::MissingKey { key, .. } if key == "omega0"),
        "{e:?}"
    );
}

#[test]
fn vectors_of_the_wrong_length_are_rejected() {
    let cases = [
        (
            "gamma1 = [0.7817, 0.7817]",
            "gamma1 = [0.7817, 0.7817, 0.1]",
            "machines[0].bounds.gamma1",
            2,
            3,
        ),
        ("c = [0.1]", "c = [0.1, 0.1]", "design.c", 1, 2),
        (
            "q = [[0.8, 0.0], [0.0, 0.8]]",
            "q = [[0.8, 0.0]]",
            "design.q",
            2,
            1,
        ),
        (
            "q = [[0.8, 0.0], [0.0, 0.8]]",
            "q = [[0.8], [0.0, 0.8]]",
            "design.q[0]",
            2,
            1,
        ),
        (
            "gains = [19.68, 20.60, -93.81]",
            "gains = [19.68, 20.60]",
            "machines[0].printed.gains",
            3,
            2,
        ),
    ];
    for (from, to, key, want, have) in cases {
        let e = edited(from, to).unwrap_err();
        match &e {
            DesignFileError::WrongLength {
                key: k,
                expected,
                got,
                ..
            } => {
                assert_eq!((k.as_str(), *expected, *got), (key, want, have), "{to}")
            }
            other => panic!("{to}: {other:?}"),
        }
        assert!(message(&e).contains("wrong length"));
    }
}

#[test]
fn negative_and_non_positive_values_are_rejected() {
    let cases = [
        ("h = 4.0", "h = -4.0", "machines[0].h"),
        ("d = 5.0", "d = -5.0", "machines[0].d"),
        (
            "gamma2 = [1.5, 1.5]",
            "gamma2 = [1.5, -1.5]",
            "machines[1].bounds.gamma2[1]",
        ),
        ("rho = 0.1", "rho = 0.0", "design.rho"),
        ("c = [0.1]", "c = [-0.1]", "design.c[0]"),
        ("omega0 = 314.159", "omega0 = -314.159", "omega0"),
        ("epsilon = 14.0", "epsilon = nan", "design.epsilon"),
    ];
    for (from, to, key) in cases {
        let e = edited(from, to).unwrap_err();
        assert!(matches!(e, DesignFileError::OutOfRange { .. }), "{to}: {e:?}");
        assert_eq!(e.key(), Some(key), "{to}");
        assert!(message(&e).contains("must be finite and"), "{e}");
    }
    // Zero damping is allowed.
    assert!(edited("d = 5.0", "d = 0.0").is_ok());
}

#[test]
fn an_unknown_loop_lists_the_known_ones() {
    let e = edited("control_loop = \"excitation\"", "control_loop = \"governor\"").unwrap_err();
    assert!(matches!(e, DesignFileError::UnknownLoop { .. }), "{e:?}");
    let m = message(&e);
    assert!(m.contains("`control_loop`: unknown loop \"governor\""), "{m}");
    assert!(m.contains("\"excitation\", \"steam_valve\""), "{m}");
}

#[test]
fn q_must_be_symmetric_positive_definite() {
    let e = edited("q = [[0.8, 0.0], [0.0, 0.8]]", "q = [[0.8, 0.0], [0.0, -0.8]]").unwrap_err();
    assert_eq!(e.key(), Some("design.q"));
    assert!(message(&e).contains("positive definite"), "{e}");
    let e = edited("q = [[0.8, 0.0], [0.0, 0.8]]", "q = [[0.8, 0.3], [0.0, 0.8]]").unwrap_err();
    assert!(message(&e).contains("symmetric"), "{e}");
}

#[test]
fn other_invalid_content() {
    let e = edited("name = \"gen2\"", "name = \"gen1\"").unwrap_err();
    assert_eq!(e.key(), Some("machines[1].name"));
    assert!(message(&e).contains("duplicate machine name"));
    let e = edited_in(
        PAPER_STEAM_VALVE,
        "p = [[0.8036",
        "gains = [1.0, 1.0, 1.0, 1.0]\np = [[0.8036",
    )
    .unwrap_err();
    assert_eq!(e.key(), Some("machines[0].printed.gains"));
    assert!(message(&e).contains("no constant gains"));
    let e = edited("omega0 = 314.159", "omega0 = \"fast\"").unwrap_err();
    assert!(matches!(e, DesignFileError::Syntax { .. }), "{e:?}");
    let e = edited("[design]", "[design").unwrap_err();
    assert!(matches!(e, DesignFileError::Syntax { .. }), "{e:?}");
    let e = DesignFile::load("/nonexistent/design.toml").unwrap_err();
    assert!(matches!(e, DesignFileError::Io { .. }) && e.to_string().starts_with("/nonexistent/design.toml"));
}

#[test]
fn the_synthesis_rejecting_a_file_is_a_design_error() {
    // A valid positive T'd0 whose chain gain 1/T'd0 overflows: the runtime rejects it.
    let e = edited("t_d0 = 6.9", "t_d0 = 1e-320")
        .unwrap()
        .design()
        .unwrap_err();
    assert!(matches!(e, DesignFileError::Design { .. }), "{e:?}");
    assert!(message(&e).contains("the design fails"), "{e}");
}

/// Nothing panics on a damaged file: drop each line of each reference in turn.
#[test]
fn no_damaged_file_panics() {
    for r in REFERENCES {
        let lines: Vec<&str> = r.text.lines().collect();
        for k in 0..lines.len() {
            let text = [&lines[..k], &lines[k + 1..]].concat().join("\n");
            if let Ok(f) = DesignFile::parse(&text, r.path) {
                let _ = f.design();
            }
        }
    }
}

/// `to_toml` is the inverse of `parse`: every shipped file, and one with a per-machine
/// override, comes back equal.
#[test]
fn written_files_parse_back_equal() {
    let mut files: Vec<DesignFile> = REFERENCES.iter().map(|r| r.load().unwrap()).collect();
    let mut edited = files[0].clone();
    edited.machines[1].design.epsilon = 15.5;
    edited.title = Some("a \"quoted\" title\\".into());
    files.push(edited);
    for file in files {
        let text = file.to_toml(&["written by a test".into()]);
        assert!(text.starts_with("# written by a test\n"), "{text}");
        let back = DesignFile::parse(&text, &file.source).unwrap();
        assert_eq!(back, file, "{text}");
    }
}

/// `method` and `own_susceptance`: a practical excitation design needs each machine's `B_ii`,
/// every other file refuses it (nothing would read it), an unknown method is named, and the
/// writer gives the file back.
#[test]
fn the_practical_method_needs_every_machines_own_susceptance_and_nothing_else_takes_one() {
    let practical = |text: &str| DesignFile::parse(text, PAPER_EXCITATION.path);
    let base = PAPER_EXCITATION.text.replacen(
        "\ncontrol_loop = \"excitation\"",
        "\ncontrol_loop = \"excitation\"\nmethod = \"practical\"",
        1,
    );
    let missing = message(&practical(&base).unwrap_err());
    assert!(
        missing.contains("machines[0].own_susceptance") && missing.contains("missing"),
        "{missing}"
    );
    let both = base
        .replacen(
            "\nname = \"gen1\"",
            "\nname = \"gen1\"\nown_susceptance = -2.5",
            1,
        )
        .replacen(
            "\nname = \"gen2\"",
            "\nname = \"gen2\"\nown_susceptance = -3.0",
            1,
        );
    let file = practical(&both).unwrap();
    assert_eq!(file.method, DesignMethod::Practical);
    let own: Vec<Option<f64>> = file.machines.iter().map(|m| m.own_susceptance).collect();
    assert_eq!(own, [Some(-2.5), Some(-3.0)]);
    assert_eq!(
        DesignFile::parse(&file.to_toml(&[]), PAPER_EXCITATION.path).unwrap(),
        file
    );
    let nan = message(&practical(&both.replacen("-2.5", "nan", 1)).unwrap_err());
    assert!(nan.contains("machines[0].own_susceptance"), "{nan}");
    let paper = message(&edited("name = \"gen1\"", "name = \"gen1\"\nown_susceptance = -2.5").unwrap_err());
    assert!(paper.contains("would never read it"), "{paper}");
    let unknown = message(
        &edited(
            "control_loop = \"excitation\"",
            "control_loop = \"excitation\"\nmethod = \"fast\"",
        )
        .unwrap_err(),
    );
    assert!(unknown.contains("unknown method `fast`"), "{unknown}");
    // The steam-valve loop has no own-speed term: a practical valve design takes none.
    let valve = PAPER_STEAM_VALVE.text.replacen(
        "\ncontrol_loop = \"steam_valve\"",
        "\ncontrol_loop = \"steam_valve\"\nmethod = \"practical\"",
        1,
    );
    assert_eq!(
        DesignFile::parse(&valve, PAPER_STEAM_VALVE.path).unwrap().method,
        DesignMethod::Practical
    );
}

/// `steam_valve_accel` (docs/theory.md §9): every machine needs its valve stage's `valve_lag`,
/// positive; a practical design also its `own_susceptance`; no other loop takes a valve lag;
/// the writer gives the file back, and the loop is named in the list of known loops.
#[test]
fn the_accelerating_power_valve_loop_needs_its_valve_lag_and_nothing_else_takes_one() {
    let reference = Reference {
        path: "data/design/npcc_practical_valve.toml",
        text: include_str!("../../../data/design/npcc_practical_valve.toml"),
    };
    let shipped = reference.load().unwrap();
    assert_eq!(shipped.control_loop, ControlLoop::SteamValveAccel);
    assert!(
        shipped
            .machines
            .iter()
            .all(|m| m.valve_lag.is_some_and(|t| t > 0.0))
    );
    assert!(shipped.machines.iter().all(|m| m.own_susceptance.is_some()));
    let text = shipped.to_toml(&[]);
    let parse = |text: &str| DesignFile::parse(text, reference.path).map_err(|e| e.to_string());
    assert_eq!(parse(&text).unwrap(), shipped);
    let lag_line = format!("valve_lag = {:?}\n", shipped.machines[0].valve_lag.unwrap());
    let missing = parse(&text.replacen(&lag_line, "", 1)).unwrap_err();
    assert!(
        missing.contains("machines[0].valve_lag") && missing.contains("missing"),
        "{missing}"
    );
    let zero = parse(&text.replacen(&lag_line, "valve_lag = 0.0\n", 1)).unwrap_err();
    assert!(
        zero.contains("machines[0].valve_lag") && zero.contains("> 0"),
        "{zero}"
    );
    let own = format!(
        "own_susceptance = {:?}\n",
        shipped.machines[0].own_susceptance.unwrap()
    );
    let no_own = parse(&text.replacen(&own, "", 1)).unwrap_err();
    assert!(no_own.contains("machines[0].own_susceptance"), "{no_own}");
    for reference in [PAPER_EXCITATION, PAPER_STEAM_VALVE] {
        let lag = message(
            &edited_in(reference, "name = \"gen1\"", "name = \"gen1\"\nvalve_lag = 0.1").unwrap_err(),
        );
        assert!(
            lag.contains("machines[0].valve_lag") && lag.contains("would never read it"),
            "{lag}"
        );
    }
    assert_eq!(
        loop_from_name("steam_valve_accel"),
        Some(ControlLoop::SteamValveAccel)
    );
    assert_eq!(loop_from_name("governor"), None);
    assert_eq!(
        loop_names(),
        "\"excitation\", \"steam_valve\" or \"steam_valve_accel\""
    );
    let unknown =
        message(&edited("control_loop = \"excitation\"", "control_loop = \"governor\"").unwrap_err());
    assert!(unknown.contains("steam_valve_accel"), "{unknown}");
}
