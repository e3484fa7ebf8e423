//! `swarm recover`: rebuilding the recording of a killed run (crate `swarm-recorder`).

use std::io::Write;
use std::path::PathBuf;

use swarm_recorder::Recovery;
use swarm_supervisor::exit_codes;

#[derive(Debug, clap::Args)]
pub struct RecoverArgs {
    /// The recording, e.g. out/c1-goal/run.mcap.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Write the rebuilt recording here and leave FILE as it is.
    #[arg(long, value_name = "OUT")]
    pub out: Option<PathBuf>,
}

pub(crate) fn recover(args: &RecoverArgs) -> anyhow::Result<i32> {
    let file = args.file.display();
    if let Some(out) = &args.out
        && let (Ok(a), Ok(b)) = (
            std::fs::canonicalize(out),
            std::fs::canonicalize(&args.file),
        )
        && a == b
    {
        anyhow::bail!(
            "--out {} is {file} itself (hint: leave --out away to recover in place)",
            out.display()
        );
    }
    let seconds = |range: Option<(u64, u64)>| match range {
        Some((first, last)) => format!(
            "{:.3} s to {:.3} s",
            first as f64 * 1e-9,
            last as f64 * 1e-9
        ),
        None => "no time".to_owned(),
    };
    let mut out = std::io::stdout().lock();
    match swarm_recorder::recover(&args.file, args.out.as_deref())? {
        Recovery::Complete {
            messages,
            log_time_range_ns,
        } => writeln!(
            out,
            "{file} is complete ({messages} messages, {}): nothing to do",
            seconds(log_time_range_ns)
        )?,
        Recovery::Rebuilt(r) => {
            writeln!(
                out,
                "{}: rebuilt from {} intact chunk(s) of {file}: {} messages, log time {}",
                r.written.display(),
                r.chunks,
                r.messages,
                seconds(r.log_time_range_ns)
            )?;
            writeln!(
                out,
                "  dropped {} of {} bytes",
                r.dropped_bytes, r.original_bytes
            )?;
            if let Some(end) = &r.end {
                writeln!(out, "  from byte {} on: {}", end.offset, end.reason)?;
            }
            if r.damaged_chunks > 0 {
                writeln!(out, "  skipped {} damaged chunk(s)", r.damaged_chunks)?;
            }
            if r.orphaned_messages > 0 {
                writeln!(
                    out,
                    "  dropped {} messages whose channel was in a damaged chunk",
                    r.orphaned_messages
                )?;
            }
            if let Some(backup) = &r.backup {
                writeln!(out, "  the original is kept as {}", backup.display())?;
            }
        }
    }
    Ok(exit_codes::OK)
}
