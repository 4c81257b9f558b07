//! Fuzzing the file loaders (issue 12): every shipped case, scenario, sweep and design file
//! (`data/cases`, `data/scenarios`, `data/sweeps`, `data/design`), mutated — a random TOML
//! value at any key (extreme and non-finite numbers, integers, strings, booleans, arrays,
//! tables), an existing number scaled by an extreme factor, a key removed, the text
//! truncated — is loaded as a user's file would be. The loader must return a typed error or
//! a valid result: never a panic, never a hang. What loads is taken one step further, where
//! that step is cheap: a case's steady state for each reading, a design file's design, a
//! sweep's heat-map axes drawn.
//!
//! The default case count keeps the test under a minute in release on two cores; for a
//! longer run: `PROPTEST_CASES=20000 cargo test --release --test test_loader_fuzz`.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use pgdsl_suite::plot::{HeatMap, HeatPanel, HeatScale, write_heat_map};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use systems::analysis::{Sweep, prepare};
use systems::cases::Case;
use systems::design_file::DesignFile;
use toml::{Table, Value};

/// Cases per file kind unless `PROPTEST_CASES` says otherwise (about 15 s for all three
/// kinds in release on two cores).
const DEFAULT_CASES: u32 = 10_000;
/// The longest one load may take: the slowest shipped file (an imported network with its
/// power flow) loads in well under a second in release; a loader that loops hits this.
const LOAD_LIMIT: Duration = Duration::from_secs(20);

/// Larger grids (a mutated `points = 10000`) are loaded but not drawn: drawing 10⁸
/// rectangles is slow, not wrong.
const MAX_DRAWN_CELLS: usize = 10_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Case,
    Sweep,
    Design,
}

/// One step of a path into a TOML document.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// A shipped file, parsed, with the path of every value in it (tables and arrays too).
struct Shipped {
    path: PathBuf,
    kind: Kind,
    table: Table,
    paths: Vec<Vec<Step>>,
}

#[derive(Debug, Clone)]
enum Mutation {
    /// The value at path `k` (modulo the count) replaced.
    Replace(usize, Value),
    /// The number at path `k` multiplied (other values left alone).
    Scale(usize, f64),
    /// The value at path `k` replaced by one of its own type: a float by `f`, an integer by
    /// `i`, a string by `text` (so that most mutations get past the parser to the checks).
    SameType(usize, f64, i64, String),
    Remove(usize),
}

fn shipped() -> Vec<Shipped> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let mut files = Vec::new();
    for (dir, kind) in [
        ("cases", Kind::Case),
        ("scenarios", Kind::Case),
        ("sweeps", Kind::Sweep),
        ("design", Kind::Design),
    ] {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        entries.sort();
        for path in entries {
            let text = std::fs::read_to_string(&path).unwrap();
            let table: Table = toml::from_str(&text).unwrap();
            let mut paths = Vec::new();
            collect(&Value::Table(table.clone()), &mut Vec::new(), &mut paths);
            files.push(Shipped {
                path,
                kind,
                table,
                paths,
            });
        }
    }
    files
}

fn collect(v: &Value, at: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    if !at.is_empty() {
        out.push(at.clone());
    }
    match v {
        Value::Table(t) => {
            for (k, child) in t {
                at.push(Step::Key(k.clone()));
                collect(child, at, out);
                at.pop();
            }
        }
        Value::Array(a) => {
            for (i, child) in a.iter().enumerate() {
                at.push(Step::Index(i));
                collect(child, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

/// The parent container of `path` and the last step.
fn parent<'a>(root: &'a mut Value, path: &'a [Step]) -> Option<(&'a mut Value, &'a Step)> {
    let (last, init) = path.split_last()?;
    let mut v = root;
    for step in init {
        v = match (step, v) {
            (Step::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Step::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some((v, last))
}

fn apply(root: &mut Value, path: &[Step], m: &Mutation) {
    let Some((container, last)) = parent(root, path) else {
        return;
    };
    let slot = match (last, &mut *container) {
        (Step::Key(k), Value::Table(t)) => {
            if matches!(m, Mutation::Remove(_)) {
                t.remove(k);
                return;
            }
            t.get_mut(k)
        }
        (Step::Index(i), Value::Array(a)) => {
            if matches!(m, Mutation::Remove(_)) {
                if *i < a.len() {
                    a.remove(*i);
                }
                return;
            }
            a.get_mut(*i)
        }
        _ => None,
    };
    let Some(slot) = slot else { return };
    match m {
        Mutation::Replace(_, v) => *slot = v.clone(),
        Mutation::Scale(_, f) => match slot {
            Value::Float(x) => *x *= f,
            Value::Integer(i) => *slot = Value::Float(*i as f64 * f),
            _ => {}
        },
        Mutation::SameType(_, f, i, text) => match slot {
            Value::Float(x) => *x = *f,
            Value::Integer(x) => *x = *i,
            Value::String(x) => *x = text.clone(),
            _ => {}
        },
        Mutation::Remove(_) => {}
    }
}

fn extreme_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![
            0.0,
            -0.0,
            -1.0,
            1e308,
            -1e308,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            1e-300,
            1e300,
            1e6,
            1e-7,
            360.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ]),
        -10.0..10.0f64,
        any::<f64>(),
    ]
}

/// Strings a loader looks up: the names it knows (so that a mutation gets past the first
/// check), and hostile ones.
fn string() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "",
            "../escaped",
            "/",
            ".",
            "single",
            "double",
            "derived",
            "open_loop",
            "droop",
            "printed94",
            "stable",
            "cct",
            "lambda",
            "duration",
            "p_m_scale",
            "v_t",
            "x_scale",
            "epsilon",
            "q",
            "excitation",
            "steam_valve",
            "dop853",
            "keep_time",
            "sampled",
            "gen1",
            "gen2",
            "bus1",
            "inf",
            "line1",
            "é∞\u{0}",
        ])
        .prop_map(String::from),
        "[a-z0-9_.]{0,12}",
    ]
}

fn integer() -> impl Strategy<Value = i64> {
    prop_oneof![
        prop::sample::select(vec![
            0i64,
            -1,
            1,
            2,
            3,
            10_000,
            10_001,
            i64::MAX,
            i64::MIN,
            u32::MAX as i64 + 1
        ]),
        any::<i64>(),
    ]
}

fn value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        4 => extreme_f64().prop_map(Value::Float),
        2 => integer().prop_map(Value::Integer),
        1 => any::<bool>().prop_map(Value::Boolean),
        2 => string().prop_map(Value::String),
    ];
    leaf.prop_recursive(2, 12, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::btree_map(string(), inner, 0..3)
                .prop_map(|m| Value::Table(m.into_iter().collect())),
        ]
    })
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        6 => (any::<usize>(), extreme_f64(), integer(), string())
            .prop_map(|(k, f, i, t)| Mutation::SameType(k, f, i, t)),
        3 => (any::<usize>(), extreme_f64()).prop_map(|(k, f)| Mutation::Scale(k, f)),
        2 => (any::<usize>(), value()).prop_map(|(k, v)| Mutation::Replace(k, v)),
        1 => any::<usize>().prop_map(Mutation::Remove),
    ]
}

/// The text of one mutated file: up to three mutations, then (sometimes) a truncation at a
/// fraction of its length.
fn mutated(file: &Shipped, mutations: &[Mutation], cut: Option<f64>) -> Option<String> {
    let mut root = Value::Table(file.table.clone());
    for m in mutations {
        let k = match m {
            Mutation::Replace(k, _)
            | Mutation::Scale(k, _)
            | Mutation::SameType(k, ..)
            | Mutation::Remove(k) => *k,
        };
        let path = &file.paths[k % file.paths.len()];
        apply(&mut root, path, m);
    }
    let Value::Table(t) = root else { return None };
    // A value TOML cannot write (none known) is skipped, not a failure of the loader.
    let mut text = toml::to_string(&t).ok()?;
    if let Some(f) = cut {
        let mut at = ((text.len() as f64) * f) as usize;
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        text.truncate(at);
    }
    Some(text)
}

/// What became of one mutated file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    /// Not TOML, or not of the schema's types: the parser's error.
    Unparsed,
    /// Rejected by the loader's checks, with a typed error naming the key.
    Rejected,
    Loaded,
}

/// Loads `text` as `file` would be loaded (relative paths from its own directory), and takes
/// a valid result one cheap step further.
fn load(file: &Shipped, text: &str, scratch: &Path) -> Outcome {
    let parses = |e: &dyn std::fmt::Display| {
        let m = e.to_string();
        // The TOML parser's errors quote the offending line (`  |`); the loaders' do not.
        if m.contains("\n  |") || m.contains("\n   |") || m.contains("TOML parse error") {
            Outcome::Unparsed
        } else {
            Outcome::Rejected
        }
    };
    match file.kind {
        Kind::Case => match Case::parse(text, &file.path) {
            Ok(case) => {
                for &reading in &case.readings {
                    let _ = prepare(&case, reading);
                }
                Outcome::Loaded
            }
            Err(e) => parses(&e),
        },
        Kind::Design => match DesignFile::parse(text, &file.path) {
            Ok(design) => {
                let _ = design.design();
                Outcome::Loaded
            }
            Err(e) => parses(&e),
        },
        Kind::Sweep => match Sweep::parse(text, &file.path) {
            Err(e) => parses(&e),
            Ok(sweep) => {
                // The heat map of the sweep's axes: where issue 12 found a hang.
                let cells = sweep.x.values.len() * sweep.y.values.len();
                if cells > MAX_DRAWN_CELLS {
                    return Outcome::Loaded;
                }
                let map = HeatMap {
                    title: sweep.title.clone(),
                    x_label: sweep.x.label.clone(),
                    y_label: sweep.y.label.clone(),
                    x: &sweep.x.values,
                    y: &sweep.y.values,
                    scale: HeatScale::Verdict,
                    panels: vec![HeatPanel {
                        title: "fuzz".into(),
                        values: (0..cells).map(|k| Some((k % 2) as f64)).collect(),
                    }],
                };
                // A drawing error is typed; only a panic or a hang fails.
                let _ = write_heat_map(&map, &scratch.join("fuzz.png"));
                Outcome::Loaded
            }
        },
    }
}

fn fuzz(kind: Kind) {
    let files: Vec<Shipped> = shipped().into_iter().filter(|f| f.kind == kind).collect();
    assert!(!files.is_empty());
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fuzz_{kind:?}"));
    std::fs::create_dir_all(&scratch).unwrap();
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(DEFAULT_CASES);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let strategy = (
        0..files.len(),
        prop::collection::vec(mutation(), 1..=3),
        prop::option::weighted(0.15, 0.0..1.0f64),
    );
    let tally = std::sync::Mutex::new([0usize; 3]);
    TestRunner::new(config)
        .run(&strategy, |(f, mutations, cut)| {
            let file = &files[f];
            let Some(text) = mutated(file, &mutations, cut) else {
                return Ok(());
            };
            let started = Instant::now();
            let outcome = load(file, &text, &scratch);
            let took = started.elapsed();
            tally.lock().unwrap()[outcome as usize] += 1;
            prop_assert!(
                took < LOAD_LIMIT,
                "{} took {took:?} to load:\n{text}",
                file.path.display()
            );
            Ok(())
        })
        .unwrap();
    // Not a fuzzer that only ever feeds the TOML parser: the mutations reach the loaders'
    // checks and, for some, a valid file (the tally includes shrinking runs, if any).
    let [unparsed, rejected, loaded] = *tally.lock().unwrap();
    eprintln!("{kind:?}: {unparsed} unparsed, {rejected} rejected by the checks, {loaded} loaded");
    if cases >= 100 {
        assert!(
            rejected >= cases as usize / 10,
            "{rejected} of {cases} reached the checks"
        );
        assert!(loaded >= 1, "none of {cases} loaded");
    }
}

#[test]
fn mutated_case_and_scenario_files_load_or_fail_cleanly() {
    fuzz(Kind::Case);
}

#[test]
fn mutated_sweep_files_load_or_fail_cleanly() {
    fuzz(Kind::Sweep);
}

#[test]
fn mutated_design_files_load_or_fail_cleanly() {
    fuzz(Kind::Design);
}

/// The mutations reach every kind of value: a guard against a fuzzer that only ever replaces
/// the first key (and so cannot fail).
#[test]
fn every_shipped_file_has_paths_to_mutate() {
    for f in shipped() {
        assert!(
            f.paths.len() >= 5,
            "{}: {} paths",
            f.path.display(),
            f.paths.len()
        );
        let numbers = f
            .paths
            .iter()
            .filter(|p| {
                let mut root = Value::Table(f.table.clone());
                matches!(
                    parent(&mut root, p).map(|(c, last)| match (last, c) {
                        (Step::Key(k), Value::Table(t)) => t.get(k).cloned(),
                        (Step::Index(i), Value::Array(a)) => a.get(*i).cloned(),
                        _ => None,
                    }),
                    Some(Some(Value::Float(_) | Value::Integer(_)))
                )
            })
            .count();
        assert!(numbers >= 1, "{}: no number to mutate", f.path.display());
    }
}
