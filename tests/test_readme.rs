//! The numbers README.md quotes are the code's: every table marked
//! `<!-- checked by tests/test_readme.rs: NAME -->` is recomputed here, cell by cell, and a
//! mismatch prints the table as the code computes it (to paste after review).

use std::f64::consts::PI;

use pgdsl_suite::report::DesignReport;
use systems::analysis::{CctOptions, CctStatus, case_cct, design, prepare, simulate_case};
use systems::cases::{Case, ControlLoop, ControllerKind, paper_case};
use systems::design_file::{PAPER_EXCITATION, PAPER_STEAM_VALVE};
use systems::plant::RunMetrics;

const README: &str = include_str!("../README.md");

/// The body rows of the table after the marker `name`, as trimmed cells.
fn table(name: &str) -> Vec<Vec<String>> {
    let marker = format!("<!-- checked by tests/test_readme.rs: {name} -->");
    let at = README
        .find(&marker)
        .unwrap_or_else(|| panic!("README.md has no marker {marker}"));
    README[at + marker.len()..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

/// Compares the table `name` with `expected` rows and prints the computed table on a
/// mismatch.
fn check(name: &str, expected: &[Vec<String>]) {
    let got = table(name);
    if got != expected {
        let rows: Vec<String> = expected
            .iter()
            .map(|r| format!("| {} |", r.join(" | ")))
            .collect();
        panic!(
            "README table `{name}` differs from the code; computed:\n{}\nin README:\n{got:#?}",
            rows.join("\n")
        );
    }
}

/// The numbers in a cell, in order (a `·` or text between them is skipped; `−` is a minus).
fn numbers(cell: &str) -> Vec<(f64, usize)> {
    // `φ'(0)` and `/(2π)` are notation, not numbers.
    let cell = cell
        .replace('−', "-")
        .replace("/(2π)", " ")
        .replace("φ'(0)", "φ'");
    let mut out = Vec::new();
    let chars: Vec<char> = cell.chars().collect();
    let mut k = 0;
    while k < chars.len() {
        let starts = chars[k].is_ascii_digit()
            || (chars[k] == '-' && chars.get(k + 1).is_some_and(|c| c.is_ascii_digit()));
        if !starts || (k > 0 && (chars[k - 1].is_alphanumeric() || chars[k - 1] == '_')) {
            k += 1;
            continue;
        }
        let start = k;
        k += 1;
        while k < chars.len() && (chars[k].is_ascii_digit() || chars[k] == '.') {
            k += 1;
        }
        let text: String = chars[start..k].iter().collect();
        let text = text.trim_end_matches('.');
        let decimals = text.split_once('.').map_or(0, |(_, d)| d.len());
        out.push((text.parse().unwrap(), decimals));
    }
    out
}

/// Every number of `cell` equals the matching `values` entry to its printed digits (one unit
/// of the last digit: rounded or truncated with `…`).
fn same_digits(row: &str, cell: &str, values: &[f64]) {
    let printed = numbers(cell);
    assert_eq!(
        printed.len(),
        values.len(),
        "{row}: `{cell}` has {printed:?}, the code {values:?}"
    );
    for ((p, decimals), v) in printed.iter().zip(values) {
        let unit = 10f64.powi(-(*decimals as i32));
        assert!(
            (p - v).abs() <= unit * (1.0 + 1e-9),
            "{row}: printed {p} but computed {v}"
        );
    }
}

#[test]
fn the_paper_numbers_are_computed() {
    let exc = DesignReport::new(&PAPER_EXCITATION.load().unwrap()).unwrap();
    let steam = DesignReport::new(&PAPER_STEAM_VALVE.load().unwrap()).unwrap();
    let p = |r: &DesignReport| -> Vec<f64> {
        r.subsystems
            .iter()
            .flat_map(|s| [s.p[0][0], s.p[0][1], s.p[1][1]])
            .collect()
    };
    let gains: Vec<f64> = exc
        .subsystems
        .iter()
        .flat_map(|s| {
            s.gains
                .as_ref()
                .unwrap()
                .0
                .iter()
                .map(|(_, g)| *g)
                .collect::<Vec<_>>()
        })
        .collect();
    let rows = table("paper-numbers");
    let mut seen = 0;
    for row in &rows {
        let (label, paper, ours) = (&row[0], &row[1], &row[2]);
        match label.as_str() {
            // The claim "same to the printed digits": the paper's numbers are ours, rounded.
            "P₁, P₂ of (93)" => same_digits(label, paper, &p(&exc)),
            "P₁, P₂ of (101)" => same_digits(label, paper, &p(&steam)),
            "φ' of (54)" => same_digits(label, ours, &[exc.subsystems[0].phi_prime]),
            "K of (90)" => {
                let s = &steam.subsystems[0];
                same_digits(label, ours, &[s.k.unwrap(), s.phi_prime]);
            }
            "μ (paper's convention (60))" => {
                same_digits(label, ours, &[exc.mu.paper * 2.0 * PI, steam.mu.paper * 2.0 * PI])
            }
            "μ (L2 level the inequality proves)" => same_digits(label, ours, &[exc.mu.l2, steam.mu.l2]),
            "excitation gains" => same_digits(label, ours, &gains),
            _ => continue,
        }
        seen += 1;
    }
    assert_eq!(seen, 7, "every row of the table is checked");
    for s in &exc.subsystems {
        assert!(
            (s.phi_prime - exc.subsystems[0].phi_prime).abs() < 5e-3,
            "φ' for both generators"
        );
    }
}

/// `lost at 0.79 s`, `settled by 3.8 s`, `held through 6 s, not settled`.
fn verdict(m: &RunMetrics) -> String {
    match (&m.lost_synchronism, m.settling_time.filter(|_| m.settled)) {
        (Some(l), _) => format!("lost at {:.2} s", l.t),
        (None, Some(t)) => format!("settled by {t:.1} s"),
        (None, None) => format!("held through {} s, not settled", m.t_final),
    }
}

/// The comparison columns of a README table, `Second` standing for the printed law (94) on
/// the excitation cases and the droop governor on the steam-valve cases.
enum Column {
    Open,
    Derived,
    Second,
}

/// One row per reading of `case`: its number, the reading, and `cell(case, kind)` (one entry
/// per reading) for each column.
fn comparison_rows(
    case: &Case,
    columns: [Column; 3],
    mut cell: impl FnMut(&Case, ControllerKind) -> Vec<String>,
) -> Vec<Vec<String>> {
    let kind = |c: &Column| match (c, case.control_loop) {
        (Column::Open, _) => ControllerKind::OpenLoop,
        (Column::Derived, _) => ControllerKind::Derived,
        (Column::Second, ControlLoop::Excitation) => ControllerKind::Printed94,
        (Column::Second, ControlLoop::SteamValve | ControlLoop::SteamValveAccel) => ControllerKind::Droop,
    };
    let columns: Vec<Vec<String>> = columns.iter().map(|c| cell(case, kind(c))).collect();
    case.readings
        .iter()
        .enumerate()
        .map(|(r, reading)| {
            let mut row = vec![
                case.name.trim_start_matches("case").to_string(),
                reading.name().to_string(),
            ];
            row.extend(columns.iter().map(|c| c[r].clone()));
            row
        })
        .collect()
}

#[test]
fn the_case_verdicts_are_computed() {
    let mut expected = Vec::new();
    for k in 1..=5 {
        let case = paper_case(k).unwrap();
        let design = design(&case, &[ControllerKind::Derived]).unwrap();
        let columns = [Column::Open, Column::Derived, Column::Second];
        expected.extend(comparison_rows(&case, columns, |case, kind| {
            case.readings
                .iter()
                .map(|&r| {
                    let prepared = prepare(case, r).unwrap();
                    let run = simulate_case(case, &prepared, kind, design.as_ref(), true).unwrap();
                    verdict(&run.metrics)
                })
                .collect()
        }));
    }
    check("verdicts", &expected);
}

#[test]
fn the_critical_clearing_times_are_computed() {
    let options = CctOptions::default();
    let mut expected = Vec::new();
    for k in 1..=5 {
        let case = paper_case(k).unwrap();
        let design = design(&case, &[ControllerKind::Derived]).unwrap();
        let columns = [Column::Derived, Column::Second, Column::Open];
        expected.extend(comparison_rows(&case, columns, |case, kind| {
            case.readings
                .iter()
                .map(|&r| {
                    let prepared = prepare(case, r).unwrap();
                    let c = case_cct(case, &prepared, kind, design.as_ref(), &options).unwrap();
                    match (c.status, c.cct) {
                        (CctStatus::Found, Some(t)) => format!("{t:.3}"),
                        (CctStatus::AtLeastUpper, _) => format!("≥ {}", c.upper),
                        _ => "unstable without fault".into(),
                    }
                })
                .collect()
        }));
    }
    check("cct", &expected);
}

#[test]
fn the_number_reader_reads_what_the_tables_print() {
    assert_eq!(
        numbers("221.55, 228.13, −685.26 / 257.21"),
        [(221.55, 2), (228.13, 2), (-685.26, 2), (257.21, 2)]
    );
    assert_eq!(numbers("0.625/(2π), 0.9375/(2π)"), [(0.625, 3), (0.9375, 4)]);
    assert_eq!(
        numbers("[[0.8043, 0.0043], [·, 0.0043]]"),
        [(0.8043, 4), (0.0043, 4), (0.0043, 4)]
    );
    assert_eq!(numbers("3157.5 (φ'(0) = 3159.5)"), [(3157.5, 1), (3159.5, 1)]);
}

/// "held through T s" is no more than that: the README's example, case 3 double in open loop,
/// held through its 6 s horizon, loses synchronism at 6.6 s.
#[test]
fn held_means_held_through_the_horizon_only() {
    let mut case = paper_case(3).unwrap();
    case.horizon = 8.0;
    let prepared = prepare(&case, systems::cases::LineReading::Double).unwrap();
    let run = simulate_case(&case, &prepared, ControllerKind::OpenLoop, None, true).unwrap();
    let lost = run.metrics.lost_synchronism.expect("lost after 6 s");
    assert!((6.5..6.7).contains(&lost.t), "lost at {} s", lost.t);
    assert!(README.contains("loses\nsynchronism at 6.6 s") || README.contains("loses synchronism at 6.6 s"));
}
