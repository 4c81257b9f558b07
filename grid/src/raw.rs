//! PSS/E `.raw` network files (revisions 32–35), read with powerio.
//!
//! Read: buses (type, base kV, `VM`, `VA`; type 4 skipped), loads (`PL + jQL`, constant
//! power), fixed shunts (`GL + jBL`), switched shunts (at their initial susceptance
//! `BINIT`), non-transformer branches (`R, X, B` and the line shunts `GI, BI, GJ, BJ`),
//! two-winding transformers (`R1-2, X1-2`, the ratio `WINDV1/WINDV2` and the angle `ANG1`,
//! referred by powerio to the system base, the magnetising admittance `MAG1 + jMAG2`),
//! generators (`ID, PG, QG, QT, QB, VS, MBASE, ZR, ZX`, `STAT`). Not read: ratings, owners,
//! areas and zones, control modes (tap and shunt regulation are frozen at the stated
//! values), remote voltage regulation (`IREG`: a generator holds its own terminal).
//! Three-winding transformers, HVDC links and static var compensators in service are rejected
//! as unsupported ([`GridError::Unsupported`](crate::GridError::Unsupported)).

use std::path::Path;

use crate::convert::Flavor;
use crate::error::Result;
use crate::model::Network;

/// Read a PSS/E `.raw` file.
pub fn read_raw(path: impl AsRef<Path>) -> Result<Network> {
    crate::import::read(path.as_ref(), Flavor::Psse)
}

const BUS: &[&str] = &[
    "I", "NAME", "BASKV", "IDE", "AREA", "ZONE", "OWNER", "VM", "VA", "NVHI", "NVLO", "EVHI", "EVLO",
];
const LOAD: &[&str] = &[
    "I", "ID", "STATUS", "AREA", "ZONE", "PL", "QL", "IP", "IQ", "YP", "YQ", "OWNER", "SCALE", "INTRPT",
];
const FIXED_SHUNT: &[&str] = &["I", "ID", "STATUS", "GL", "BL"];
const GENERATOR: &[&str] = &[
    "I", "ID", "PG", "QG", "QT", "QB", "VS", "IREG", "MBASE", "ZR", "ZX", "RT", "XT", "GTAP", "STAT",
    "RMPCT", "PT", "PB",
];
const BRANCH: &[&str] = &[
    "I", "J", "CKT", "R", "X", "B", "RATEA", "RATEB", "RATEC", "GI", "BI", "GJ", "BJ", "ST", "MET", "LEN",
];
const TRANSFORMER: [&[&str]; 5] = [
    &[
        "I", "J", "K", "CKT", "CW", "CZ", "CM", "MAG1", "MAG2", "NMETR", "NAME", "STAT",
    ],
    &[
        "R1-2", "X1-2", "SBASE1-2", "R2-3", "X2-3", "SBASE2-3", "R3-1", "X3-1", "SBASE3-1",
    ],
    &[
        "WINDV1", "NOMV1", "ANG1", "RATA1", "RATB1", "RATC1", "COD1", "CONT1", "RMA1", "RMI1", "VMA1",
        "VMI1", "NTP1", "TAB1", "CR1", "CX1",
    ],
    &["WINDV2", "NOMV2", "ANG2"],
    &["WINDV3", "NOMV3", "ANG3"],
];
/// The data sections of revisions 32 and 33, in file order.
const SECTIONS: &[&str] = &[
    "bus",
    "load",
    "fixed shunt",
    "generator",
    "branch",
    "transformer",
    "area",
    "two-terminal dc",
    "vsc dc",
    "impedance correction",
    "multi-terminal dc",
    "multi-section line",
    "zone",
    "inter-area transfer",
    "owner",
    "facts",
    "switched shunt",
];

/// A section end marker: `0`, `0 / …`, or `Q`.
fn is_terminator(line: &str) -> bool {
    let t = line.trim_start();
    t == "0" || t.starts_with("0 ") || t.starts_with("0/") || t.starts_with("0,") || t == "Q"
}

/// The line, field name and a short message for powerio's "field 2 \"7x0\" is not a finite
/// number" on the record that starts on line `line` of `text`. A transformer record spans
/// four or five lines and powerio counts the field within one of them: the line is the
/// record's line that holds the value at that position.
pub(crate) fn locate(text: &str, line: usize, message: &str) -> Option<(usize, String, String)> {
    let index: usize = message
        .split("field ")
        .nth(1)?
        .split(|c: char| !c.is_ascii_digit())
        .next()?
        .parse()
        .ok()?;
    let detail = message
        .split_once("read error: ")
        .map_or(message, |(_, d)| d)
        .trim();
    let lines: Vec<&str> = text.lines().collect();
    let value = crate::import::quoted(detail, "field", '"', '"');
    let revision: u32 = lines
        .first()?
        .split('/')
        .next()?
        .split(',')
        .nth(2)?
        .trim()
        .parse()
        .ok()?;
    let (section, row) = if line <= 3 {
        ("case identification", line - 1)
    } else {
        let mut section = 0;
        let mut start = 4;
        for (k, l) in lines.iter().enumerate().take(line - 1).skip(3) {
            if is_terminator(l) {
                section += 1;
                start = k + 2;
            }
        }
        (*SECTIONS.get(section)?, line - start)
    };
    let mut line = line;
    if let (true, Some(v)) = (section == "transformer", value) {
        let holds = |l: &str| {
            l.split(',')
                .nth(index)
                .map(|t| t.trim().trim_matches('\'').trim())
                == Some(v)
        };
        if let Some(k) = (line..line + 5).find(|&k| lines.get(k - 1).is_some_and(|l| holds(l))) {
            line = k;
        }
    }
    let names: &[&str] = match (section, revision <= 33) {
        ("case identification", _) if row == 0 => &["IC", "SBASE", "REV", "XFRRAT", "NXFRAT", "BASFRQ"],
        ("bus", true) => BUS,
        ("load", true) => LOAD,
        ("fixed shunt", true) => FIXED_SHUNT,
        ("generator", true) => GENERATOR,
        ("branch", true) => BRANCH,
        ("transformer", true) => transformer_names(&lines, line)?,
        _ => &[],
    };
    let field = names
        .get(index)
        .map_or_else(|| format!("#{}", index + 1), |n| (*n).to_string());
    let message = match value {
        Some(v) if detail.contains("not a finite number") => {
            format!("{section} record: {v:?} is not a number")
        }
        _ => format!("{section} record: {detail}"),
    };
    Some((line, field, message))
}

/// The names of the fields on `line`, a line of the transformer section: records are four
/// lines (two windings, `K = 0`) or five.
fn transformer_names(lines: &[&str], line: usize) -> Option<&'static [&'static str]> {
    // Walk back to the section start.
    let mut start = line - 1;
    while start > 0 && !is_terminator(lines[start - 1]) {
        start -= 1;
    }
    let mut k = start;
    while k < line - 1 {
        let three_winding = lines[k]
            .split(',')
            .nth(2)
            .and_then(|t| t.trim().parse::<i64>().ok())
            .is_some_and(|v| v != 0);
        let len = if three_winding { 5 } else { 4 };
        if line - 1 < k + len {
            return TRANSFORMER.get(line - 1 - k).copied();
        }
        k += len;
    }
    TRANSFORMER.first().copied()
}
