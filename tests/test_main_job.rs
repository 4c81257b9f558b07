//! The main job (`cargo run --release --example paper_cases`) pinned: the five cases through the
//! example's own path (`pgdsl_suite::scenario::run_scenario` and the example's report module),
//! every CSV trace and figure by size and digest, and the JSON report with its wall times
//! removed. A change of any output byte shows up as a snapshot diff to review
//! (`cargo insta review`), never silently.

#[path = "../examples/paper_cases/report.rs"]
#[allow(dead_code)]
mod report;

use std::fmt::Write;

use pgdsl_suite::scenario::{Outputs, run_scenario};
use serde_json::Value;
use systems::cases::paper_case;

/// FNV-1a, 64 bits: a stable digest with no dependency (not a cryptographic hash).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// `value` without its `wall_time_s` keys (the only figures that differ from run to run).
fn without_wall_times(value: &mut Value) {
    match value {
        Value::Object(map) => {
            map.remove("wall_time_s");
            map.values_mut().for_each(without_wall_times);
        }
        Value::Array(items) => items.iter_mut().for_each(without_wall_times),
        _ => {}
    }
}

#[test]
fn the_main_job_writes_the_pinned_outputs() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("main-job");
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let outputs = Outputs {
        figures: true,
        certificate: false,
    };
    let mut done = Vec::new();
    for k in 1..=5 {
        let case = paper_case(k).unwrap();
        let runs = run_scenario(&case, &out, outputs).unwrap().runs;
        done.push((case, runs));
    }

    let mut files: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert_eq!(
        files.len(),
        50,
        "a CSV per run, a PNG and an SVG per case and reading"
    );
    let mut listing = String::new();
    for path in &files {
        let bytes = std::fs::read(path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy();
        writeln!(listing, "{name} {} {:016x}", bytes.len(), fnv1a(&bytes)).unwrap();
    }
    insta::assert_snapshot!("outputs", listing);

    let mut json = report::json(&done, 0.0);
    without_wall_times(&mut json);
    insta::assert_snapshot!("report", serde_json::to_string_pretty(&json).unwrap());
}
