//! Contingency screening (`systems::analysis::screen`, `pgdsl screen`, `pgdsl merge`): the
//! contingency list and the rows that cannot be studied, identical results for any number of
//! threads, and shards that merge into exactly one run — the library's rows equal, and the
//! files `pgdsl merge` writes equal those of one `pgdsl screen`, byte for byte — and merges
//! that refuse, naming the missing or duplicate indices or the differing option.

use std::path::{Path, PathBuf};

use systems::analysis::screen::{End, MergeError, Outcome, Shard, ShardSpec, Status, merge};
use systems::analysis::{Screen, ScreenError, ScreenOptions};
use systems::cases::Case;

mod common;
use common::cli::{ok, pgdsl, s, scratch};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn screen(path: &str, lines: Option<&str>) -> Screen {
    let case = Case::load(root().join(path)).expect("the scenario loads");
    Screen::new(case, ScreenOptions::default(), lines).expect("the screening sets up")
}

fn shards(s: &Screen, n: usize) -> Vec<(String, Shard)> {
    (1..=n)
        .map(|k| {
            let spec = ShardSpec { k, n };
            (format!("shard {k}/{n}"), s.shard(spec, Some(1), &|| {}).unwrap())
        })
        .collect()
}

#[test]
fn case2_lists_both_ends_of_every_line_and_says_why_a_row_is_not_studied() {
    let s = screen("data/cases/case2.toml", None);
    let list: Vec<(&str, End, &str)> = s
        .contingencies
        .iter()
        .map(|c| (c.line.as_str(), c.end, c.bus.as_str()))
        .collect();
    assert_eq!(
        list,
        [
            ("1-2", End::From, "1"),
            ("1-2", End::To, "2"),
            ("1-3", End::From, "1"),
            ("1-3", End::To, "inf"),
            ("2-3", End::From, "2"),
            ("2-3", End::To, "inf"),
        ]
    );
    let one = s.run(Some(1), &|| {}).unwrap();
    let two = s.run(Some(2), &|| {}).unwrap();
    assert_eq!(one, two, "the rows do not depend on the number of threads");
    let indices: Vec<usize> = one.rows.iter().map(|r| r.contingency.index).collect();
    assert_eq!(indices, [0, 1, 2, 3, 4, 5], "rows in list order");
    for k in [3, 5] {
        assert_eq!(one.rows[k].outcome, Outcome::InfiniteBus, "row {k}");
        assert!(
            one.rows[k].note().contains("infinite bus"),
            "{}",
            one.rows[k].note()
        );
    }
    // Every studied row has one result per controller of the scenario, in its order.
    for k in [0, 1, 2, 4] {
        let Outcome::Studied { controllers } = &one.rows[k].outcome else {
            panic!("row {k} not studied: {:?}", one.rows[k].outcome);
        };
        let names: Vec<&str> = controllers.iter().map(|c| c.controller.as_str()).collect();
        assert_eq!(names, ["derived", "printed94", "open_loop"]);
        assert!(controllers[0].status == Status::Found, "row {k}: {controllers:?}");
    }
    // Field forcing: where both have a CCT, the derived law's is the longer.
    let m = one.margin(&one.rows[0]).expect("both found on 1-2");
    assert!(m > 0.0, "margin {m}");
}

/// Beside each CCT, the run at the scenario's own fault duration: the same metrics a
/// `simulate` of that contingency gives, and a comparison that counts them row by row.
#[test]
fn each_contingency_is_also_run_at_the_scenario_s_own_fault_duration() {
    use systems::analysis::{prepare, simulate_case};
    use systems::cases::{ControllerKind, LineReading};
    let s = screen("data/cases/case2.toml", None);
    let done = s.run(Some(2), &|| {}).unwrap();
    let mut settles_no_later = 0;
    let mut pairs = 0;
    for row in &done.rows {
        let Outcome::Studied { controllers } = &row.outcome else {
            continue;
        };
        let case = s.contingency_case(&row.contingency);
        let prepared = prepare(&case, LineReading::Single).unwrap();
        let design = systems::analysis::design(&case, &case.controller.run).unwrap();
        for c in controllers {
            let kind = *ControllerKind::ALL
                .iter()
                .find(|k| k.name() == c.controller)
                .unwrap();
            let m = simulate_case(&case, &prepared, kind, design.as_ref(), true)
                .unwrap()
                .metrics;
            let at = c.at_scenario.expect("every search that ran has its run");
            assert_eq!((at.stable, at.settled), (m.stable, m.settled), "{row:?}");
            assert_eq!(at.settling_time, m.settling_time.filter(|_| m.settled));
        }
        let (a, b) = (
            controllers[0].at_scenario.unwrap(),
            controllers[1].at_scenario.unwrap(),
        );
        pairs += 1;
        settles_no_later += usize::from(a.settling_or_infinity() <= b.settling_or_infinity());
    }
    let lines = done.comparison();
    assert_eq!(lines.len(), 5, "{lines:?}");
    for (line, name) in lines.iter().zip(["derived", "printed94", "open_loop"]) {
        assert!(line.starts_with(&format!("{name}: median CCT ")), "{line}");
    }
    assert!(
        lines[3].starts_with("derived against printed94: CCT at least as long on ")
            && lines[3].ends_with(&format!("settles no later on {settles_no_later} of {pairs}")),
        "{}",
        lines[3]
    );
}

#[test]
fn tripping_a_step_up_transformer_islands_its_generator_and_is_not_simulated() {
    let s = screen("data/scenarios/kundur_full.toml", None);
    let one = s.run(Some(1), &|| {}).unwrap();
    let islanding: Vec<(&str, &[String])> = one
        .rows
        .iter()
        .filter_map(|r| match &r.outcome {
            Outcome::Islanding(i) => Some((r.contingency.line.as_str(), i.machines.as_slice())),
            _ => None,
        })
        .collect();
    assert!(!islanding.is_empty(), "{}", one.summary());
    for (line, machines) in &islanding {
        assert_eq!(machines.len(), 1, "{line} cuts off {machines:?}");
    }
    // One thread or two, one run or three shards: the same rows.
    assert_eq!(one, s.run(Some(2), &|| {}).unwrap());
    assert_eq!(merge(shards(&s, 3)).unwrap(), one);
}

#[test]
fn merges_refuse_missing_duplicate_and_foreign_shards() {
    let s = screen("data/cases/case2.toml", Some("1-*"));
    assert_eq!(s.contingencies.len(), 4);
    let mut parts = shards(&s, 3);
    assert_eq!(merge(parts.clone()).unwrap(), s.run(Some(1), &|| {}).unwrap());
    // Shard 2/3 twice, shard 3/3 left out: index 2 is missing, 1 covered twice.
    parts[2] = parts[1].clone();
    parts[2].0 = "again 2/3".into();
    let e = merge(parts.clone()).unwrap_err();
    assert_eq!(
        e,
        MergeError::Coverage {
            total: 4,
            missing: vec![2],
            duplicate: vec![(1, vec!["shard 2/3".into(), "again 2/3".into()])],
        }
    );
    let text = e.to_string();
    assert!(
        text.contains("missing 1 index(es): 2") && text.contains("1 in shard 2/3, again 2/3"),
        "{text}"
    );
    // A shard of a screening with other options.
    let finer = Screen::new(
        s.case.clone(),
        ScreenOptions {
            tolerance: 1e-4,
            ..ScreenOptions::default()
        },
        Some("1-*"),
    )
    .unwrap();
    let mut parts = shards(&s, 2);
    parts[1] = (
        "finer".into(),
        finer.shard(ShardSpec { k: 2, n: 2 }, Some(1), &|| {}).unwrap(),
    );
    let e = merge(parts).unwrap_err();
    assert!(matches!(e, MergeError::Mismatch { field: "options", .. }), "{e}");
    assert!(
        e.to_string().starts_with("finer: a shard of another screening"),
        "{e}"
    );
    assert_eq!(merge(Vec::new()).unwrap_err(), MergeError::NoShards);
}

#[test]
fn a_selection_that_matches_no_circuit_names_the_pattern() {
    let case = Case::load(root().join("data/cases/case2.toml")).unwrap();
    let e = Screen::new(case, ScreenOptions::default(), Some("1-2,4-*")).unwrap_err();
    assert!(
        matches!(&e, ScreenError::Lines { pattern, .. } if pattern == "4-*"),
        "{e}"
    );
    let text = e.to_string();
    assert!(
        text.contains("case2.toml") && text.contains("`4-*` matches no circuit"),
        "{text}"
    );
}

fn same_files(a: &Path, b: &Path) {
    for name in ["screen.csv", "screen.json", "screen.png"] {
        let (x, y) = (
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
        );
        assert!(
            x == y,
            "{name} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// Runs `scenario` whole on one and on two threads and in three shards merged (in reverse
/// order), checks that all three write the same files and the same table, and returns the
/// table and the shard files.
fn one_run_equals_merged_shards(name: &str, scenario: &str) -> (String, Vec<PathBuf>) {
    let dir = scratch("screen", name);
    let (one, two, parts, merged) = (
        dir.join("one"),
        dir.join("two"),
        dir.join("parts"),
        dir.join("merged"),
    );
    let table = ok(&["screen", scenario, "--threads", "1", "--json", "--out", s(&one)]);
    ok(&["screen", scenario, "--threads", "2", "--json", "--out", s(&two)]);
    same_files(&one, &two);
    let mut files = Vec::new();
    for k in 1..=3 {
        let shard = format!("{k}/3");
        ok(&[
            "screen",
            scenario,
            "--shard",
            &shard,
            "--threads",
            "1",
            "--out",
            s(&parts),
        ]);
        files.push(parts.join(format!("shard-{k}-of-3.json")));
    }
    files.reverse();
    let mut args = vec!["merge", "--json", "--out", s(&merged)];
    args.extend(files.iter().map(|f| s(f)));
    let merged_table = ok(&args);
    same_files(&one, &merged);
    // The ranked table is the same too (only the last lines, where to and how, differ).
    let body = |t: &str| {
        t.lines()
            .take_while(|l| !l.contains(" contingencies: "))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(body(&table), body(&merged_table));
    (table, files)
}

#[test]
fn merged_shards_write_exactly_the_files_of_one_run_for_any_thread_count() {
    let (table, files) = one_run_equals_merged_shards("case2", "data/cases/case2.toml");
    assert!(
        table.contains("6 contingencies: 4 studied, 0 islanding, 2 at an infinite bus"),
        "{table}"
    );
    // Two shards of three (3/3 and 2/3): the error names the missing indices, exits non-zero.
    let o = pgdsl(&[
        "merge",
        "--out",
        s(&scratch("screen", "bad")),
        s(&files[0]),
        s(&files[1]),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("do not cover the 6 contingencies exactly once: missing 2 index(es): 0, 3"),
        "{err}"
    );
}

#[test]
fn an_imported_network_merges_byte_for_byte_too() {
    let (table, _) = one_run_equals_merged_shards("kundur", "data/scenarios/kundur_full.toml");
    assert!(table.contains("islanding: tripping"), "{table}");
}

#[test]
fn bad_shard_specs_and_files_are_usage_errors() {
    let dir = scratch("screen", "errors");
    for (spec, want) in [
        ("0/3", "K counts from 1"),
        ("4/3", "must lie in 1..=3"),
        ("3", "expected K/N"),
    ] {
        let o = pgdsl(&[
            "screen",
            "data/cases/case2.toml",
            "--shard",
            spec,
            "--out",
            s(&dir),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(want), "--shard {spec}: {err}");
    }
    let not_a_shard = dir.join("not_a_shard.json");
    std::fs::write(&not_a_shard, "{\"rows\": []}").unwrap();
    let o = pgdsl(&["merge", s(&not_a_shard), "--out", s(&dir)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("not a shard file"), "{err}");
}

/// An interrupt stops a screening before its next contingency: requested once the first
/// is done (from the progress hook, as the Python bindings' Ctrl-C does), the run returns
/// `Interrupted` with the count done instead of a partial result; never requested, it
/// changes nothing.
#[test]
fn an_interrupt_stops_a_screening_between_contingencies() {
    use systems::analysis::{AnalysisError, Interrupt};
    let s = screen("data/scenarios/ieee39.toml", Some("16-17,2-3,15-16"));
    let interrupt = Interrupt::new();
    let result = s.run_until(Some(1), &|| interrupt.request(), &interrupt);
    match result {
        Err(AnalysisError::Interrupted { done, total, unit }) => {
            assert_eq!((done, total, unit), (1, 6, "contingencies"));
        }
        other => panic!("expected an interrupted screening, got {other:?}"),
    }
    let whole = s.run_until(Some(1), &|| {}, &Interrupt::new()).unwrap();
    assert_eq!(whole, s.run(Some(1), &|| {}).unwrap());
}

/// A scenario's fingerprint is of the text it was read from: the same text read from a
/// file or given in memory (e.g. built from a Python dict) fingerprints alike, and another
/// text differently.
#[test]
fn a_screening_fingerprints_the_scenario_text_it_read() {
    let path = root().join("data/scenarios/ieee39.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let from_file = screen("data/scenarios/ieee39.toml", None);
    let in_memory = Case::parse(&text, &path).unwrap();
    let in_memory = Screen::new(in_memory, ScreenOptions::default(), None).unwrap();
    assert_eq!(in_memory.identity().fingerprint, from_file.identity().fingerprint);
    let edited = Case::parse(&text.replace("horizon = 10.0", "horizon = 10.5"), &path).unwrap();
    let edited = Screen::new(edited, ScreenOptions::default(), None).unwrap();
    assert_ne!(edited.identity().fingerprint, from_file.identity().fingerprint);
}
