//! `pgdsl design`: what must come back out of the shipped design files (docs/theory.md §5),
//! the JSON contract, and the errors of bad files.
//!
//! Every expected number is either printed in the paper (and read from the file's
//! `[printed]` tables) or recomputed here from the file's own constants.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use pgdsl_suite::report::DesignReport;
use serde_json::Value;
use systems::design_file::{DesignFile, PAPER_EXCITATION, PAPER_STEAM_VALVE, REFERENCES, Reference};
use systems::models::{Excitation, SteamValve};

fn report(r: Reference) -> (DesignFile, DesignReport) {
    let file = r.load().unwrap();
    let report = DesignReport::new(&file).unwrap();
    (file, report)
}

/// Runs `pgdsl` in the repository root.
fn pgdsl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pgdsl"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn stdout(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

/// λmin of the symmetric 2×2 matrix [[a, b], [b, d]], in closed form.
fn lambda_min_2x2(a: f64, b: f64, d: f64) -> f64 {
    0.5 * (a + d) - (0.25 * (a - d) * (a - d) + b * b).sqrt()
}

#[test]
fn p_of_93_and_101_comes_back_to_the_printed_4_digits() {
    for r in REFERENCES {
        let (file, report) = report(r);
        for (m, s) in file.machines.iter().zip(&report.subsystems) {
            let printed = m.printed.p.as_ref().expect("the paper prints every P_i");
            for i in 0..2 {
                for j in 0..2 {
                    let (p, want) = (s.p[i][j], printed[(i, j)]);
                    assert!(
                        (p - want).abs() <= 0.5e-4,
                        "{} {}: P[{i}][{j}] = {p}, printed {want}",
                        r.path,
                        m.name
                    );
                }
            }
            assert!(s.riccati_residual < 1e-12, "{}: {}", m.name, s.riccati_residual);
        }
    }
}

#[test]
fn phi_prime_of_54_from_the_files_gammas() {
    let (file, report) = report(PAPER_EXCITATION);
    let inputs = file.inputs::<Excitation>().unwrap();
    for (i, (_, design, _)) in inputs.iter().enumerate() {
        // φ_i' = l_i + (2/(ρ_i λmin(Q_i))) Σ_j max{γ_j1i, γ_j2i}²: subsystem j's coefficients of i.
        let sum: f64 = inputs
            .iter()
            .map(|(_, _, b)| b.gamma1[i].max(b.gamma2[i]).powi(2))
            .sum();
        let lambda_min = lambda_min_2x2(design.q[(0, 0)], design.q[(0, 1)], design.q[(1, 1)]);
        let phi = design.l + 2.0 / (design.rho * lambda_min) * sum;
        assert!((phi - 107.25).abs() < 1e-9, "φ_{}' = {phi}", i + 1);
        let s = &report.subsystems[i];
        assert!(
            (s.phi_prime - phi).abs() <= 1e-12 * phi,
            "{} vs {phi}",
            s.phi_prime
        );
        assert_eq!(s.k, None);
    }
}

#[test]
fn k_and_phi_prime_at_0_of_90_from_the_files_g() {
    let (file, report) = report(PAPER_STEAM_VALVE);
    let inputs = file.inputs::<SteamValve>().unwrap();
    for (i, (_, design, _)) in inputs.iter().enumerate() {
        // K_i = (3/(ρ_i λmin(Q_i))) Σ_j g_ji², φ_i'(0) = l_i + K_i ϖ(0) = l_i + K_i.
        let sum: f64 = inputs.iter().map(|(_, _, b)| b.g_sin[i].powi(2)).sum();
        let k =
            3.0 / (design.rho * lambda_min_2x2(design.q[(0, 0)], design.q[(0, 1)], design.q[(1, 1)])) * sum;
        let s = &report.subsystems[i];
        assert!(
            (s.k.unwrap() - k).abs() <= 1e-12 * k,
            "K_{} = {:?} vs {k}",
            i + 1,
            s.k
        );
        assert!((s.phi_prime - (design.l + k)).abs() <= 1e-12 * k);
        let j = s.jacobian.as_ref().unwrap();
        assert!(j.norm > 1e7 && j.norm < 1e10, "|∂u/∂x| = {}", j.norm);
        assert!(j.relative_change_at_tenth_step < 1e-6);
        assert!(s.gains.is_none());
    }
}

#[test]
fn mu_times_2pi_rounds_to_the_printed_levels() {
    for (r, printed) in [(PAPER_EXCITATION, "0.63"), (PAPER_STEAM_VALVE, "0.94")] {
        let (file, report) = report(r);
        let mu = &report.mu;
        let level = mu.paper * 2.0 * PI;
        let want = file.printed_mu_times_2pi.unwrap();
        assert_eq!(format!("{want}"), printed, "{}", r.path);
        // "rounds to" the printed two decimals, robust to the tie 0.625.
        assert!(
            (level - want).abs() <= 0.005 * (1.0 + 1e-12),
            "{}: μ·2π = {level}",
            r.path
        );
        // The dimensionally correct level has |C|² = 1/(4π²) where (60) has |C| = 1/(2π).
        assert!((mu.l2 * 4.0 * PI * PI - level).abs() < 1e-12);
        assert!((mu.l2 - mu.paper / (2.0 * PI)).abs() < 1e-15);
    }
}

#[test]
fn the_json_has_the_documented_keys() {
    let v: Value =
        serde_json::from_str(&stdout(&pgdsl(&["design", PAPER_EXCITATION.path, "--json"]))).unwrap();
    assert_eq!(v["loop"], "excitation");
    let subsystems = v["subsystems"].as_array().unwrap();
    assert_eq!(subsystems.len(), 2);
    for s in subsystems {
        let p = s["P"].as_array().unwrap();
        assert!(
            p.len() == 2 && p.iter().all(|r| r.as_array().unwrap().len() == 2),
            "{s}"
        );
        assert!(s["phi_prime"].is_f64());
        for key in ["delta", "omega", "p_e"] {
            assert!(s["gains"][key].is_f64(), "gains.{key}");
            assert!(s["printed_gains_94"][key].is_f64(), "printed_gains_94.{key}");
        }
        for key in ["name", "lambda_min_q", "lambda_max_p", "riccati_residual", "ops"] {
            assert!(!s[key].is_null(), "{key}");
        }
    }
    assert!(v["mu"]["paper"].is_f64() && v["mu"]["l2"].is_f64());
    assert!(v["explanation_94"].is_string());

    let v: Value =
        serde_json::from_str(&stdout(&pgdsl(&["design", PAPER_STEAM_VALVE.path, "--json"]))).unwrap();
    assert_eq!(v["loop"], "steam_valve");
    for s in v["subsystems"].as_array().unwrap() {
        assert!(
            s["phi_prime"].is_f64() && s["K"].is_f64() && s["P"].is_array(),
            "{s}"
        );
        assert!(s["du_dx_origin"]["norm"].is_f64());
        assert!(s.get("gains").is_none());
    }
    assert!(v["mu"]["paper"].is_f64() && v["mu"]["l2"].is_f64());
}

#[test]
fn the_binary_prints_the_report_of_the_shipped_data() {
    for r in REFERENCES {
        let (_, report) = report(r);
        assert_eq!(
            stdout(&pgdsl(&["design", r.path])),
            report.to_string(),
            "{}",
            r.path
        );
    }
}

/// The derived gains are the closed form of docs/theory.md §3, and they are not (94).
#[test]
fn derived_excitation_gains_are_the_closed_form_not_94() {
    let (file, report) = report(PAPER_EXCITATION);
    for ((m, (params, d, _)), s) in file
        .machines
        .iter()
        .zip(file.inputs::<Excitation>().unwrap())
        .zip(&report.subsystems)
    {
        let (b, a, k0) = (
            params.omega0 / (2.0 * params.h),
            params.damping / (2.0 * params.h),
            2.0 * params.h / params.omega0,
        );
        let (p12, p22, phi) = (s.p[0][1], s.p[1][1], s.phi_prime);
        let k1 = d.epsilon + phi * k0 * k0 / (2.0 * d.tau);
        let sigma = k1 * b * p22; // ∂ξ*/∂ω, ξ* = K1 b (p12 δ + p22 ω)
        let c = d.c[0] + 0.5 * report.sum_rho + sigma * sigma / (2.0 * d.tau);
        let t = params.t_d0;
        let want = [
            t * b * p12 * (c * k1 + phi),
            t * (b * p22 * (c * k1 + phi) + k1 * b * (p12 - a * p22)),
            t * (-c + 1.0 / t - k1 * b * b * p22),
        ];
        let gains = s.gains.as_ref().unwrap();
        for ((name, got), want) in gains.0.iter().zip(want) {
            assert!(
                (got - want).abs() <= 1e-9 * want.abs(),
                "{} g_{name}: {got} vs {want}",
                m.name
            );
        }
        let printed = m.printed.gains.as_ref().unwrap();
        let off = gains
            .0
            .iter()
            .zip(printed)
            .map(|((_, g), p)| (g / p - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(off > 0.1, "{}: derived gains match (94)?", m.name);
    }
    let human = report.to_string();
    for phrase in [
        "The derived law beside the printed gains of this file",
        "printed (94)",
        "derived/printed",
        "Implied by the printed gains: K1 = ",
        "The printed gains are not those of the derived law: derived/printed = ",
    ] {
        assert!(human.contains(phrase), "missing `{phrase}` in\n{human}");
    }
}

/// The report states what it computed, not a conclusion fixed in advance: a design file that
/// prints the derived law's own gains is told that they are the derived law's, and the
/// structure read back from them is the derived one.
#[test]
fn the_report_of_printed_gains_equal_to_the_derived_law_says_so() {
    let (mut file, report) = report(PAPER_EXCITATION);
    for (m, s) in file.machines.iter_mut().zip(&report.subsystems) {
        let derived: Vec<f64> = s.gains.as_ref().unwrap().0.iter().map(|(_, g)| *g).collect();
        // The read-back assumes S = 1: the derived law divided by S = T'd0.
        m.printed.gains = Some(derived.iter().map(|g| g / m.table1.t_d0.unwrap()).collect());
    }
    let unscaled = DesignReport::new(&file).unwrap();
    let human = unscaled.to_string();
    assert!(
        human.contains("The printed gains are not those of the derived law"),
        "T'd0 times off: {human}"
    );
    for s in &unscaled.subsystems {
        let p = s.printed.as_ref().unwrap();
        let (d, i) = (&p.structure_derived, &p.structure_implied_by_94);
        assert!((d.k1 - i.k1).abs() < 1e-9 * d.k1, "K1 {} vs {}", d.k1, i.k1);
        assert!((d.c - i.c).abs() < 1e-9 * d.c, "C {} vs {}", d.c, i.c);
        assert!((d.m - i.m).abs() < 1e-9 * d.m, "M {} vs {}", d.m, i.m);
    }
    for (m, s) in file.machines.iter_mut().zip(&report.subsystems) {
        m.printed.gains = Some(s.gains.as_ref().unwrap().0.iter().map(|(_, g)| *g).collect());
    }
    let same = DesignReport::new(&file).unwrap().to_string();
    assert!(
        same.contains("The printed gains are those of the derived law"),
        "{same}"
    );
}

#[test]
fn the_steam_valve_report_shows_the_high_gain_at_the_origin() {
    let human = stdout(&pgdsl(&["design", PAPER_STEAM_VALVE.path]));
    assert!(human.contains("|∂u/∂x| = "), "{human}");
    assert!(human.contains("φ_1'(0) = l + K_1 = "), "{human}");
    assert!(!human.contains("(94)"));
}

// ---------------------------------------------------------------------------------------------
// Bad files: one per error kind. The binary exits non-zero, prints the typed error (file, key,
// problem) to stderr and does not panic.

/// The excitation reference with the first line starting with `from` replaced, written to
/// a scratch file.
fn bad_file(name: &str, from: &str, to: &str) -> PathBuf {
    let (from, to) = (format!("\n{from}"), format!("\n{to}"));
    assert!(PAPER_EXCITATION.text.contains(&from), "{from}");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("design-report");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, PAPER_EXCITATION.text.replacen(&from, &to, 1)).unwrap();
    path
}

/// Runs `pgdsl design` on the file and returns its stderr, checking the failure contract.
fn rejected(path: &Path, needles: &[&str]) -> String {
    let o = pgdsl(&["design", path.to_str().unwrap()]);
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(!o.status.success(), "accepted: {}", path.display());
    assert!(o.stdout.is_empty(), "{}", String::from_utf8_lossy(&o.stdout));
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.starts_with("pgdsl: error: "), "{err}");
    assert!(
        err.contains(&path.display().to_string()),
        "the file is not named: {err}"
    );
    for needle in needles {
        assert!(err.contains(needle), "`{needle}` missing from: {err}");
    }
    err
}

#[test]
fn an_unknown_key_is_named_with_its_line() {
    let path = bad_file("unknown-key", "epsilon = 14.0", "epsilom = 14.0");
    let line = 1 + PAPER_EXCITATION.text[..PAPER_EXCITATION.text.find("\nepsilon = 14.0").unwrap() + 1]
        .matches('\n')
        .count();
    rejected(&path, &[&format!(":{line}: unknown key `epsilom`"), "`epsilon`"]);
}

#[test]
fn a_missing_machine_parameter_is_named_by_machine_and_key() {
    let path = bad_file("missing-parameter", "t_d0 = 7.96", "");
    rejected(
        &path,
        &[
            "`machines[1].t_d0`",
            "missing machine parameter `t_d0` of machine `gen2`",
            "excitation loop needs",
        ],
    );
}

#[test]
fn a_vector_of_the_wrong_length_is_named() {
    let path = bad_file("wrong-length", "gamma1 = [0.7817, 0.7817]", "gamma1 = [0.7817]");
    rejected(
        &path,
        &[
            "`machines[0].bounds.gamma1`",
            "wrong length: has 1, expected 2 entries",
            "one entry per machine",
        ],
    );
}

#[test]
fn a_negative_value_is_named() {
    let path = bad_file("negative-value", "h = 5.1", "h = -5.1");
    rejected(&path, &["`machines[1].h`", "must be finite and > 0, got -5.1"]);
}

#[test]
fn an_unknown_loop_is_named() {
    let path = bad_file(
        "unknown-loop",
        "control_loop = \"excitation\"",
        "control_loop = \"governor\"",
    );
    rejected(
        &path,
        &[
            "`control_loop`",
            "unknown loop \"governor\"",
            "\"excitation\", \"steam_valve\"",
        ],
    );
}

#[test]
fn a_missing_design_constant_is_named() {
    let path = bad_file("missing-constant", "tau = 0.5", "");
    rejected(&path, &["missing key `design.tau`", "[design]"]);
}

#[test]
fn a_syntax_error_and_a_missing_file_are_reported() {
    rejected(&bad_file("syntax", "[design]", "[design"), &["TOML parse error"]);
    let missing = Path::new(env!("CARGO_TARGET_TMPDIR")).join("design-report/no-such-file.toml");
    rejected(&missing, &["cannot read"]);
}
