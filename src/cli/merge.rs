//! `pgdsl merge <shard.json>... [--out DIR] [--json]`: joins the shard files of
//! `pgdsl screen --shard K/N` into the outputs of one unsharded run, byte for byte — the
//! table, `screen.csv`, `screen.png` and (`--json`) `screen.json` — after checking that they
//! are of one screening, that no shard's rows were edited and every row's values are ones a
//! search gives, and that they cover every contingency exactly once
//! (`systems::analysis::screen::merge`). When the scenario the shards name is at hand and
//! unchanged, every row's circuit is also compared with the contingency list recomputed from
//! it; otherwise a warning says the rows were checked against their digests only.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;
use systems::analysis::screen::{Shard, merge, recheck};

use super::screen::{out_dir, report, write_outputs};
use super::{CliError, output_dir, write_warnings};

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard files (`shard-K-of-N.json`), in any order.
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// Output directory (default: out/screen/<scenario name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write screen.json.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &MergeArgs, out: &mut impl Write) -> Result<(), CliError> {
    let shards = args
        .shards
        .iter()
        .map(|path| Ok((path.display().to_string(), read(path)?)))
        .collect::<Result<Vec<_>, CliError>>()?;
    let screening = merge(shards)?;
    if let Some(w) = recheck(&screening)? {
        write_warnings(out, &[w])?;
    }
    let dir = out_dir(args.out.as_deref(), &screening.identity.name);
    output_dir(&dir)?;
    let written = write_outputs(&screening, &dir, args.json)?;
    report(out, &screening, &written)?;
    writeln!(out, "merged from {} shard file(s)", args.shards.len())?;
    Ok(())
}

fn read(path: &Path) -> Result<Shard, CliError> {
    let bytes = grid::io::read_bounded(path)?;
    let text = String::from_utf8(bytes).map_err(|e| CliError::Read {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, e.to_string()),
    })?;
    serde_json::from_str(&text).map_err(|source| CliError::ShardFile {
        path: path.to_path_buf(),
        source,
    })
}
