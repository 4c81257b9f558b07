//! The macro expansion of every model of `systems` (`cargo bench -p pgdsl-macros --bench
//! expansion`): `expand::expand` on each `backstepping!` invocation of `systems/src/models`,
//! from the token stream to the items and their formatted `SOURCE`.
//!
//! A proc-macro crate exports only its macros, so this bench compiles the pipeline's modules
//! itself, by path, at its root (where `crate::sym`, `crate::ast`, … resolve as in the crate),
//! and reads the models through the same `models.rs` as the unit tests.

// Cargo compiles a `harness = false` bench with `--cfg test` but without the test harness, so
// the `#[cfg(test)]` unit tests inside `partial` and `sym` come along with their `#[test]`
// functions stripped: their helpers, imports and test-only arena methods are unused here (and
// checked by the crate's own builds). Hence the two `allow`s below.
#[path = "../src/ast.rs"]
mod ast;
#[path = "../src/check/mod.rs"]
mod check;
#[path = "../src/emit/mod.rs"]
mod emit;
#[path = "../src/errors.rs"]
mod errors;
#[path = "../src/expand.rs"]
mod expand;
#[path = "../src/fallback.rs"]
mod fallback;
#[path = "../src/kw.rs"]
mod kw;
#[path = "../src/lower/mod.rs"]
mod lower;
#[path = "../src/models.rs"]
mod models;
#[path = "../src/parse.rs"]
mod parse;
#[path = "../src/partial/mod.rs"]
#[allow(dead_code, unused_imports)]
mod partial;
#[path = "../src/share.rs"]
mod share;
#[path = "../src/sym/mod.rs"]
#[allow(dead_code, unused_imports)]
mod sym;
#[path = "../src/synth/mod.rs"]
mod synth;

use divan::Bencher;

fn main() {
    divan::main();
}

/// The names of the models, in the order of their files.
fn model_names() -> Vec<String> {
    models::model_invocations()
        .into_iter()
        .map(|(name, _)| name)
        .collect()
}

/// One expansion of the model `name`, on one thread as in the compiler; the clone of its input
/// is not timed. ChainR4 takes most of a second, hence the few samples.
#[divan::bench(args = model_names(), sample_count = 10, sample_size = 1)]
fn expand(bencher: Bencher, name: &str) {
    let tokens = models::model(name);
    bencher
        .with_inputs(|| tokens.clone())
        .bench_local_values(expand::expand);
}
