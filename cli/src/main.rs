//! `swarm`: parse the command line, run it, turn the outcome into an exit code.

mod app;
mod bench;
mod check;
mod margin;
mod processes;
mod recover;
mod replay;
mod report;
mod run;
mod sweep;
mod terminal_summary;
#[cfg(test)]
mod tests;

use app::{Cli, execute};
use clap::Parser;
use swarm_supervisor::exit_codes;

fn main() {
    // First, while this is the only thread: the environment may only change then.
    swarm_supervisor::agent_link::configure_zenoh_runtime();
    swarm_supervisor::logging::init();
    // A command line clap refuses is an error like any other (exit code 1), not the 2 of
    // a safety violation; help and version go to stdout with 0.
    let cli = Cli::try_parse().unwrap_or_else(|refused| {
        let _ = refused.print();
        let code = if refused.use_stderr() {
            exit_codes::ERROR
        } else {
            exit_codes::OK
        };
        std::process::exit(code)
    });
    let code = match execute(cli) {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error}");
            let mut causes = error.chain().skip(1).peekable();
            if causes.peek().is_some() {
                eprintln!("\nCaused by:");
                for cause in causes {
                    eprintln!("  {cause}");
                }
            }
            exit_codes::ERROR
        }
    };
    std::process::exit(code);
}
