//! Benchmarks of the generated laws and of whole runs (`cargo bench --bench laws_and_runs`).
//!
//! - one evaluation of the excitation law (49) and of the steam-valve law (84) of the paper's
//!   design files, gen 1, over a fixed set of states in the peer harness's ranges, through
//!   `dyn Subsystem` and typed;
//! - one evaluation of the reheat steam-valve law (`systems/src/models/reheat.rs`, r = 3), gen 1,
//!   through `dyn Subsystem` and typed, on the paper's steam-valve machines with T_RH = 7 s;
//! - one paper case (case 2, derived law, single reading, 6 s, trace recorded and not);
//! - the CCT of case 2's fault under the derived law (the scan and bisection of `pgdsl cct`);
//! - a 5×5 CCT sweep of case 3 over the fault location and the loading, derived law and open
//!   loop (`data/sweeps/case3_lambda_pm.toml` on a coarser grid), on two threads;
//! - one 10 s fault run of a network with its standard models and controls (`standard`):
//!   NPCC (48 machines: GENROU/GENCLS, IEEEX1, TGOV1; `data/scenarios/npcc.toml`) and IEEE 39
//!   (GENROU, IEEEX1, IEEEST, TGOV1; `data/scenarios/ieee39_full.toml` cut to 10 s), trace
//!   recorded; and ACTIVSg2000 with typical GENROU + SEXS data (432 machines,
//!   `data/scenarios/large/activsg2000_sexs.toml`);
//! - one 10 s fault run of the practical designs (`data/scenarios/ieee39_practical.toml`,
//!   `npcc_practical.toml`), the laws evaluated continuously, trace recorded.
//!
//! Timings against a peer, side by side in one run: `cargo run --release --example
//! bench_peers -- DIR` (docs/performance.md).

use divan::{Bencher, black_box};
use pgdsl::{Designed, Subsystem, interconnect};
use systems::analysis::{CctOptions, Prepared, Sweep, case_cct, design, prepare, simulate_case};
use systems::cases::{Case, ControllerKind, LineReading, paper_case};
use systems::controllers::{paper_design, paper_design_file};
use systems::design_file::{ControlLoop, DesignedLoop};
use systems::models::SteamValve;
use systems::models::reheat::{self, ReheatSteamValve, ReheatSteamValveBounds, ReheatSteamValveParams};

fn main() {
    divan::main();
}

/// 1024 states spread over `ranges` (a deterministic lattice walk, no RNG needed).
fn states(ranges: &[(f64, f64)]) -> Vec<Vec<f64>> {
    (0..1024)
        .map(|k| {
            ranges
                .iter()
                .enumerate()
                .map(|(j, &(lo, hi))| {
                    let u = ((k * (2 * j + 3) * 7919) % 1024) as f64 / 1023.0;
                    lo + (hi - lo) * u
                })
                .collect()
        })
        .collect()
}

fn law_bench(bencher: Bencher, control_loop: ControlLoop, ranges: &[(f64, f64)]) {
    let designed: DesignedLoop = paper_design(control_loop).expect("the paper's design file designs");
    dyn_law_bench(bencher, designed.controllers()[0], ranges);
}

/// One evaluation of `law` through `dyn Subsystem` on a slice, over [`states`] in `ranges`.
fn dyn_law_bench(bencher: Bencher, law: &dyn Subsystem, ranges: &[(f64, f64)]) {
    let x = states(ranges);
    let mut k = 0;
    bencher.bench_local(|| {
        k = (k + 1) % x.len();
        law.control(black_box(&x[k]))
    });
}

/// One evaluation of the excitation law (49), gen 1.
#[divan::bench]
fn excitation_law(bencher: Bencher) {
    law_bench(
        bencher,
        ControlLoop::Excitation,
        &[(-1.5, 1.5), (-5.0, 5.0), (-1.0, 1.0)],
    );
}

/// One evaluation of the steam-valve law (84), gen 1.
#[divan::bench]
fn steam_valve_law(bencher: Bencher) {
    law_bench(
        bencher,
        ControlLoop::SteamValve,
        &[(-2.5, 2.5), (-3.0, 3.0), (0.0, 1.2), (0.0, 1.2)],
    );
}

/// One evaluation of a typed law: the inherent `control(&[f64; N])`, statically dispatched
/// (what `law_bench` times through `dyn Subsystem` on a slice).
fn typed_law_bench<const N: usize>(bencher: Bencher, ranges: &[(f64, f64)], law: impl Fn(&[f64; N]) -> f64) {
    let x: Vec<[f64; N]> = states(ranges)
        .iter()
        .map(|s| s.as_slice().try_into().expect("N numbers per state"))
        .collect();
    let mut k = 0;
    bencher.bench_local(|| {
        k = (k + 1) % x.len();
        law(black_box(&x[k]))
    });
}

/// The excitation law (49), gen 1, typed.
#[divan::bench]
fn excitation_law_typed(bencher: Bencher) {
    let designed = paper_design(ControlLoop::Excitation).expect("the paper's design file designs");
    let c = &designed.excitation().expect("an excitation design").controllers[0];
    typed_law_bench(
        bencher,
        &[(-1.5, 1.5), (-5.0, 5.0), (-1.0, 1.0)],
        |x: &[f64; 3]| c.control(x),
    );
}

/// The steam-valve law (84), gen 1, typed.
#[divan::bench]
fn steam_valve_law_typed(bencher: Bencher) {
    let designed = paper_design(ControlLoop::SteamValve).expect("the paper's design file designs");
    let c = &designed.steam_valve().expect("a steam-valve design").controllers[0];
    typed_law_bench(
        bencher,
        &[(-2.5, 2.5), (-3.0, 3.0), (0.0, 1.2), (0.0, 1.2)],
        |x: &[f64; 4]| c.control(x),
    );
}

/// The reheater time constant T_RH (s) of the reheat loop's reference case
/// (`systems/src/models/reheat.rs`, `tests/common/mod.rs`'s `reheat_n`).
const T_RH: f64 = 7.0;

/// The states of the reheat law, `[δ − δ0, ω, ΔP_m, ΔP_HP, ΔX_e]`: the steam-valve ranges, with
/// the high-pressure stage's power in the range of `P_m`.
const REHEAT_RANGES: [(f64, f64); 5] = [(-2.5, 2.5), (-3.0, 3.0), (0.0, 1.2), (0.0, 1.2), (0.0, 1.2)];

/// The reheat loop's design. No design file ships for it (a design file names only the
/// excitation or the steam-valve loop), so it is built the way the tests build it
/// (`tests/common/mod.rs`, `reheat_n`): each steam-valve machine with a reheater of T_RH = 7 s,
/// `reheat::paper_design()` and the steam-valve bounds `g_sin`. The machines and bounds are
/// those of `data/design/paper_steam_valve.toml` (Table 1, (101)); `reheat_n(2)` scales gen 2
/// a little, gen 1, the one timed, is the same row.
fn reheat_design() -> Designed<ReheatSteamValve> {
    let file = paper_design_file(ControlLoop::SteamValve).expect("the paper's design file loads");
    let inputs: Vec<_> = file
        .inputs::<SteamValve>()
        .expect("the steam-valve machines")
        .into_iter()
        .map(|(p, _, b)| {
            (
                ReheatSteamValveParams::with_reheater(&p, T_RH),
                reheat::paper_design(),
                ReheatSteamValveBounds { g_sin: b.g_sin },
            )
        })
        .collect();
    interconnect::<ReheatSteamValve>(&inputs).expect("the reheat loop designs")
}

/// One evaluation of the reheat steam-valve law, gen 1.
#[divan::bench]
fn reheat_law(bencher: Bencher) {
    let designed = reheat_design();
    dyn_law_bench(bencher, &designed.controllers[0], &REHEAT_RANGES);
}

/// The reheat steam-valve law, gen 1, typed.
#[divan::bench]
fn reheat_law_typed(bencher: Bencher) {
    let designed = reheat_design();
    let c = &designed.controllers[0];
    typed_law_bench(bencher, &REHEAT_RANGES, |x: &[f64; 5]| c.control(x));
}

/// Case 2 with its derived design, prepared for the single reading.
fn case_2() -> (Case, DesignedLoop, Prepared) {
    let case = paper_case(2).expect("case 2 loads");
    let the_design = design(&case, &[ControllerKind::Derived])
        .expect("case 2 designs")
        .expect("case 2 has a derived law");
    let prepared = prepare(&case, LineReading::Single).expect("case 2 initializes");
    (case, the_design, prepared)
}

/// Case 2, derived law, single reading: one 6 s run with or without its trace.
#[divan::bench(args = [true, false], sample_count = 20)]
fn paper_case_2(bencher: Bencher, record_trace: bool) {
    let (case, the_design, prepared) = case_2();
    bencher.bench_local(|| {
        simulate_case(
            &case,
            &prepared,
            ControllerKind::Derived,
            Some(&the_design),
            record_trace,
        )
        .expect("case 2 runs")
    });
}

/// The CCT of case 2's fault under the derived law (scan and bisection, 1 ms tolerance).
#[divan::bench(sample_count = 5)]
fn cct_case_2(bencher: Bencher) {
    let (case, the_design, prepared) = case_2();
    bencher.bench_local(|| {
        case_cct(
            &case,
            &prepared,
            ControllerKind::Derived,
            Some(&the_design),
            &CctOptions::default(),
        )
        .expect("the CCT search runs")
    });
}

/// `data/sweeps/case3_lambda_pm.toml` on a 5×5 grid: 50 CCT searches.
const SWEEP_5X5: &str = r#"
name = "case3_lambda_pm_5x5"
scenario = "../cases/case3.toml"
metric = "cct"
readings = ["single"]
controllers = ["derived", "open_loop"]

[x]
parameter = "lambda"
range = [0.05, 0.95]
points = 5

[y]
parameter = "p_m_scale"
range = [0.7, 1.1]
points = 5

[cct]
tol = 1e-3
upper = 1.0
scan = 10
"#;

/// A 5×5 CCT sweep of case 3 (derived law and open loop), two worker threads.
#[divan::bench(sample_count = 3)]
fn sweep_case_3_5x5(bencher: Bencher) {
    let source =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/sweeps/case3_lambda_pm_5x5.toml");
    let sweep = Sweep::parse(SWEEP_5X5, &source).expect("the 5×5 sweep parses");
    bencher.bench_local(|| sweep.run(Some(2), &|| ()).expect("the sweep runs"));
}

/// A shipped scenario with its own controls, prepared for the single reading, over 10 s.
fn standard_scenario(name: &str) -> (Case, Prepared) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/scenarios")
        .join(name);
    let mut case = Case::load(path).expect("the scenario loads");
    case.horizon = 10.0;
    let prepared = prepare(&case, LineReading::Single).expect("the scenario initializes");
    (case, prepared)
}

/// One 10 s fault run with the network's standard models and controls.
#[divan::bench(args = ["npcc.toml", "ieee39_full.toml"], sample_count = 10)]
fn standard_controls_10s(bencher: Bencher, scenario: &str) {
    let (case, prepared) = standard_scenario(scenario);
    bencher.bench_local(|| {
        black_box(
            simulate_case(&case, &prepared, ControllerKind::Standard, None, true).expect("the run completes"),
        )
    });
}

/// One 10 s fault run of a practical design (`docs/theory.md` §7): the derived laws
/// evaluated continuously on the one-axis machines, the other machines' own controls running.
#[divan::bench(args = ["ieee39_practical.toml", "npcc_practical.toml"], sample_count = 10)]
fn practical_closed_loop_10s(bencher: Bencher, scenario: &str) {
    let (case, prepared) = standard_scenario(scenario);
    let designed = design(&case, &case.controller.run).expect("the design loads");
    bencher.bench_local(|| {
        black_box(
            simulate_case(&case, &prepared, ControllerKind::Derived, designed.as_ref(), true)
                .expect("the run completes"),
        )
    });
}

/// One 10 s fault run of ACTIVSg2000 with typical GENROU + SEXS data, its exciters running.
#[divan::bench(sample_count = 3)]
fn standard_controls_activsg2000(bencher: Bencher) {
    let (case, prepared) = standard_scenario("large/activsg2000_sexs.toml");
    bencher.bench_local(|| {
        black_box(
            simulate_case(&case, &prepared, ControllerKind::Standard, None, true).expect("the run completes"),
        )
    });
}
