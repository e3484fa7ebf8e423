//! `swarm`: parse the command line, run it, turn the outcome into an exit code.

use clap::Parser;
use swarm_supervisor::cli::{Cli, execute};
use swarm_supervisor::exit_codes;

fn main() {
    let code = match execute(Cli::parse()) {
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
