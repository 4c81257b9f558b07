//! The `backstepping!` invocations of the model files of `systems`, read from
//! the files themselves: the inputs of the pipeline tests (`tests`) and of the
//! expansion bench (`benches/expansion.rs`, which includes this file by path).

use proc_macro2::{TokenStream, TokenTree};

/// Every `backstepping! { … }` invocation in the model files of `systems`,
/// as (system name, macro input), in file order: the tests and the bench
/// expand the real models, not copies.
pub fn model_invocations() -> Vec<(String, TokenStream)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../systems/src/models");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("systems/src/models")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    files.sort();
    let mut out = Vec::new();
    for file in files {
        let text = std::fs::read_to_string(&file).expect("readable");
        let tokens: Vec<TokenTree> = text.parse::<TokenStream>().expect("lexes").into_iter().collect();
        for w in tokens.windows(3) {
            if let (TokenTree::Ident(i), TokenTree::Punct(p), TokenTree::Group(g)) = (&w[0], &w[1], &w[2])
                && i == "backstepping"
                && p.as_char() == '!'
            {
                let system: crate::ast::System = syn::parse2(g.stream()).expect("a model parses");
                out.push((system.name.to_string(), g.stream()));
            }
        }
    }
    out
}

/// The macro input of the model `name`.
pub fn model(name: &str) -> TokenStream {
    model_invocations()
        .into_iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no model `{name}` in systems/src/models"))
        .1
}
