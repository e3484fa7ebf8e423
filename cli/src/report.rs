//! `swarm report`: the figures of a recording (crate `swarm-figures`).

use std::io::Write;
use std::path::PathBuf;

use swarm_supervisor::exit_codes;

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// The recording, e.g. out/c1-goal/run.mcap, or the run's directory, e.g. out/c1-goal.
    #[arg(value_name = "RUN.mcap|DIR")]
    pub input: PathBuf,
    /// Write the report here instead of report/ beside the recording.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

pub(crate) fn report(args: &ReportArgs) -> anyhow::Result<i32> {
    let started = std::time::Instant::now();
    let report = swarm_figures::write(&args.input, args.out.as_deref())?;
    for warning in &report.warnings {
        eprintln!("warning: {warning}: the page shows no summary");
    }
    let print = || -> std::io::Result<()> {
        let mut out = std::io::stdout().lock();
        writeln!(
            out,
            "{}: {} figures and index.html in {:.2} s",
            report.dir.display(),
            report.figures.len(),
            started.elapsed().as_secs_f64()
        )?;
        for f in &report.figures {
            writeln!(out, "  {}  {}", f.file, f.title)?;
        }
        match &report.summary {
            Some(summary) => writeln!(out, "  with the summary in {}", summary.display())?,
            None if report.warnings.is_empty() => {
                writeln!(out, "  without a summary: none beside the recording")?
            }
            None => writeln!(out, "  without a summary")?,
        }
        writeln!(out, "open {}", report.index.display())
    };
    // A reader that went away (`swarm report … | head`) is no error: the report is written.
    match print() {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(exit_codes::OK),
    }
}
