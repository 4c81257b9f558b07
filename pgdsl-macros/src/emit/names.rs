//! Local names in emitted functions: never shadow a user's name.

use std::collections::HashSet;

use proc_macro2::{Ident, Span};

#[derive(Clone)]
pub struct Names {
    taken: HashSet<String>,
    next_temp: usize,
}

impl Names {
    /// Names already in use: the user's declared names.
    pub fn new(user: impl IntoIterator<Item = String>) -> Self {
        Names {
            taken: user.into_iter().collect(),
            next_temp: 1,
        }
    }

    /// Reserves `preferred` (or `preferred_`, `preferred__`, … if taken).
    pub fn fresh(&mut self, preferred: &str) -> Ident {
        let mut name = preferred.to_owned();
        while self.taken.contains(&name) || is_keyword(&name) {
            name.push('_');
        }
        self.taken.insert(name.clone());
        Ident::new(&name, Span::call_site())
    }

    /// Reserves a user's own name (kept with its span so errors point at the DSL).
    pub fn user(&mut self, ident: &Ident) -> Ident {
        self.taken.insert(ident.to_string());
        ident.clone()
    }

    /// The next common-subexpression temporary `t1`, `t2`, …
    pub fn temp(&mut self) -> Ident {
        loop {
            let name = format!("t{}", self.next_temp);
            self.next_temp += 1;
            if !self.taken.contains(&name) {
                return self.fresh(&name);
            }
        }
    }
}

fn is_keyword(s: &str) -> bool {
    matches!(
        s,
        "as" | "break"
            | "const"
            | "continue"
            | "crate"
            | "else"
            | "enum"
            | "extern"
            | "false"
            | "fn"
            | "for"
            | "if"
            | "impl"
            | "in"
            | "let"
            | "loop"
            | "match"
            | "mod"
            | "move"
            | "mut"
            | "pub"
            | "ref"
            | "return"
            | "self"
            | "Self"
            | "static"
            | "struct"
            | "super"
            | "trait"
            | "true"
            | "type"
            | "unsafe"
            | "use"
            | "where"
            | "while"
            | "async"
            | "await"
            | "dyn"
            | "gen"
    )
}
