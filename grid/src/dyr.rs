//! A tolerant reader of PSS/E `.dyr` dynamic data.
//!
//! A `.dyr` file is a sequence of records, each `IBUS 'MODEL' ID value … /`, free format over
//! any number of lines. This reader keeps the machine models GENCLS, GENROU and GENSAL and the
//! governors TGOV1 and IEEEG1; every other record (exciters, stabilisers, and records that are
//! not PSS/E at all, such as ANDES's `Line 'Toggle' Line_8 2.0 /` event records) is counted by
//! model name and reported in [`DyrData::unused_warning`], never an error. A record of a model
//! it keeps must be complete and numeric: a bad value is a [`GridError::Parse`] naming the file,
//! the line and the field.
//!
//! Why by hand: powerio 0.11's `parse_dyr` rejects a whole file on the first record it does
//! not know, and the shipped ANDES files end with such records.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::{GridError, Result};

/// Machine data as the record states them, per unit on the machine base (MBASE).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum MachineData {
    /// GENCLS: classical machine (constant voltage behind ZSORCE).
    Gencls { h: f64, d: f64 },
    /// GENROU (round rotor) or GENSAL (salient pole): the transient-level constants this crate
    /// uses. `tq0p` and `xqp` are `None` for GENSAL, which has no q-axis transient circuit.
    Detailed {
        model: &'static str,
        td0p: f64,
        tq0p: Option<f64>,
        h: f64,
        d: f64,
        xd: f64,
        xq: f64,
        xdp: f64,
        xqp: Option<f64>,
    },
}

/// A machine record of a `.dyr` file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MachineRecord {
    pub bus: usize,
    pub id: String,
    /// The line the record starts on.
    pub line: usize,
    pub data: MachineData,
}

/// Governor data as the record states them (per unit on MBASE).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum GovernorData {
    /// TGOV1: droop `R`, valve `T1`, limits, reheat lead-lag `T2/T3`, damping `Dt`.
    Tgov1 {
        r: f64,
        t1: f64,
        vmax: f64,
        vmin: f64,
        t2: f64,
        t3: f64,
        dt: f64,
    },
    /// IEEEG1: gain `K = 1/R`, lead-lag `T1/T2`, servo `T3`, rate and valve limits, steam
    /// chest `T4`, reheaters `T5..T7` and the stage fractions `K1..K8`.
    Ieeeg1 {
        k: f64,
        t1: f64,
        t2: f64,
        t3: f64,
        pmax: f64,
        pmin: f64,
        t4: f64,
        /// `K1..K8`, index 0 = K1.
        fractions: [f64; 8],
    },
}

/// A governor record of a `.dyr` file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GovernorRecord {
    pub bus: usize,
    pub id: String,
    pub line: usize,
    pub data: GovernorData,
}

/// The records of one `.dyr` file this crate uses, and a count of the others.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DyrData {
    pub file: PathBuf,
    pub machines: Vec<MachineRecord>,
    pub governors: Vec<GovernorRecord>,
    /// Records not used, by model name.
    pub unused: BTreeMap<String, usize>,
}

impl DyrData {
    /// One line naming every unused record type with its count, e.g.
    /// `unused .dyr records: IEEEX1 ×4, Toggle ×1 (ANDES event record)`; `None` if all were used.
    pub fn unused_warning(&self) -> Option<String> {
        unused_line(&self.unused)
    }
}

/// `unused .dyr records: A ×n, B ×m`, or `None` for an empty map.
pub(crate) fn unused_line(unused: &BTreeMap<String, usize>) -> Option<String> {
    if unused.is_empty() {
        return None;
    }
    let parts: Vec<String> = unused
        .iter()
        .map(|(name, n)| {
            let note = if name.eq_ignore_ascii_case("toggle") {
                " (ANDES event record)"
            } else {
                ""
            };
            format!("{name} ×{n}{note}")
        })
        .collect();
    Some(format!("unused .dyr records: {}", parts.join(", ")))
}

/// Read a `.dyr` file.
pub fn read_dyr(path: impl AsRef<Path>) -> Result<DyrData> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| GridError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_dyr(&text, path)
}

/// Parse `.dyr` text; `file` names it in errors.
pub fn parse_dyr(text: &str, file: &Path) -> Result<DyrData> {
    let mut data = DyrData {
        file: file.to_path_buf(),
        machines: Vec::new(),
        governors: Vec::new(),
        unused: BTreeMap::new(),
    };
    for record in records(text) {
        read_record(&record, file, &mut data)?;
    }
    Ok(data)
}

#[derive(Debug)]
struct Token<'a> {
    text: &'a str,
    line: usize,
}

/// Split the text into records: tokens (whitespace or comma separated, quoted strings kept
/// whole) up to each `/`. A trailing record without `/` is kept too.
fn records(text: &str) -> Vec<Vec<Token<'_>>> {
    let mut out = Vec::new();
    let mut current = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line_no = n + 1;
        let bytes = line.as_bytes();
        let mut i = 0;
        while i < bytes.len() {
            let c = bytes[i];
            if c == b'/' {
                if bytes.get(i + 1) == Some(&b'/') && current.is_empty() {
                    break; // a `//` comment line
                }
                out.push(std::mem::take(&mut current));
                i += 1;
            } else if c == b'\'' || c == b'"' {
                let end = line[i + 1..].find(c as char).map_or(line.len(), |e| i + 1 + e);
                current.push(Token {
                    text: &line[i + 1..end],
                    line: line_no,
                });
                i = end + 1;
            } else if c.is_ascii_whitespace() || c == b',' {
                i += 1;
            } else {
                let start = i;
                while i < bytes.len()
                    && !bytes[i].is_ascii_whitespace()
                    && !matches!(bytes[i], b',' | b'/' | b'\'' | b'"')
                {
                    i += 1;
                }
                current.push(Token {
                    text: &line[start..i],
                    line: line_no,
                });
            }
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

const GENCLS: &[&str] = &["H", "D"];
const GENROU: &[&str] = &[
    "T'do", "T''do", "T'qo", "T''qo", "H", "D", "Xd", "Xq", "X'd", "X'q", "X''d", "Xl", "S(1.0)", "S(1.2)",
];
const GENSAL: &[&str] = &[
    "T'do", "T''do", "T''qo", "H", "D", "Xd", "Xq", "X'd", "X''d", "Xl", "S(1.0)", "S(1.2)",
];
const TGOV1: &[&str] = &["R", "T1", "VMAX", "VMIN", "T2", "T3", "Dt"];
const IEEEG1: &[&str] = &[
    "JBUS", "M", "K", "T1", "T2", "T3", "Uo", "Uc", "PMAX", "PMIN", "T4", "K1", "K2", "T5", "K3", "K4", "T6",
    "K5", "K6", "T7", "K7", "K8",
];

fn read_record(record: &[Token<'_>], file: &Path, data: &mut DyrData) -> Result<()> {
    let Some(first) = record.first() else {
        return Ok(()); // a lone `/`
    };
    let Some(model_token) = record.get(1) else {
        return Err(parse_error(
            file,
            first.line,
            "MODEL",
            "record ends before the model name",
        ));
    };
    let model = model_token.text.trim().to_ascii_uppercase();
    let fields: Option<&[&str]> = match model.as_str() {
        "GENCLS" => Some(GENCLS),
        "GENROU" => Some(GENROU),
        "GENSAL" => Some(GENSAL),
        "TGOV1" => Some(TGOV1),
        "IEEEG1" => Some(IEEEG1),
        _ => None,
    };
    let Some(fields) = fields else {
        *data
            .unused
            .entry(model_token.text.trim().to_string())
            .or_insert(0) += 1;
        return Ok(());
    };
    let bus = first.text.parse::<usize>().map_err(|_| {
        parse_error(
            file,
            first.line,
            "IBUS",
            &format!("{:?} is not a bus number", first.text),
        )
    })?;
    let Some(id_token) = record.get(2) else {
        return Err(parse_error(
            file,
            model_token.line,
            "ID",
            "record ends before the machine id",
        ));
    };
    let id = id_token.text.trim().to_string();
    let last_line = record.last().map_or(first.line, |t| t.line);
    let mut values = Vec::with_capacity(fields.len());
    for (k, name) in fields.iter().enumerate() {
        let Some(token) = record.get(3 + k) else {
            return Err(parse_error(
                file,
                last_line,
                name,
                &format!(
                    "missing: the {model} record ends after {k} of {} values",
                    fields.len()
                ),
            ));
        };
        let v = parse_number(token.text).ok_or_else(|| {
            parse_error(
                file,
                token.line,
                name,
                &format!("{:?} is not a number", token.text),
            )
        })?;
        values.push(v);
    }
    let v = |k: usize| values[k];
    let line = first.line;
    match model.as_str() {
        "GENCLS" => data.machines.push(MachineRecord {
            bus,
            id,
            line,
            data: MachineData::Gencls { h: v(0), d: v(1) },
        }),
        "GENROU" => data.machines.push(MachineRecord {
            bus,
            id,
            line,
            data: MachineData::Detailed {
                model: "GENROU",
                td0p: v(0),
                tq0p: Some(v(2)),
                h: v(4),
                d: v(5),
                xd: v(6),
                xq: v(7),
                xdp: v(8),
                xqp: Some(v(9)),
            },
        }),
        "GENSAL" => data.machines.push(MachineRecord {
            bus,
            id,
            line,
            data: MachineData::Detailed {
                model: "GENSAL",
                td0p: v(0),
                tq0p: None,
                h: v(3),
                d: v(4),
                xd: v(5),
                xq: v(6),
                xdp: v(7),
                xqp: None,
            },
        }),
        "TGOV1" => data.governors.push(GovernorRecord {
            bus,
            id,
            line,
            data: GovernorData::Tgov1 {
                r: v(0),
                t1: v(1),
                vmax: v(2),
                vmin: v(3),
                t2: v(4),
                t3: v(5),
                dt: v(6),
            },
        }),
        _ => data.governors.push(GovernorRecord {
            bus,
            id,
            line,
            data: GovernorData::Ieeeg1 {
                k: v(2),
                t1: v(3),
                t2: v(4),
                t3: v(5),
                pmax: v(8),
                pmin: v(9),
                t4: v(10),
                fractions: [v(11), v(12), v(14), v(15), v(17), v(18), v(20), v(21)],
            },
        }),
    }
    Ok(())
}

/// A Fortran-style number: `0.30000E-01`, `13`, `1.D0`.
fn parse_number(s: &str) -> Option<f64> {
    let v = s
        .parse::<f64>()
        .ok()
        .or_else(|| s.replace(['D', 'd'], "E").parse::<f64>().ok())?;
    v.is_finite().then_some(v)
}

fn parse_error(file: &Path, line: usize, field: &str, message: &str) -> GridError {
    GridError::Parse {
        file: file.to_path_buf(),
        line,
        field: field.to_string(),
        message: message.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_span_lines_and_unknown_ones_are_counted() {
        let text = "  1 'GENROU' 1  8.0 0.03 0.4 0.05\n 6.5 0.0 1.8 1.7 0.3\n 0.55 0.25 0.06 0.0 0.0 /\n\
                    1 'IEEEX1' 1 1 2 3 /\n   Line 'Toggle' Line_8     2.0  /\n";
        let d = parse_dyr(text, Path::new("t.dyr")).unwrap();
        assert_eq!(d.machines.len(), 1);
        let MachineData::Detailed { h, xdp, td0p, .. } = d.machines[0].data else {
            panic!("GENROU read as {:?}", d.machines[0].data);
        };
        assert_eq!((h, xdp, td0p), (6.5, 0.3, 8.0));
        assert_eq!(
            d.unused_warning().as_deref(),
            Some("unused .dyr records: IEEEX1 ×1, Toggle ×1 (ANDES event record)")
        );
    }

    #[test]
    fn a_bad_value_names_line_and_field() {
        let text = "1 'GENCLS' 1 3.0 0 /\n2 'GENCLS' 1\n  abc 0 /\n";
        let e = parse_dyr(text, Path::new("m.dyr")).unwrap_err();
        assert_eq!(e.to_string(), "m.dyr:3: field H: \"abc\" is not a number");
    }

    #[test]
    fn a_short_record_names_the_missing_field() {
        let e = parse_dyr("1 'TGOV1' 1 0.05 0.5 /\n", Path::new("g.dyr")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "g.dyr:1: field VMAX: missing: the TGOV1 record ends after 2 of 7 values"
        );
    }

    #[test]
    fn gensal_keeps_the_transient_constants() {
        // T'do T''do T''qo H D Xd Xq X'd X''d Xl S(1.0) S(1.2)
        let text = "5 'GENSAL' 2 5.0 0.05 0.1 3.0 0.5 1.2 0.7 0.35 0.25 0.15 0.0 0.0 /";
        let d = parse_dyr(text, Path::new("s.dyr")).unwrap();
        assert_eq!(
            d.machines[0],
            MachineRecord {
                bus: 5,
                id: "2".into(),
                line: 1,
                data: MachineData::Detailed {
                    model: "GENSAL",
                    td0p: 5.0,
                    tq0p: None,
                    h: 3.0,
                    d: 0.5,
                    xd: 1.2,
                    xq: 0.7,
                    xdp: 0.35,
                    xqp: None,
                },
            }
        );
    }

    #[test]
    fn fortran_exponents() {
        assert_eq!(parse_number("0.30000E-01"), Some(0.03));
        assert_eq!(parse_number("1.5D0"), Some(1.5));
        assert_eq!(parse_number("x"), None);
    }
}
