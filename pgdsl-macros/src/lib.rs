//! The `backstepping!` DSL.
use proc_macro::TokenStream;

/// Placeholder until the pipeline lands.
#[proc_macro]
pub fn backstepping(input: TokenStream) -> TokenStream {
    let _ = input;
    TokenStream::new()
}
