//! `gimbal merge`: combine the shard outputs of `gimbal sweep` or `gimbal verify`.

use gimbal::error::{Error, Result};
use gimbal::shard::merge_shards;
use std::io::Write;
use std::path::PathBuf;

/// Merge shard output directories of `gimbal sweep` or `gimbal verify` into one
///
/// Reads the manifest.json of every directory and refuses shards of different runs (kind,
/// version, configuration hash, shard count), duplicate or missing shards, and tables whose rows
/// are missing, duplicated or belong to another shard. Writes the tables with their rows ordered by
/// global index (byte for byte the CSV of the unsharded run), the manifest of the unsharded run,
/// and the summary, plots and report the unsharded run would have written.
///
/// Exit codes as for the merged command: a merged verification whose verdict is `fail` exits 3.
#[derive(clap::Args)]
pub struct Args {
    /// The shard output directories (all N of them, in any order)
    #[arg(value_name = "DIR", required = true, num_args = 1..)]
    dirs: Vec<PathBuf>,
    /// Output directory for the merged result (created if missing; must not be one of the shards)
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

pub fn run(args: Args) -> Result<()> {
    if let Ok(out_c) = args.out.canonicalize() {
        for d in &args.dirs {
            if d.canonicalize().is_ok_and(|c| c == out_c) {
                return Err(Error::input(
                    None,
                    "--out",
                    format!("{} is one of the shard directories", d.display()),
                ));
            }
        }
    }
    let merged = merge_shards(&args.dirs)?;
    gimbal::io::check_output_tree(&args.out)?;
    let plan = match merged.manifest.kind.as_str() {
        gimbal::sweep::summary::KIND_SWEEP => gimbal::sweep::run::output_plan(gimbal::shard::Shard::WHOLE),
        _ => gimbal::verify::run::output_plan(gimbal::shard::Shard::WHOLE),
    };
    plan.check(&args.out)?;
    let out_dir = gimbal::io::OutputDir::create(&args.out)?;
    merged.write(out_dir.path())?;
    let m = &merged.manifest;
    let mut out = std::io::stdout().lock();
    match m.kind.as_str() {
        gimbal::sweep::summary::KIND_SWEEP => {
            let s = gimbal::sweep::summary::finish(out_dir.path(), m, &merged.tables[0])?;
            out_dir.commit()?;
            let _ = writeln!(
                out,
                "merged {} shards of a sweep: {} points ({}) into {}",
                args.dirs.len(),
                s.points,
                s.status.iter().map(|(k, v)| format!("{v} {k}")).collect::<Vec<_>>().join(", "),
                args.out.display()
            );
            Ok(())
        }
        gimbal::verify::run::KIND => {
            let s = gimbal::verify::run::finish(out_dir.path(), m, &merged.tables[0], &merged.tables[1])?;
            out_dir.commit()?;
            let _ = writeln!(
                out,
                "merged {} shards of a verification into {}: {}",
                args.dirs.len(),
                args.out.display(),
                s.describe()
            );
            s.verdict()
        }
        other => Err(Error::input(None, "merge", format!("unknown kind of run `{other}` in the manifests"))),
    }
}
