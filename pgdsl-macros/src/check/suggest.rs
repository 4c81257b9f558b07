//! "Did you mean …?": the nearest declared name to a typo.

use std::collections::BTreeMap;

use super::Role;

/// "undeclared symbol `gama`", with a suggestion when a declared name is close.
pub(super) fn undeclared(name: &str, roles: &BTreeMap<String, Role>) -> String {
    match nearest(name, roles.keys()) {
        Some(k) => format!("undeclared symbol `{name}` (did you mean `{k}`?)"),
        None => format!("undeclared symbol `{name}`"),
    }
}

/// The candidate closest to `name`, if it is a plausible typo of it
/// (at most two edits, and fewer edits than the candidate has letters).
pub fn nearest<T: ToString>(name: &str, candidates: impl IntoIterator<Item = T>) -> Option<String> {
    candidates
        .into_iter()
        .map(|k| k.to_string())
        .map(|k| (edit_distance(name, &k), k))
        .filter(|(d, k)| *d <= 2 && *d < k.chars().count())
        .min()
        .map(|(_, k)| k)
}

/// Levenshtein distance.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}
