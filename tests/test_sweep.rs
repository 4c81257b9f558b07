//! Parameter sweeps (`systems::analysis::sweep`): identical results with one and two threads,
//! a stable region whose boundary is the CCT of the same scenario, failed cells recorded
//! instead of aborting the sweep, the CSV, and sweep-file errors that name the file and key.

use std::path::{Path, PathBuf};

use systems::analysis::{AnalysisError, CctOptions, CellOutcome, Metric, Sweep, case_cct, prepare};
use systems::cases::{Case, ControllerKind, LineReading};

/// A sweep file "written" in `data/sweeps/`, so its relative scenario paths resolve there.
fn sweep_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/sweeps/test.toml")
}

fn parse(text: &str) -> Result<Sweep, AnalysisError> {
    Sweep::parse(text, &sweep_path())
}

const CASE1_LAMBDA_DURATION: &str = r#"
scenario = "../cases/case1.toml"
metric = "stable"
controllers = ["derived", "open_loop"]
[x]
parameter = "lambda"
values = [0.1, 0.5, 0.9]
[y]
parameter = "duration"
values = [0.05, 0.15, 0.3]
"#;

const CASE3_CCT: &str = r#"
scenario = "../cases/case3.toml"
metric = "cct"
readings = ["single"]
[x]
parameter = "lambda"
values = [0.2, 0.7]
[y]
parameter = "p_m_scale"
values = [0.8, 1.0]
[cct]
tol = 2e-3
"#;

/// Every cell is a pure function of the sweep definition and the cells are collected in grid
/// order, so the thread count cannot change a single bit of the result.
#[test]
fn results_are_identical_with_one_and_two_threads() {
    for text in [CASE1_LAMBDA_DURATION, CASE3_CCT] {
        let sweep = parse(text).unwrap();
        let one = sweep.run(Some(1), &|| {}).unwrap();
        let two = sweep.run(Some(2), &|| {}).unwrap();
        assert_eq!(one.cells.len(), sweep.len());
        assert_eq!(one, two, "{}: 1 and 2 threads differ", sweep.name);
        let mut csv1 = Vec::new();
        let mut csv2 = Vec::new();
        one.write_csv(&mut csv1).unwrap();
        two.write_csv(&mut csv2).unwrap();
        assert_eq!(csv1, csv2);
        // Grid order: reading, controller, y, x.
        let order: Vec<(usize, usize)> = one
            .cells
            .iter()
            .take(sweep.x.values.len() + 1)
            .map(|c| (c.iy, c.ix))
            .collect();
        assert_eq!(order[..2], [(0, 0), (0, 1)]);
        assert!(
            one.cells
                .iter()
                .all(|c| !matches!(c.outcome, CellOutcome::Failed { .. }))
        );
    }
}

/// The stable region over the fault duration ends at the CCT of the same scenario: every
/// duration below the CCT bracket is stable, every one above it unstable (the classical
/// machine is monotonic: a longer fault only adds accelerating area).
#[test]
fn the_stable_region_ends_at_the_cct() {
    let text = r#"
scenario = "../scenarios/smib_classical.toml"
metric = "stable"
[x]
parameter = "duration"
range = [0.0, 0.4]
points = 17
[y]
parameter = "p_m_scale"
values = [0.8, 1.0, 1.2]
"#;
    let sweep = parse(text).unwrap();
    let result = sweep.run(None, &|| {}).unwrap();
    let case =
        Case::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenarios/smib_classical.toml")).unwrap();
    for (iy, &scale) in sweep.y.values.iter().enumerate() {
        let mut scaled = case.clone();
        scaled.setpoints.iter_mut().for_each(|s| s.p_m *= scale);
        let p = prepare(&scaled, LineReading::Single).unwrap();
        let cct = case_cct(
            &scaled,
            &p,
            ControllerKind::OpenLoop,
            None,
            &CctOptions::default(),
        )
        .unwrap();
        // Unstable without fault: the line outage alone loses synchronism (no damping).
        let (lo, hi) = (cct.cct.unwrap_or(-1.0), cct.unstable_from.unwrap());
        let row: Vec<(f64, bool)> = result
            .cells
            .iter()
            .filter(|c| c.iy == iy)
            .map(|c| match c.outcome {
                CellOutcome::Stable { stable, .. } => (c.x, stable),
                _ => panic!("{:?}", c.outcome),
            })
            .collect();
        let stable: Vec<String> = row
            .iter()
            .filter(|r| r.1)
            .map(|r| format!("{:.3}", r.0))
            .collect();
        println!(
            "P_m × {scale}: CCT {:?} [{lo:.4}, {hi:.4}] s; stable durations [{}]",
            cct.status,
            stable.join(", ")
        );
        for (d, stable) in row {
            if d <= lo {
                assert!(stable, "P_m × {scale}: duration {d} below the CCT {lo}");
            } else if d >= hi {
                assert!(!stable, "P_m × {scale}: duration {d} above the CCT {hi}");
            }
        }
    }
}

/// A loading with no steady state fails its cells, names the scenario file and the key, and
/// leaves the rest of the grid computed.
#[test]
fn infeasible_cells_are_recorded_not_fatal() {
    let text = r#"
scenario = "../scenarios/smib_classical.toml"
metric = "cct"
[x]
parameter = "lambda"
values = [0.5]
[y]
parameter = "p_m_scale"
values = [1.0, 4.0]
"#;
    let result = parse(text).unwrap().run(Some(2), &|| {}).unwrap();
    assert!(matches!(result.cells[0].outcome, CellOutcome::Cct(_)));
    let CellOutcome::Failed { problem } = &result.cells[1].outcome else {
        panic!("P_m × 4 has no steady state: {:?}", result.cells[1].outcome)
    };
    println!("{problem}");
    assert!(
        problem.contains("smib_classical.toml") && problem.contains("`machines`"),
        "{problem}"
    );
    assert!(problem.contains("infeasible initialization"), "{problem}");
    let mut csv = Vec::new();
    result.write_csv(&mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "reading,controller,lambda,p_m_scale,status,stable,lost_t_s,cct_s,unstable_from_s,non_monotonic,runs,problem"
    );
    assert_eq!(lines.len(), 3);
    assert!(
        lines[1].starts_with("single,open_loop,0.5,1,found,"),
        "{}",
        lines[1]
    );
    assert!(
        lines[2].starts_with("single,open_loop,0.5,4,failed,"),
        "{}",
        lines[2]
    );
}

/// A design-constant axis reaches the derived law only; the open loop's cells are the same
/// for every value.
#[test]
fn a_design_constant_axis_only_moves_the_derived_law() {
    let text = r#"
scenario = "../cases/case2.toml"
metric = "stable"
readings = ["single"]
controllers = ["derived", "open_loop"]
[x]
parameter = "epsilon"
values = [5.0, 14.0]
[y]
parameter = "duration"
values = [0.34, 0.36]
"#;
    let sweep = parse(text).unwrap();
    assert_eq!(sweep.metric, Metric::Stable);
    let r = sweep.run(Some(2), &|| {}).unwrap();
    assert!(
        r.cells
            .iter()
            .all(|c| !matches!(c.outcome, CellOutcome::Failed { .. })),
        "{:?}",
        r.cells
    );
    let open: Vec<_> = r
        .cells
        .iter()
        .filter(|c| c.controller == ControllerKind::OpenLoop)
        .collect();
    for pair in open.chunks(2) {
        assert_eq!(
            pair[0].outcome, pair[1].outcome,
            "ε does not act on the open loop"
        );
    }
}

fn rejected(text: &str, key: &str, words: &str) {
    let err = parse(text).unwrap_err();
    let msg = err.to_string();
    assert!(msg.starts_with(&sweep_path().display().to_string()), "{msg}");
    assert!(msg.contains(&format!("`{key}`")), "{key}: {msg}");
    assert!(msg.contains(words), "{msg}");
}

#[test]
fn sweep_file_errors_name_the_file_and_the_key() {
    let base = CASE1_LAMBDA_DURATION;
    rejected(
        &base.replace("\"lambda\"", "\"lamda\""),
        "x.parameter",
        "unknown parameter \"lamda\"",
    );
    rejected(
        &base.replace("metric = \"stable\"", "metric = \"cct\""),
        "y.parameter",
        "the CCT is itself a duration",
    );
    rejected(
        &base.replace("values = [0.1, 0.5, 0.9]", "values = [0.1, 1.5]"),
        "x.values",
        "in [0, 1]",
    );
    rejected(
        &base.replace("values = [0.1, 0.5, 0.9]", "range = [0.1, 0.9]"),
        "x",
        "`points = N`",
    );
    rejected(
        &base.replace("\"duration\"", "\"lambda\""),
        "y.parameter",
        "the same parameter",
    );
    rejected(
        &base.replace("\"derived\", \"open_loop\"", "\"droop\""),
        "controllers[0]",
        "steam valve",
    );
    rejected(
        &base
            .replace("\"derived\", \"open_loop\"", "\"open_loop\"")
            .replace("\"duration\"", "\"epsilon\""),
        "y.parameter",
        "add \"derived\"",
    );
    rejected(
        &base.replace("case1.toml", "case9.toml"),
        "scenario",
        "does not exist",
    );
    rejected(
        &format!("{base}[cct]\ntol = -1.0\n"),
        "cct.tol",
        "must be positive",
    );
    rejected(
        &base.replace(
            "parameter = \"lambda\"",
            "parameter = \"p_m_scale\"\nmachine = \"gen7\"",
        ),
        "x.machine",
        "`gen7`",
    );
    let msg = parse(&format!("{base}threads = 2\n")).unwrap_err().to_string();
    assert!(msg.contains("unknown field `threads`"), "{msg}");
}
