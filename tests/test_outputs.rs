//! Regression tests of issue 12 through the `pgdsl` binary: what it writes and what it says.
//!
//! - item 6: a sweep axis value of 1e308 draws its heat map (it used to loop forever after the
//!   CSV); a sweep says first how many cells and simulations it runs, then an estimate from
//!   its first cells, then a line per few percent when standard error is not a terminal;
//! - item 7: a run's outputs are written all or nothing;
//! - items 8 and 9: absurd values are refused with the key, numbers print in scientific
//!   notation where extreme, and a broken network says what is broken.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::cli::{s, scratch};

/// The binary on `args`, killed (and the test failed) after `limit`.
fn pgdsl_within(args: &[&str], limit: Duration) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pgdsl"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > limit {
            child.kill().unwrap();
            panic!("pgdsl {args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

fn pgdsl(args: &[&str]) -> Output {
    pgdsl_within(args, Duration::from_secs(300))
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data").join(rel)
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A failed run: non-zero exit, `pgdsl: error:` with every `expected` piece, no panic.
fn fails_with(o: &Output, expected: &[&str]) -> String {
    let err = text(&o.stderr);
    assert!(!o.status.success(), "must fail:\n{err}");
    assert!(err.contains("pgdsl: error: "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for e in expected {
        assert!(err.contains(e), "missing {e:?} in:\n{err}");
    }
    err
}

/// A sweep over the classical SMIB with `y` as its second axis.
fn smib_sweep(dir: &Path, name: &str, y: &str) -> PathBuf {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(
        &file,
        format!(
            "name = \"{name}\"\nscenario = \"{}\"\nmetric = \"stable\"\n[x]\nparameter = \"duration\"\nvalues = [0.1, 0.2]\n[y]\n{y}\n",
            s(&data("scenarios/smib_classical.toml"))
        ),
    )
    .unwrap();
    file
}

#[test]
fn a_sweep_value_of_1e308_draws_its_heat_map() {
    let dir = scratch("outputs", "huge_axis");
    let file = smib_sweep(&dir, "huge", "parameter = \"x_scale\"\nvalues = [1.0, 1e308]");
    let out = dir.join("out");
    // Before the fix the heat map never finished; a sweep of 4 cells takes seconds.
    let o = pgdsl_within(&["sweep", s(&file), "--out", s(&out)], Duration::from_secs(120));
    assert!(o.status.success(), "{}", text(&o.stderr));
    let csv = std::fs::read_to_string(out.join("huge.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4, "{csv}");
    assert!(std::fs::metadata(out.join("huge_single.png")).unwrap().len() > 1000);
}

#[test]
fn unordered_and_repeated_axis_values_draw_too() {
    let dir = scratch("outputs", "unordered_axis");
    let file = smib_sweep(
        &dir,
        "unordered",
        "parameter = \"x_scale\"\nvalues = [1.2, 0.8, 0.8]",
    );
    let out = dir.join("out");
    let o = pgdsl_within(&["sweep", s(&file), "--out", s(&out)], Duration::from_secs(120));
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(std::fs::metadata(out.join("unordered_single.png")).unwrap().len() > 1000);
}

#[test]
fn a_sweep_announces_its_size_an_estimate_and_its_progress() {
    let dir = scratch("outputs", "progress");
    let file = smib_sweep(
        &dir,
        "progress",
        "parameter = \"x_scale\"\nvalues = [0.8, 0.9, 1.0, 1.1, 1.2]",
    );
    let out = dir.join("out");
    let o = pgdsl(&["sweep", s(&file), "--threads", "1", "--out", s(&out)]);
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    // First the size, before any cell is done.
    assert_eq!(
        lines[0], "sweep progress: 10 cells, 10 simulation(s), on 1 thread(s)",
        "{err}"
    );
    // Then the estimate from the first cell (one thread: the first batch is one cell).
    assert!(
        lines[1].starts_with("sweep progress: estimated ") && lines[1].contains("from the first 1 cell(s)"),
        "{err}"
    );
    // stderr is a pipe here: lines, every 10 % of 10 cells (at most one per 5 %), ending at 100 %.
    let progress: Vec<&&str> = lines.iter().filter(|l| l.contains(" cells (")).collect();
    assert_eq!(progress.len(), 10, "{err}");
    assert!(
        progress[0].starts_with("sweep progress: 1/10 cells (10 %)"),
        "{err}"
    );
    assert!(
        progress[9].starts_with("sweep progress: 10/10 cells (100 %)"),
        "{err}"
    );
}

#[test]
fn a_cct_sweep_counts_its_simulations() {
    let dir = scratch("outputs", "cct_count");
    let file = dir.join("cct.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"cct\"\nscenario = \"{}\"\nmetric = \"cct\"\n[x]\nparameter = \"lambda\"\nvalues = [0.5]\n[y]\nparameter = \"x_scale\"\nvalues = [1.0]\n[cct]\ntol = 0.01\nupper = 1.0\nscan = 10\n",
            s(&data("scenarios/smib_classical.toml"))
        ),
    )
    .unwrap();
    let o = pgdsl(&["sweep", s(&file), "--threads", "1", "--out", s(&dir.join("out"))]);
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    // 11 scan points and ⌈log2(0.1 / 0.01)⌉ = 4 halvings of a scan step.
    assert!(
        err.starts_with("sweep cct: 1 cells, at most 15 simulations (15 per cell), on 1 thread(s)"),
        "{err}"
    );
}

/// The CSV of a simulate run is written, then the figure cannot be: before the fix the CSV
/// stayed behind; now nothing is written and the error says why.
#[test]
fn simulate_writes_all_its_files_or_none() {
    let dir = scratch("outputs", "all_or_none");
    // A directory where the figure goes (figures are drawn on request).
    std::fs::create_dir_all(dir.join("smib_classical_single.png")).unwrap();
    let before = listing(&dir);
    let simulate = [
        "simulate",
        "data/scenarios/smib_classical.toml",
        "--figures",
        "--out",
        s(&dir),
    ];
    let o = pgdsl(&simulate);
    fails_with(
        &o,
        &[
            "smib_classical_single.png",
            "is a directory",
            "nothing was written",
        ],
    );
    assert_eq!(
        listing(&dir),
        before,
        "no output and no staging directory may remain"
    );
    // Once the way is clear, every file is there.
    std::fs::remove_dir(dir.join("smib_classical_single.png")).unwrap();
    let o = pgdsl(&simulate);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        listing(&dir),
        [
            "smib_classical_single.png",
            "smib_classical_single.svg",
            "smib_classical_single_open_loop.csv"
        ]
    );
}

#[test]
fn a_sweep_writes_its_csv_and_maps_or_none() {
    let dir = scratch("outputs", "sweep_all_or_none");
    let file = smib_sweep(&dir, "blocked", "parameter = \"x_scale\"\nvalues = [0.9, 1.1]");
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("blocked_single.png")).unwrap();
    let o = pgdsl(&["sweep", s(&file), "--out", s(&out)]);
    fails_with(&o, &["blocked_single.png", "is a directory"]);
    assert_eq!(
        listing(&out),
        ["blocked_single.png"],
        "the CSV must not be left behind"
    );
}

fn case_with(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(data("scenarios/smib_classical.toml")).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, edit(text)).unwrap();
    path
}

#[test]
fn absurd_solver_settings_name_the_key_and_print_in_scientific_notation() {
    let dir = scratch("outputs", "absurd_settings");
    for (setting, expected) in [
        (
            "sync_loss_threshold_deg = 1e300",
            "`solver.sync_loss_threshold_deg`: must lie in (0, 360] degrees (beyond a full turn a machine has slipped a pole), got 1e300",
        ),
        (
            "rtol = 1e-20",
            "`solver.rtol`: must lie in [1e-14, 0.1], got 1e-20",
        ),
        ("atol = 1e10", "`solver.atol`: must lie in (0, 1], got 1e10"),
        (
            "settle_band_deg = 200.0",
            "`solver.settle_band_deg`: must be below sync_loss_threshold_deg",
        ),
    ] {
        let key = setting.split(' ').next().unwrap();
        let bad = case_with(&dir, key, |t| {
            t.replace("rtol = 1e-10\n", "").replace("atol = 1e-12\n", "") + setting + "\n"
        });
        let err = fails_with(&pgdsl(&["simulate", s(&bad), "--out", s(&dir)]), &[expected]);
        assert!(err.len() < 400, "no 300-digit numbers: {err}");
    }
}

#[test]
fn extreme_numbers_in_messages_are_short() {
    let dir = scratch("outputs", "extreme_numbers");
    let bad = case_with(&dir, "huge_x", |t| t.replacen("x = 0.8", "x = -1e300", 1));
    let err = fails_with(
        &pgdsl(&["simulate", s(&bad), "--out", s(&dir)]),
        &["`lines[0].x`: reactance must be positive, got -1e300"],
    );
    assert!(!err.contains("0000000000"), "{err}");
}

#[test]
fn design_files_share_the_case_files_physical_checks() {
    let dir = scratch("outputs", "design_checks");
    let text = std::fs::read_to_string(data("design/paper_excitation.toml")).unwrap();
    let first_h = text.lines().find(|l| l.starts_with("h = ")).unwrap();
    let first_xd = text.lines().find(|l| l.starts_with("x_d = ")).unwrap();
    for (edit, expected) in [
        (
            text.replacen(first_h, "h = -4.0", 1),
            "`machines[0].h`: must be finite and > 0, got -4",
        ),
        (
            text.replacen(first_xd, "x_d = 0.01", 1),
            "`machines[0].x_d`: must be finite and at least x'_d",
        ),
    ] {
        let bad = dir.join("design.toml");
        std::fs::write(&bad, edit).unwrap();
        fails_with(&pgdsl(&["design", s(&bad)]), &[expected]);
    }
}

/// An edit of a scenario's text.
type Edit = Box<dyn Fn(String) -> String>;

#[test]
fn a_broken_network_says_what_is_broken() {
    let dir = scratch("outputs", "broken_network");
    let cases: [(&str, Edit, &[&str]); 3] = [
        (
            "unconnected",
            Box::new(|t: String| {
                t.replace("bus = \"S\"", "bus = \"island\"").replace(
                    "[[lines]]\nname = \"a\"",
                    "[[buses]]\nname = \"island\"\n\n[[lines]]\nname = \"a\"",
                )
            }),
            &["`machines[0].bus`", "bus `island`", "infinite bus"],
        ),
        (
            "no_infinite_bus",
            Box::new(|t: String| t.replace("infinite = { v = 1.0, angle_deg = 0.0 }\n", "")),
            &["`buses`", "no bus is an infinite bus"],
        ),
        (
            "charging",
            Box::new(|t: String| t.replacen("x = 0.8", "x = 0.8\nb_charging = 1e308", 1)),
            &["`lines[0].b_charging`", "got 1e308"],
        ),
    ];
    for (name, edit, expected) in cases {
        let bad = case_with(&dir, name, edit);
        let err = fails_with(&pgdsl(&["simulate", s(&bad), "--out", s(&dir)]), expected);
        assert!(!err.contains("singular Jacobian"), "{name}: {err}");
        assert!(!err.contains("infeasible initialization"), "{name}: {err}");
    }
}
