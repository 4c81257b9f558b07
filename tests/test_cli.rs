//! Smoke tests of the `pgdsl` binary: every subcommand on shipped files, the files it writes,
//! its JSON, and its errors (non-zero exit, the file and key named, no panic).

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::cli::{ok, pgdsl, s, scratch};

fn json(args: &[&str]) -> Value {
    serde_json::from_str(&ok(args)).expect("valid JSON")
}

#[test]
fn design_prints_its_report() {
    let v = json(&["design", "data/design/paper_excitation.toml", "--json"]);
    assert_eq!(v["loop"], "excitation");
    let subsystems = v["subsystems"].as_array().unwrap();
    assert_eq!(subsystems.len(), 2);
    // P of (93) to the printed four decimals, and μ·2π of (60) = 0.625 (printed 0.63).
    let p = &subsystems[0]["P"];
    for (got, want) in [(&p[0][0], 0.8043), (&p[0][1], 0.0043), (&p[1][1], 0.0043)] {
        assert!((got.as_f64().unwrap() - want).abs() < 0.5e-4, "{got} vs {want}");
    }
    let mu = v["mu"]["paper"].as_f64().unwrap() * 2.0 * std::f64::consts::PI;
    assert!((mu - 0.625).abs() < 5e-4, "μ·2π = {mu}");
}

#[test]
fn simulate_writes_the_traces_and_the_figure() {
    let dir = scratch("cli", "simulate");
    let v = json(&[
        "simulate",
        "data/scenarios/smib_classical.toml",
        "--out",
        s(&dir),
        "--figures",
        "--json",
    ]);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 1);
    assert_eq!(runs[0]["controller"], "open_loop");
    // 0.15 s is inside the equal-area critical clearing time (tests/test_cct.rs).
    assert_eq!(runs[0]["stable"], true);
    let csv = PathBuf::from(runs[0]["csv"].as_str().unwrap());
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("t,delta_deg_1,omega_1,"), "{}", &text[..40]);
    for f in v["figures"].as_array().unwrap() {
        let f = Path::new(f.as_str().unwrap());
        assert!(std::fs::metadata(f).unwrap().len() > 1000, "{}", f.display());
    }
    assert!(dir.join("smib_classical_single.png").is_file());
    assert!(dir.join("smib_classical_single.svg").is_file());
}

/// Without `--figures` only the traces are written, and the report lists no figure.
#[test]
fn simulate_draws_figures_only_on_request() {
    let dir = scratch("cli", "simulate_no_figures");
    let v = json(&[
        "simulate",
        "data/scenarios/smib_classical.toml",
        "--out",
        s(&dir),
        "--json",
    ]);
    assert_eq!(v["figures"].as_array().unwrap().len(), 0);
    let csv = PathBuf::from(v["runs"][0]["csv"].as_str().unwrap());
    assert!(csv.is_file(), "{}", csv.display());
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["smib_classical_single_open_loop.csv"]);
}

#[test]
fn simulate_reports_the_certificate() {
    let dir = scratch("cli", "certificate");
    let out = ok(&[
        "simulate",
        "data/cases/case2.toml",
        "--out",
        s(&dir),
        "--certificate",
        "--controller",
        "derived",
        "--controller",
        "open_loop",
    ]);
    println!("{out}");
    assert!(out.contains("single   derived    held"), "{out}");
    assert!(out.contains("holds where assumed: yes"), "{out}");
    assert!(out.contains("worst slack where assumed"), "{out}");
    assert!(out.contains("L2: "), "{out}");
    // The open loop has no certificate: one block per reading of the derived law.
    assert_eq!(out.matches("holds where assumed").count(), 2);
    assert!(dir.join("case2_double_open_loop.csv").is_file());
    let v = json(&[
        "simulate",
        "data/cases/case2.toml",
        "--out",
        s(&dir),
        "--certificate",
        "--json",
    ]);
    let runs = v["runs"].as_array().unwrap();
    assert!(
        runs.iter()
            .filter(|r| r["controller"] == "derived")
            .all(|r| r["certificate"]["l2"]["mu"].is_number())
    );
    assert!(
        runs.iter()
            .filter(|r| r["controller"] != "derived")
            .all(|r| r["certificate"].is_null())
    );
}

#[test]
fn cct_brackets_the_critical_clearing_time() {
    let v = json(&[
        "cct",
        "data/scenarios/smib_classical.toml",
        "--tol",
        "0.002",
        "--json",
    ]);
    let row = &v["rows"][0];
    assert_eq!(row["status"], "found");
    let (lo, hi) = (
        row["cct"].as_f64().unwrap(),
        row["unstable_from"].as_f64().unwrap(),
    );
    assert!(lo < hi && hi - lo <= 0.002);
    // The scenario's own 0.15 s fault is held (the simulate test), so it lies below the CCT.
    assert!(lo > v["nominal_duration_s"].as_f64().unwrap());
    let out = ok(&[
        "cct",
        "data/cases/case1.toml",
        "--controller",
        "open_loop",
        "--scan",
        "4",
    ]);
    assert!(
        out.contains("single   open_loop") && out.contains("double   open_loop"),
        "{out}"
    );
}

#[test]
fn modes_lists_the_closed_loops_modes() {
    let v = json(&[
        "modes",
        "data/scenarios/smib_classical.toml",
        "--count",
        "1",
        "--json",
    ]);
    let a = &v["analyses"][0];
    assert_eq!(a["controller"], "open_loop");
    let modes = a["modes"].as_array().unwrap();
    // The undamped swing first, then E'_q's decay; only the first described.
    assert_eq!(modes.len(), 2);
    assert_eq!(modes[0]["unstable"], false);
    assert!(modes[0]["imag"].as_f64().unwrap() > 7.0);
    assert_eq!(modes[0]["participation"].as_array().unwrap().len(), 3);
    assert!(modes[1]["participation"].as_array().unwrap().is_empty());
    let out = ok(&[
        "modes",
        "data/scenarios/ieee39_practical_detailed.toml",
        "--controller",
        "derived",
    ]);
    assert!(
        out.contains("derived: ") && out.contains("10 unstable modes"),
        "{out}"
    );
    assert!(
        out.contains("warning: ") && out.contains("Xl above X''d"),
        "{out}"
    );
}

/// `--period` gives the sampled loop's modes, `--sampling-bound` the longest stable period;
/// a controller that samples nothing says so.
#[test]
fn modes_of_the_sampled_loop_and_its_bound() {
    let scenario = "data/scenarios/ieee39_practical.toml";
    let v = json(&[
        "modes",
        scenario,
        "--controller",
        "derived",
        "--period",
        "0.01",
        "--json",
    ]);
    let a = &v["analyses"][0];
    assert_eq!(a["period"], 0.01);
    assert_eq!(a["inputs"].as_array().unwrap().len(), 9);
    assert_eq!(a["inputs"][0]["kind"], "field");
    assert!(a["spectral_radius"].as_f64().unwrap() < 1.0, "{a}");
    let out = ok(&["modes", scenario, "--sampling-bound"]);
    assert!(
        out.contains("derived: 9 held commands (9 fields, 0 valves); stable up to 2.09")
            && out.contains("(sampled at 47.")
            && out.contains("the mode that fails there"),
        "{out}"
    );
    assert!(
        out.contains("standard: 0 held commands (0 fields, 0 valves); nothing sampled"),
        "{out}"
    );
}

#[test]
fn sweep_writes_the_same_csv_with_one_and_two_threads() {
    let dir = scratch("cli", "sweep");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenarios/smib_classical.toml");
    let file = dir.join("smib.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"smib\"\nscenario = \"{}\"\nmetric = \"stable\"\n[x]\nparameter = \"duration\"\nrange = [0.0, 0.4]\npoints = 5\n[y]\nparameter = \"x_scale\"\nvalues = [0.8, 1.0, 1.2]\n",
            s(&scenario)
        ),
    )
    .unwrap();
    let (one, two) = (dir.join("one"), dir.join("two"));
    let out = ok(&["sweep", s(&file), "--threads", "1", "--out", s(&one)]);
    assert!(
        out.contains("15 cells") && out.contains("on 1 thread(s)"),
        "{out}"
    );
    let v = json(&["sweep", s(&file), "--threads", "2", "--out", s(&two), "--json"]);
    assert_eq!(v["cells"].as_array().unwrap().len(), 15);
    assert_eq!(v["threads"], 2);
    let a = std::fs::read(one.join("smib.csv")).unwrap();
    let b = std::fs::read(two.join("smib.csv")).unwrap();
    assert_eq!(a, b, "the CSV does not depend on the thread count");
    assert!(std::fs::metadata(one.join("smib_single.png")).unwrap().len() > 1000);
}

/// Errors exit non-zero with the file, the key and the problem on stderr, and never panic.
#[test]
fn errors_name_the_file_and_the_key() {
    let dir = scratch("cli", "errors");
    let bad = dir.join("bad.toml");
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("data/cases/case1.toml")).unwrap();
    std::fs::write(&bad, text.replace("x = 0.53", "x = -0.53")).unwrap();
    let cases: [(Vec<&str>, String); 6] = [
        (
            vec!["simulate", s(&bad), "--out", s(&dir)],
            format!("{}: `lines[1].x`: reactance must be positive", bad.display()),
        ),
        (
            vec!["cct", "data/cases/case1.toml", "--tol", "0"],
            "--tol: must be positive".into(),
        ),
        (
            vec!["cct", "data/cases/case1.toml", "--controller", "droop"],
            "--controller droop".into(),
        ),
        (
            vec!["sweep", "no/such/sweep.toml"],
            "no/such/sweep.toml: cannot read".into(),
        ),
        (
            vec![
                "sweep",
                "data/sweeps/smib_duration_pm.toml",
                "--threads",
                "100000",
            ],
            "--threads 100000: at most".into(),
        ),
        (
            vec!["modes", "data/cases/case1.toml", "--period", "0"],
            "sampling period 0 s: must be finite and at least 1e-6 s".into(),
        ),
    ];
    for (args, expected) in cases {
        let o = pgdsl(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} must fail");
        assert!(err.starts_with("pgdsl: error: "), "{err}");
        assert!(err.contains(&expected), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
