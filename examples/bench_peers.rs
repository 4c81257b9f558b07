//! The generated control laws against a peer implementation, side by side in one run.
//!
//! ```sh
//! cargo run --release --example bench_peers -- DIR [N] [RUNS]
//! ```
//!
//! `DIR` holds a peer's C code of the paper's two laws for gen 1 and gen 2 (the excitation law
//! (49) as `exc_g1.c`/`exc_g2.c` with inputs `[δ−δ0, ω, P_e−P_m0]`, the steam-valve law (84)
//! as `steam_g1.c`/`steam_g2.c` with inputs `[δ−δ0, ω, ξ1, ξ2]`, each with its header, in the
//! calling convention of CasADi's code generator) and its harness `bench.c`. The harness
//! draws its states with splitmix64 from a fixed seed in fixed ranges; this program draws the
//! same states, times the laws pgdsl generated for the paper's design files on them, builds the
//! peer with the system C compiler (`$CC`, default `cc`; `-O3 -march=native`), runs its timing
//! and its check mode, and prints both timings, their ratio and the largest disagreement.
//!
//! Timing: `RUNS` passes (default 5) over `N` states (default 10⁶) after one untimed warm-up
//! pass, median ns per evaluation; the outputs are stored so nothing is optimized away. Each law
//! is timed twice: through `dyn Subsystem` on a slice (what the runtime calls) and as the typed
//! inherent `control(&[f64; N])`, statically dispatched.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use pgdsl::Subsystem;
use systems::controllers::paper_design;
use systems::design_file::{ControlLoop, DesignedLoop};

/// The harness's generator: splitmix64 from its fixed seed.
struct SplitMix64(u64);

impl SplitMix64 {
    const SEED: u64 = 0x9E37_79B9_7F4A_7C15 ^ 20_001_275;

    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// `lo + (hi − lo)·u` as the harness computes it: gcc contracts it into one FMA.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0);
        (hi - lo).mul_add(u, lo)
    }
}

/// The harness's state ranges per law.
fn ranges(control_loop: ControlLoop) -> &'static [(f64, f64)] {
    match control_loop {
        ControlLoop::Excitation => &[(-1.5, 1.5), (-5.0, 5.0), (-1.0, 1.0)],
        ControlLoop::SteamValve => &[(-2.5, 2.5), (-3.0, 3.0), (0.0, 1.2), (0.0, 1.2)],
        // The main loop below benchmarks the paper's two designs only (the peers have no
        // code for this loop); its states are [δ − δ0, ω, P_a].
        ControlLoop::SteamValveAccel => &[(-2.5, 2.5), (-3.0, 3.0), (-1.0, 1.0)],
    }
}

fn states(control_loop: ControlLoop, n: usize) -> Vec<f64> {
    let r = ranges(control_loop);
    let mut g = SplitMix64(SplitMix64::SEED);
    (0..n * r.len())
        .map(|k| g.uniform(r[k % r.len()].0, r[k % r.len()].1))
        .collect()
}

/// Median ns per evaluation of `law` over `x` (`dim` numbers per state), and the outputs.
fn time_ours(law: &dyn Subsystem, x: &[f64], dim: usize, runs: usize) -> (f64, Vec<f64>) {
    let n = x.len() / dim;
    let mut y = vec![0.0; n];
    let mut ns = Vec::with_capacity(runs);
    for r in 0..=runs {
        let t0 = Instant::now();
        for (out, s) in y.iter_mut().zip(x.chunks_exact(dim)) {
            *out = law.control(std::hint::black_box(s));
        }
        std::hint::black_box(&y);
        if r > 0 {
            ns.push(t0.elapsed().as_secs_f64() * 1e9 / n as f64);
        }
    }
    ns.sort_by(f64::total_cmp);
    (ns[ns.len() / 2], y)
}

/// Median ns per evaluation of a typed law (the generated inherent `control` on `&[f64; N]`,
/// statically dispatched) over the same states: what the `dyn Subsystem` call costs on top.
fn time_typed<const N: usize>(law: impl Fn(&[f64; N]) -> f64, x: &[f64], runs: usize) -> f64 {
    let states: Vec<[f64; N]> = x
        .chunks_exact(N)
        .map(|s| s.try_into().expect("N numbers per state"))
        .collect();
    let mut y = vec![0.0; states.len()];
    let mut ns = Vec::with_capacity(runs);
    for r in 0..=runs {
        let t0 = Instant::now();
        for (out, s) in y.iter_mut().zip(&states) {
            *out = law(std::hint::black_box(s));
        }
        std::hint::black_box(&y);
        if r > 0 {
            ns.push(t0.elapsed().as_secs_f64() * 1e9 / states.len() as f64);
        }
    }
    ns.sort_by(f64::total_cmp);
    ns[ns.len() / 2]
}

/// The typed timing of controller `g` of `design`.
fn time_typed_controller(design: &DesignedLoop, g: usize, x: &[f64], runs: usize) -> f64 {
    if let Some(d) = design.excitation() {
        let c = &d.controllers[g];
        return time_typed(|s: &[f64; 3]| c.control(s), x, runs);
    }
    let c = &design
        .steam_valve()
        .expect("an excitation or a steam-valve design")
        .controllers[g];
    time_typed(|s: &[f64; 4]| c.control(s), x, runs)
}

/// Builds the peer's harness for `name` in `build`.
fn build_peer(dir: &Path, build: &Path, name: &str, dim: usize) -> Result<PathBuf, String> {
    let exe = build.join(format!("bench_{name}"));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(&cc)
        .args(["-O3", "-march=native", &format!("-DFNAME={name}")])
        .arg(format!("-DFHEADER=\"{name}.h\""))
        .arg(format!("-DNIN={dim}"))
        .arg("-I")
        .arg(dir)
        .arg(dir.join("bench.c"))
        .arg(dir.join(format!("{name}.c")))
        .args(["-lm", "-o"])
        .arg(&exe)
        .output()
        .map_err(|e| format!("cannot run the C compiler `{cc}`: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "`{cc}` failed on {name}.c:\n{}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(exe)
}

/// The peer's median ns per evaluation (its `time N RUNS` mode).
fn time_peer(exe: &Path, n: usize, runs: usize) -> Result<f64, String> {
    let out = Command::new(exe)
        .args(["time", &n.to_string(), &runs.to_string()])
        .output()
        .map_err(|e| format!("{}: {e}", exe.display()))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let json: serde_json::Value = serde_json::from_str(text.trim())
        .map_err(|e| format!("{}: unreadable output {text:?}: {e}", exe.display()))?;
    json["median_ns"]
        .as_f64()
        .ok_or_else(|| format!("{}: no median_ns in {text:?}", exe.display()))
}

/// The peer's outputs on `x` (its `check` mode, states on stdin, `%.17g` out).
fn peer_outputs(exe: &Path, x: &[f64], dim: usize) -> Result<Vec<f64>, String> {
    let mut child = Command::new(exe)
        .arg("check")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("{}: {e}", exe.display()))?;
    let mut input = String::new();
    for s in x.chunks_exact(dim) {
        let line: Vec<String> = s.iter().map(|v| format!("{v:e}")).collect();
        input.push_str(&line.join(" "));
        input.push('\n');
    }
    // Feed stdin from a thread: the peer answers line by line, and a full stdout pipe would
    // otherwise block it while we block on its stdin.
    let mut stdin = child.stdin.take().ok_or("no stdin")?;
    let feeder = std::thread::spawn(move || stdin.write_all(input.as_bytes()));
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    feeder
        .join()
        .map_err(|_| "the stdin feeder panicked".to_string())?
        .map_err(|e| e.to_string())?;
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.trim().parse::<f64>().map_err(|e| format!("{l:?}: {e}")))
        .collect()
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(dir) = args.first().map(PathBuf::from) else {
        return Err("usage: bench_peers DIR [N] [RUNS]  (DIR: the peer's C code and bench.c)".into());
    };
    let parse = |k: usize, default: usize| -> Result<usize, String> {
        args.get(k).map_or(Ok(default), |s| {
            s.parse().map_err(|e| format!("argument {k} `{s}`: {e}"))
        })
    };
    let (n, runs) = (parse(1, 1_000_000)?, parse(2, 5)?.clamp(1, 64));
    let build = std::env::temp_dir().join("pgdsl-bench-peers");
    std::fs::create_dir_all(&build).map_err(|e| format!("{}: {e}", build.display()))?;
    println!("{n} states per pass, median of {runs} passes, ns per evaluation");
    println!(
        "{:<10} {:>10} {:>12} {:>10} {:>12} {:>22}",
        "law", "pgdsl", "pgdsl typed", "peer", "pgdsl/peer", "max rel. difference"
    );
    for (control_loop, stem) in [
        (ControlLoop::Excitation, "exc"),
        (ControlLoop::SteamValve, "steam"),
    ] {
        let design = paper_design(control_loop).map_err(|e| e.to_string())?;
        let dim = ranges(control_loop).len();
        let x = states(control_loop, n);
        for (g, law) in design.controllers().into_iter().enumerate() {
            let name = format!("{stem}_g{}", g + 1);
            let (ours, y) = time_ours(law, &x, dim, runs);
            let typed = time_typed_controller(&design, g, &x, runs);
            let exe = build_peer(&dir, &build, &name, dim)?;
            let theirs = time_peer(&exe, n, runs)?;
            // Agreement on the first 10⁴ states, relative to the output's own scale.
            let k = (n.min(10_000)) * dim;
            let peer = peer_outputs(&exe, &x[..k], dim)?;
            let scale = y.iter().take(peer.len()).fold(0.0_f64, |a, v| a.max(v.abs()));
            let worst = y
                .iter()
                .zip(&peer)
                .map(|(a, b)| (a - b).abs() / scale)
                .fold(0.0_f64, f64::max);
            println!(
                "{name:<10} {ours:>10.2} {typed:>12.2} {theirs:>10.2} {:>12.2} {worst:>22.1e}",
                ours / theirs
            );
        }
    }
    println!("pgdsl: Subsystem::control through `dyn Subsystem` on a slice (pgdsl/peer is its ratio);");
    println!("pgdsl typed: the inherent control on `&[f64; N]`, statically dispatched");
    println!("max rel. difference: max |pgdsl − peer| / max |pgdsl| over the first 10⁴ states");
    Ok(())
}
