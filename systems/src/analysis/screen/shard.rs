//! Shards of a screening and their merge. Shard `K/N` (1-based `K`) covers the contingencies
//! `i` with `i mod N = K − 1`: round-robin, so neighbouring circuits (often of one area and of
//! similar cost) spread over the shards and every shard has `⌊L/N⌋` or `⌈L/N⌉` of the `L`.
//! [`merge`] checks that the shards are of one screening (equal [`ScreenIdentity`]), that no
//! shard's rows were edited after it was written (each shard carries a digest of its rows,
//! [`rows_digest`]) and that every row's values are ones a search can give ([`row_problem`]),
//! that they cover every index exactly once, and returns the rows in list order: the
//! [`Screening`] of one run. With the scenario at hand, [`check_contingencies`] also compares
//! each row's circuit with the contingency list recomputed from it.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::{
    AT_SCENARIO_FAILED, Contingency, ControllerCct, Outcome, Row, Screen, ScreenIdentity, Screening, Status,
};
use crate::cases::Case;

/// The `format` of a shard file; a file with another is not merged.
pub const SHARD_FORMAT: &str = "pgdsl-screen-shard/3";

/// The K-th of N slices of a contingency list (`1 ≤ k ≤ n`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardSpec {
    pub k: usize,
    pub n: usize,
}

/// A `--shard` value that is not `K/N` with `1 ≤ K ≤ N`.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("--shard `{given}`: {problem}")]
pub struct ShardSpecError {
    pub given: String,
    pub problem: String,
}

impl ShardSpec {
    /// Parses `K/N`.
    pub fn parse(given: &str) -> Result<Self, ShardSpecError> {
        let fail = |problem: &str| ShardSpecError {
            given: given.into(),
            problem: problem.into(),
        };
        let (k, n) = given
            .split_once('/')
            .ok_or_else(|| fail("expected K/N, e.g. 2/8 for the second of eight shards"))?;
        let number = |s: &str, what: &str| {
            s.trim()
                .parse::<usize>()
                .map_err(|_| fail(&format!("{what} `{s}` is not a whole number")))
        };
        let (k, n) = (number(k, "K")?, number(n, "N")?);
        if n == 0 {
            return Err(fail("N must be at least 1"));
        }
        if !(1..=n).contains(&k) {
            return Err(fail(&format!("K counts from 1 and must lie in 1..={n}, got {k}")));
        }
        Ok(Self { k, n })
    }

    /// The indices of a list of `total` this shard covers, increasing.
    pub fn indices(&self, total: usize) -> Vec<usize> {
        (self.k - 1..total).step_by(self.n.max(1)).collect()
    }
}

/// A shard file: what screening it belongs to, which indices it covers, their rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shard {
    pub format: String,
    pub identity: ScreenIdentity,
    pub shard: ShardSpec,
    pub indices: Vec<usize>,
    pub rows: Vec<Row>,
    /// [`rows_digest`] of `rows` when the shard was written.
    pub rows_digest: String,
}

/// FNV-1a (64 bit, hex) over the JSON of `rows` (which round-trips every float): a row edited
/// after the shard was written no longer matches the shard's own digest.
pub fn rows_digest(rows: &[Row]) -> String {
    let bytes = serde_json::to_vec(rows).unwrap_or_default();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Why a row's values are none a search of `identity` can give, if they are not: a CCT
/// outside `[0, upper]`, a bracket wider than the tolerance or upside down, a status without
/// its values, other controllers than the identity's.
pub fn row_problem(row: &Row, identity: &ScreenIdentity) -> Option<String> {
    let Outcome::Studied { controllers } = &row.outcome else {
        return None;
    };
    let names: Vec<&str> = controllers.iter().map(|c| c.controller.as_str()).collect();
    if names != identity.controllers {
        return Some(format!(
            "its controllers {names:?} are not the screening's {:?}",
            identity.controllers
        ));
    }
    let o = &identity.options;
    let within = |v: f64| v.is_finite() && (0.0..=o.upper).contains(&v);
    controllers.iter().find_map(|c: &ControllerCct| {
        let bad = |what: &str| Some(format!("{}: {what}", c.controller));
        match (c.status, c.at_scenario) {
            (Status::Failed, Some(_)) => return bad("a failed search with a run at the scenario's duration"),
            (Status::Failed, None) => {}
            (_, None)
                if c.problem
                    .as_deref()
                    .is_some_and(|p| p.starts_with(AT_SCENARIO_FAILED)) => {}
            (_, None) => return bad("no run at the scenario's fault duration"),
            (_, Some(_)) if c.problem.is_some() => {
                return bad("a run at the scenario's fault duration and a problem");
            }
            (_, Some(a)) => {
                let consistent = match a.settling_time {
                    Some(t) => a.settled && t.is_finite() && t >= 0.0,
                    None => !a.settled,
                };
                if !consistent || (a.settled && !a.stable) {
                    return bad(&format!("{a:?} at the scenario's duration: not what a run gives"));
                }
            }
        }
        match (c.status, c.cct, c.unstable_from) {
            (Status::Found, Some(cct), Some(u)) => {
                if !(within(cct) && within(u) && cct < u) {
                    bad(&format!(
                        "CCT {cct} s and unstable from {u} s: need 0 ≤ CCT < unstable ≤ upper = {} s",
                        o.upper
                    ))
                } else if u - cct > o.tolerance * (1.0 + 1e-9) && u - cct > o.upper / o.scan as f64 {
                    bad(&format!(
                        "the bracket [{cct}, {u}] s is wider than the tolerance {} s",
                        o.tolerance
                    ))
                } else if c.runs == 0 {
                    bad("a CCT found in no run")
                } else {
                    None
                }
            }
            (Status::AtLeastUpper, Some(cct), None) if within(cct) && c.runs > 0 => None,
            (Status::UnstableWithoutFault, None, Some(u)) if u == 0.0 && c.runs > 0 => None,
            (Status::Failed, None, None) if c.problem.is_some() => None,
            (status, cct, u) => bad(&format!(
                "status {} with CCT {cct:?} and unstable-from {u:?}: not what a search gives",
                status.name()
            )),
        }
    })
}

/// Each row's contingency against the list recomputed from the scenario: the first row whose
/// circuit, end or bus differs, as `(index, what the row says, what the list says)`.
pub fn check_contingencies(rows: &[Row], list: &[Contingency]) -> Option<(usize, String, String)> {
    rows.iter().find_map(|r| {
        let i = r.contingency.index;
        let say = |c: &Contingency| format!("{} at its {} end (bus {})", c.line, c.end.name(), c.bus);
        match list.get(i) {
            Some(c) if c == &r.contingency => None,
            Some(c) => Some((i, say(&r.contingency), say(c))),
            None => Some((i, say(&r.contingency), "no such contingency".into())),
        }
    })
}

/// Why shards do not merge into one screening. `file` is the label the caller gave the
/// shard (its path).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MergeError {
    #[error("no shard files given")]
    NoShards,
    #[error("{file}: not a screening shard (format `{found}`, expected `{SHARD_FORMAT}`)")]
    Format { file: String, found: String },
    #[error("{file}: a shard of another screening than {first}: `{field}` differs ({theirs} against {ours})")]
    Mismatch {
        file: String,
        first: String,
        field: &'static str,
        theirs: String,
        ours: String,
    },
    #[error("{file}: {problem}")]
    Inconsistent { file: String, problem: String },
    #[error(
        "the shards do not cover the {total} contingencies exactly once: {}",
        coverage(missing, duplicate)
    )]
    Coverage {
        total: usize,
        missing: Vec<usize>,
        /// Indices covered more than once, with the files covering them.
        duplicate: Vec<(usize, Vec<String>)>,
    },
}

/// `missing 3, 7–9; index 4 twice (a.json, b.json)`, the first few of each.
fn coverage(missing: &[usize], duplicate: &[(usize, Vec<String>)]) -> String {
    const SHOWN: usize = 10;
    let mut parts = Vec::new();
    if !missing.is_empty() {
        let more = missing.len().saturating_sub(SHOWN);
        let mut s = format!(
            "missing {} index(es): {}",
            missing.len(),
            ranges(&missing[..missing.len().min(SHOWN)])
        );
        if more > 0 {
            s += &format!(", … ({more} more)");
        }
        parts.push(s);
    }
    if !duplicate.is_empty() {
        let shown: Vec<String> = duplicate
            .iter()
            .take(SHOWN)
            .map(|(i, files)| format!("{i} in {}", files.join(", ")))
            .collect();
        let more = duplicate.len().saturating_sub(SHOWN);
        let mut s = format!(
            "{} index(es) covered more than once: {}",
            duplicate.len(),
            shown.join("; ")
        );
        if more > 0 {
            s += &format!("; … ({more} more)");
        }
        parts.push(s);
    }
    parts.join("; ")
}

/// `0, 3–5, 9` of increasing indices.
fn ranges(v: &[usize]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut k = 0;
    while k < v.len() {
        let mut j = k;
        while j + 1 < v.len() && v[j + 1] == v[j] + 1 {
            j += 1;
        }
        out.push(if j == k {
            v[k].to_string()
        } else {
            format!("{}–{}", v[k], v[j])
        });
        k = j + 1;
    }
    out.join(", ")
}

/// The first field in which two identities differ, with both values.
fn difference(a: &ScreenIdentity, b: &ScreenIdentity) -> Option<(&'static str, String, String)> {
    let fields: [(&'static str, String, String); 10] = [
        (
            "scenario",
            a.scenario.display().to_string(),
            b.scenario.display().to_string(),
        ),
        ("name", a.name.clone(), b.name.clone()),
        ("title", a.title.clone(), b.title.clone()),
        ("fingerprint", a.fingerprint.clone(), b.fingerprint.clone()),
        ("controllers", a.controllers.join(","), b.controllers.join(",")),
        ("options", format!("{:?}", a.options), format!("{:?}", b.options)),
        ("lines", format!("{:?}", a.lines), format!("{:?}", b.lines)),
        ("t_on_s", a.t_on_s.to_string(), b.t_on_s.to_string()),
        (
            "post_clearing_s",
            a.post_clearing_s.to_string(),
            b.post_clearing_s.to_string(),
        ),
        (
            "contingencies",
            a.contingencies.to_string(),
            b.contingencies.to_string(),
        ),
    ];
    let found = fields.into_iter().find(|(_, x, y)| x != y);
    // A field added to the identity but not above still keeps unequal shards apart.
    match found {
        None if a != b => Some(("identity", format!("{a:?}"), format!("{b:?}"))),
        found => found,
    }
}

/// The screening the shards make up: `shards` are `(label, shard)`, the label naming the
/// shard in errors. Checks, in order: a shard at all; every shard's format; every identity
/// equal to the first's; each shard's rows are its indices, in range; every index covered
/// exactly once.
pub fn merge(shards: Vec<(String, Shard)>) -> Result<Screening, MergeError> {
    let Some((first_file, first)) = shards.first() else {
        return Err(MergeError::NoShards);
    };
    let identity = first.identity.clone();
    let first_file = first_file.clone();
    let total = identity.contingencies;
    let mut covered: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    let mut rows = Vec::with_capacity(total);
    for (file, shard) in shards {
        if shard.format != SHARD_FORMAT {
            return Err(MergeError::Format {
                file,
                found: shard.format,
            });
        }
        if let Some((field, theirs, ours)) = difference(&shard.identity, &identity) {
            return Err(MergeError::Mismatch {
                file,
                first: first_file,
                field,
                theirs,
                ours,
            });
        }
        if rows_digest(&shard.rows) != shard.rows_digest {
            return Err(MergeError::Inconsistent {
                file,
                problem: format!(
                    "its rows were edited after it was written (their digest is {}, the shard's own {})",
                    rows_digest(&shard.rows),
                    shard.rows_digest
                ),
            });
        }
        if let Some((row, problem)) = shard
            .rows
            .iter()
            .find_map(|r| row_problem(r, &identity).map(|p| (r.contingency.index, p)))
        {
            return Err(MergeError::Inconsistent {
                file,
                problem: format!("row {row}: {problem}"),
            });
        }
        let listed: Vec<usize> = shard.rows.iter().map(|r| r.contingency.index).collect();
        if listed != shard.indices {
            return Err(MergeError::Inconsistent {
                file,
                problem: "its rows are not the indices it lists".into(),
            });
        }
        if let Some(&i) = shard.indices.iter().find(|&&i| i >= total) {
            return Err(MergeError::Inconsistent {
                file,
                problem: format!("index {i} lies beyond the {total} contingencies"),
            });
        }
        for &i in &shard.indices {
            covered.entry(i).or_default().push(file.clone());
        }
        rows.extend(shard.rows);
    }
    let missing: Vec<usize> = (0..total).filter(|i| !covered.contains_key(i)).collect();
    let duplicate: Vec<(usize, Vec<String>)> = covered.into_iter().filter(|(_, f)| f.len() > 1).collect();
    if !missing.is_empty() || !duplicate.is_empty() {
        return Err(MergeError::Coverage {
            total,
            missing,
            duplicate,
        });
    }
    rows.sort_by_key(|r| r.contingency.index);
    Ok(Screening { identity, rows })
}

/// The merged rows of `pgdsl merge` against the contingency list of the scenario they name, recomputed: an
/// error when a row's circuit differs; a warning when the scenario is not here or has changed
/// since (then only the shards' own digests vouch for the rows).
pub fn recheck(screening: &Screening) -> Result<Option<String>, MergeError> {
    let id = &screening.identity;
    let unchecked = |why: String| {
        Ok(Some(format!(
            "{why}: the rows' circuits were checked against the shards' own digests only, not against the scenario's contingency list"
        )))
    };
    let case = match Case::load(&id.scenario) {
        Ok(case) => case,
        Err(e) => {
            return unchecked(format!(
                "the scenario {} cannot be read here ({e})",
                id.scenario.display()
            ));
        }
    };
    let screen = match Screen::new(case, id.options, id.lines.as_deref()) {
        Ok(s) => s,
        Err(e) => return unchecked(format!("{}: {e}", id.scenario.display())),
    };
    if screen.identity().fingerprint != id.fingerprint {
        return unchecked(format!(
            "the scenario {} (or a file it names) has changed since the shards were computed",
            id.scenario.display()
        ));
    }
    if let Some((index, row, list)) = check_contingencies(&screening.rows, &screen.contingencies) {
        return Err(MergeError::Inconsistent {
            file: id.scenario.display().to_string(),
            problem: format!("contingency {index}: the shards say {row}, the scenario's list {list}"),
        });
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::super::{AtScenario, End, ScreenOptions};
    use super::*;

    fn identity() -> ScreenIdentity {
        ScreenIdentity {
            scenario: "s.toml".into(),
            name: "s".into(),
            title: "s".into(),
            fingerprint: "0".into(),
            controllers: vec!["derived".into()],
            options: ScreenOptions::default(),
            lines: None,
            t_on_s: 0.1,
            post_clearing_s: 9.85,
            contingencies: 1,
            warnings: vec![],
        }
    }

    fn row(at_scenario: Option<AtScenario>, problem: Option<&str>) -> Row {
        Row {
            contingency: Contingency {
                index: 0,
                line: "1-2".into(),
                end: End::From,
                bus: "1".into(),
            },
            outcome: Outcome::Studied {
                controllers: vec![ControllerCct {
                    controller: "derived".into(),
                    status: Status::AtLeastUpper,
                    cct: Some(1.0),
                    unstable_from: None,
                    non_monotonic: false,
                    runs: 11,
                    problem: problem.map(str::to_string),
                    at_scenario,
                }],
            },
        }
    }

    /// A CCT whose run at the scenario's duration failed keeps its CCT and says why; a row
    /// without that run and without the reason, or with an impossible one, is refused.
    #[test]
    fn the_run_at_the_scenario_s_duration_is_checked_and_its_failure_kept() {
        let id = identity();
        let settled = AtScenario {
            stable: true,
            settled: true,
            settling_time: Some(3.0),
        };
        assert_eq!(row_problem(&row(Some(settled), None), &id), None);
        let failed = format!("{AT_SCENARIO_FAILED}the solver gave up");
        let kept = row(None, Some(&failed));
        assert_eq!(row_problem(&kept, &id), None);
        assert!(kept.note().contains("the solver gave up"), "{}", kept.note());
        assert!(row_problem(&row(None, None), &id).is_some());
        let unsettled_with_time = AtScenario {
            settled: false,
            ..settled
        };
        assert!(row_problem(&row(Some(unsettled_with_time), None), &id).is_some());
        let lost_but_settled = AtScenario {
            stable: false,
            ..settled
        };
        assert!(row_problem(&row(Some(lost_but_settled), None), &id).is_some());
    }

    #[test]
    fn shards_are_round_robin_and_cover_the_list_once() {
        let total = 10;
        let mut all: Vec<usize> = (1..=3)
            .flat_map(|k| ShardSpec { k, n: 3 }.indices(total))
            .collect();
        assert_eq!(ShardSpec { k: 1, n: 3 }.indices(total), [0, 3, 6, 9]);
        assert_eq!(ShardSpec { k: 3, n: 3 }.indices(total), [2, 5, 8]);
        all.sort();
        assert_eq!(all, (0..total).collect::<Vec<_>>());
        // More shards than contingencies: the last shards are empty.
        assert!(ShardSpec { k: 5, n: 5 }.indices(3).is_empty());
    }

    #[test]
    fn shard_specs_parse_or_say_why_not() {
        assert_eq!(ShardSpec::parse("2/8"), Ok(ShardSpec { k: 2, n: 8 }));
        for bad in ["0/3", "4/3", "1/0", "3", "a/3", "1/-2"] {
            assert!(ShardSpec::parse(bad).is_err(), "{bad}");
        }
        let e = ShardSpec::parse("0/3").unwrap_err().to_string();
        assert!(e.contains("counts from 1"), "{e}");
    }

    #[test]
    fn index_ranges_are_compact() {
        assert_eq!(ranges(&[0, 3, 4, 5, 9]), "0, 3–5, 9");
        assert_eq!(ranges(&[]), "");
    }
}
