//! The documentation is self-contained: every markdown document the repository cites exists,
//! every section number `§N` cited right after a document's path names a section that the
//! document has (a `## N.` heading), and nothing cites the workshop notes outside the
//! repository.
//!
//! Scanned: every git-tracked `.rs`, `.md` and `.toml` file (`git ls-files`; without git, the
//! tree minus `target/` and hidden directories). A failure names `file:line` and the problem.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The extensions of the files that are scanned.
const SCANNED: [&str; 3] = ["rs", "md", "toml"];

/// Paths that must never be cited, built at run time so that this file does not cite them.
fn forbidden() -> Vec<String> {
    let workshop = ["sha", "red"].concat();
    vec![
        format!("../{workshop}"),
        format!("{workshop}/"),
        ["sp", "ec/"].concat(),
    ]
}

/// What the checker needs to know about the repository.
trait Repository {
    /// Whether `path` (relative to the repository root) is a file.
    fn exists(&self, path: &str) -> bool;
    /// The `## N.` section numbers of the markdown document `path`.
    fn sections(&self, path: &str) -> BTreeSet<u32>;
}

/// The working tree at the crate root.
struct Tree {
    root: PathBuf,
    cache: std::cell::RefCell<BTreeMap<String, BTreeSet<u32>>>,
}

impl Repository for Tree {
    fn exists(&self, path: &str) -> bool {
        self.root.join(path).is_file()
    }

    fn sections(&self, path: &str) -> BTreeSet<u32> {
        self.cache
            .borrow_mut()
            .entry(path.to_string())
            .or_insert_with(|| {
                std::fs::read_to_string(self.root.join(path))
                    .map(|t| section_numbers(&t))
                    .unwrap_or_default()
            })
            .clone()
    }
}

/// The numbers N of the `## N. …` headings outside fenced code blocks.
fn section_numbers(text: &str) -> BTreeSet<u32> {
    let mut fenced = false;
    let mut out = BTreeSet::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        if let Some(rest) = line.strip_prefix("## ") {
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            if !digits.is_empty() && rest[digits.len()..].starts_with('.') {
                out.insert(digits.parse().expect("digits"));
            }
        }
    }
    out
}

fn is_path_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/')
}

/// A markdown path cited on a line, and the byte offset just after it.
struct Citation {
    path: String,
    end: usize,
}

/// Every path ending in `.md` on `line` (not part of a URL, not a glob like `*.md`).
fn markdown_citations(line: &str) -> Vec<Citation> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = line[from..].find(".md") {
        let dot = from + k;
        let end = dot + 3;
        from = end;
        if line[end..]
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            continue; // `.mdx`, `.md_file`, …
        }
        let start = line[..dot]
            .char_indices()
            .rev()
            .take_while(|&(_, c)| is_path_char(c))
            .last()
            .map_or(dot, |(i, _)| i);
        let path = &line[start..end];
        let stem = path.trim_end_matches(".md").trim_start_matches(['.', '/']);
        if stem.is_empty() || stem.ends_with('/') {
            continue;
        }
        if line[..start].ends_with("://") || line[..start].ends_with(':') {
            continue; // a URL or a `scheme:` reference, not a file of this repository
        }
        out.push(Citation {
            path: path.to_string(),
            end,
        });
    }
    out
}

/// The section numbers cited right after a document: `§3`, `` ` §6``, `§4–§5`, `§1–4`,
/// `§1, §2`, `§3 and §4`, and after a markdown link target, `[text](target) §6`. A range
/// cites every section in it.
fn cited_sections(after: &str) -> Vec<u32> {
    /// `§N` (or bare `N` when `bare`) at the start of `s`: N and the rest.
    fn number(s: &str, bare: bool) -> Option<(u32, &str)> {
        let s = s.trim_start();
        let s = match s.strip_prefix('§') {
            Some(r) => r,
            None if bare => s,
            None => return None,
        };
        let digits = s.chars().take_while(char::is_ascii_digit).count();
        Some((s[..digits].parse().ok()?, &s[digits..]))
    }
    let Some((first, mut rest)) = number(after.trim_start_matches(['`', ')', ']']), false) else {
        return Vec::new();
    };
    let mut out = vec![first];
    loop {
        let next = rest.trim_start();
        if let Some(r) = next.strip_prefix(['–', '—', '-']) {
            match number(r, true) {
                Some((m, r)) => {
                    let from = out.last().copied().unwrap_or(m);
                    out.extend((from + 1)..=m);
                    rest = r;
                }
                None => break,
            }
        } else if let Some(r) = next
            .strip_prefix([',', '/'])
            .or_else(|| next.strip_prefix("and "))
        {
            match number(r, false) {
                Some((m, r)) => {
                    out.push(m);
                    rest = r;
                }
                None => break,
            }
        } else {
            break;
        }
    }
    out
}

/// Resolves a cited path: relative to the citing file's directory, then to the root.
fn resolve(repo: &dyn Repository, file: &str, cited: &str) -> Option<String> {
    let dir = Path::new(file).parent().unwrap_or(Path::new(""));
    let candidates = [dir.join(cited), PathBuf::from(cited)];
    candidates.iter().find_map(|c| {
        let normal = normalize(c)?;
        repo.exists(&normal).then_some(normal)
    })
}

/// `a/./b/../c` → `a/c` (a leading `/` is dropped); `None` if it climbs above the root.
fn normalize(p: &Path) -> Option<String> {
    use std::path::Component;
    let mut parts: Vec<&str> = Vec::new();
    for c in p.components() {
        match c {
            Component::Prefix(_) | Component::RootDir | Component::CurDir => {}
            Component::ParentDir => {
                parts.pop()?;
            }
            Component::Normal(s) => parts.push(s.to_str()?),
        }
    }
    Some(parts.join("/"))
}

/// Every problem of one file's text, as `file:line: …`.
fn check_text(repo: &dyn Repository, file: &str, text: &str) -> Vec<String> {
    let forbidden = forbidden();
    let mut problems = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let at = format!("{file}:{}", k + 1);
        for bad in &forbidden {
            let cites = line.match_indices(bad.as_str()).any(|(i, _)| {
                // A whole path component, not the tail of a longer name.
                !line[..i]
                    .chars()
                    .next_back()
                    .is_some_and(|c| c.is_ascii_alphanumeric() || c == '_')
            });
            if cites {
                problems.push(format!(
                    "{at}: cites `{bad}` — the workshop notes are not part of the repository; cite docs/ instead"
                ));
            }
        }
        for c in markdown_citations(line) {
            let Some(doc) = resolve(repo, file, &c.path) else {
                problems.push(format!("{at}: cites `{}`, which does not exist", c.path));
                continue;
            };
            let cited = cited_sections(&line[c.end..]);
            if cited.is_empty() {
                continue;
            }
            let have = repo.sections(&doc);
            for n in cited {
                if !have.contains(&n) {
                    problems.push(format!(
                        "{at}: cites `{} §{n}`, but {doc} has no `## {n}.` heading (it has {:?})",
                        c.path, have
                    ));
                }
            }
        }
    }
    problems
}

/// The files to scan, relative to the root.
fn scanned_files(root: &Path) -> Vec<String> {
    let git = Command::new("git")
        .arg("ls-files")
        .arg("-z")
        .current_dir(root)
        .output();
    let mut files: Vec<String> = match git {
        Ok(out) if out.status.success() => String::from_utf8_lossy(&out.stdout)
            .split('\0')
            .filter(|s| !s.is_empty())
            .map(str::to_string)
            .collect(),
        _ => {
            let mut all = Vec::new();
            walk(root, root, &mut all);
            all
        }
    };
    files.retain(|f| {
        Path::new(f)
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| SCANNED.contains(&e))
            && root.join(f).is_file()
    });
    files.sort();
    files
}

fn walk(root: &Path, dir: &Path, out: &mut Vec<String>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        if p.is_dir() {
            if name != "target" && !name.starts_with('.') {
                walk(root, &p, out);
            }
        } else if let Ok(rel) = p.strip_prefix(root) {
            out.push(rel.to_string_lossy().replace('\\', "/"));
        }
    }
}

#[test]
fn every_citation_in_the_repository_resolves() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let repo = Tree {
        root: root.clone(),
        cache: Default::default(),
    };
    let files = scanned_files(&root);
    assert!(
        files.iter().any(|f| f == "README.md") && files.iter().any(|f| f.ends_with(".rs")),
        "found no files to scan under {}",
        root.display()
    );
    let mut problems = Vec::new();
    let mut citations = 0;
    for f in &files {
        let text = std::fs::read_to_string(root.join(f)).unwrap_or_default();
        citations += text.lines().map(|l| markdown_citations(l).len()).sum::<usize>();
        problems.extend(check_text(&repo, f, &text));
    }
    assert!(
        citations > 0,
        "no markdown citation found: the scan is not working"
    );
    assert!(
        problems.is_empty(),
        "{} broken citation(s) in {} files:\n{}",
        problems.len(),
        files.len(),
        problems.join("\n")
    );
}

#[test]
fn the_cited_documents_have_their_sections() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let repo = Tree {
        root,
        cache: Default::default(),
    };
    assert_eq!(repo.sections("docs/theory.md"), (1..=9).collect());
    assert_eq!(repo.sections("docs/plant.md"), (1..=5).collect());
}

/// A repository in memory, for the checker's own tests.
struct Fake {
    docs: BTreeMap<&'static str, &'static str>,
}

impl Repository for Fake {
    fn exists(&self, path: &str) -> bool {
        self.docs.contains_key(path)
    }

    fn sections(&self, path: &str) -> BTreeSet<u32> {
        self.docs
            .get(path)
            .map(|t| section_numbers(t))
            .unwrap_or_default()
    }
}

fn fake() -> Fake {
    Fake {
        docs: BTreeMap::from([
            ("README.md", "# Title\n"),
            (
                "docs/theory.md",
                "# T\n## 1. One\n## 2. Two\n```\n## 7. fenced, not a section\n```\n## 3. Three\n",
            ),
            ("docs/plant.md", "## 1. A\n## 2. B\n"),
            ("docs/cases.md", "## Results\n"),
        ]),
    }
}

#[test]
fn the_checker_accepts_good_citations() {
    let repo = fake();
    let good = [
        "see docs/theory.md §3 and `docs/plant.md` §2.",
        "(docs/theory.md §1–§3), (docs/theory.md §2, step r+1), docs/plant.md §1–2",
        "docs/theory.md §1, §2 and §3; [cases](docs/cases.md#results); [up](../README.md)",
        "the README.md; https://example.org/other/missing.md; files `*.md`; a .mdx file",
        "§6 alone cites nothing; docs/cases.md has no numbered sections and none is cited",
        "Arc<Mutex<T>> is shared; a respec/ is no citation either",
    ];
    for (k, line) in good.iter().enumerate() {
        let problems = check_text(&repo, "docs/cases.md", line);
        assert!(problems.is_empty(), "good line {k} flagged: {problems:?}");
    }
}

#[test]
fn the_checker_catches_bad_citations() {
    let repo = fake();
    let workshop = ["sha", "red"].concat();
    let notes = ["sp", "ec"].concat();
    // (line, what the problem must mention)
    let bad: Vec<(String, &str)> = vec![
        (format!("see docs/{}.md for details", "missing"), "docs/missing"),
        (format!("as in {}.md §2", "synthesis"), "synthesis"),
        (format!("[link]({}.md)", "docs/nowhere"), "docs/nowhere"),
        ("docs/theory.md §4".to_string(), "docs/theory.md §4"),
        (
            "`docs/plant.md` §3 and docs/theory.md §2".to_string(),
            "docs/plant.md §3",
        ),
        ("docs/plant.md §1–§3".to_string(), "docs/plant.md §3"),
        ("[the plant](../docs/plant.md) §1–§3".to_string(), "§3"),
        (format!("docs/theory.md §2, §{}", 9), "§9"),
        (format!("docs/theory.md §{} (only inside a code fence)", 7), "§7"),
        (format!("the notes in ../{workshop}/{notes}/plant"), "workshop"),
        (format!("copied from {workshop}/paper"), "workshop"),
        (format!("see {notes}/ambiguities"), "workshop"),
    ];
    for (line, needle) in &bad {
        let text = format!("first line\n{line}\n");
        let problems = check_text(&repo, "src/lib.rs", &text);
        assert!(
            problems
                .iter()
                .any(|p| p.starts_with("src/lib.rs:2: ") && p.contains(needle)),
            "bad line `{line}` not caught with `{needle}` at src/lib.rs:2: {problems:?}"
        );
    }
}

#[test]
fn section_ranges_are_parsed() {
    assert_eq!(cited_sections(" §3."), vec![3]);
    assert_eq!(cited_sections("` §6: line"), vec![6]);
    assert_eq!(cited_sections(" §4–§5."), vec![4, 5]);
    assert_eq!(cited_sections(" §1–4"), vec![1, 2, 3, 4]);
    assert_eq!(cited_sections(" §2, step r+1"), vec![2]);
    assert_eq!(cited_sections(" §4 and docs/theory.md §3"), vec![4]);
    assert_eq!(cited_sections(" §1, §2 and §3"), vec![1, 2, 3]);
    assert_eq!(cited_sections(") §2–§4 of it"), vec![2, 3, 4]);
    assert_eq!(cited_sections(" (see below)"), Vec::<u32>::new());
}
