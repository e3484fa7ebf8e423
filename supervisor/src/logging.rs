//! Diagnostic logs through `tracing`, on stderr, filtered by `RUST_LOG` as the `tracing`
//! ecosystem reads it: a level (`RUST_LOG=debug`), or crate targets with levels
//! (`RUST_LOG=swarm_world=debug,swarm_supervisor=info,warn`). Unset, warnings and errors
//! only. The world and the agents are this same program and inherit the variable, so
//! their logs (each process's stderr, in the run's `logs/`) follow the same filter.

use std::io::IsTerminal as _;

use tracing::level_filters::LevelFilter;
use tracing_subscriber::filter::Targets;
use tracing_subscriber::layer::SubscriberExt as _;
use tracing_subscriber::util::SubscriberInitExt as _;

/// Installs the logger; a `RUST_LOG` it cannot parse is said once and the default used.
pub fn init() {
    let default = || Targets::new().with_default(LevelFilter::WARN);
    let filter = match std::env::var("RUST_LOG") {
        Ok(text) if !text.trim().is_empty() => text.parse().unwrap_or_else(|e| {
            eprintln!("warning: RUST_LOG={text} is not a log filter ({e}); logging warnings");
            default()
        }),
        _ => default(),
    };
    let subscriber = tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        // Colours for a terminal, none in the children's log files.
        .with_ansi(std::io::stderr().is_terminal())
        // The builder alone stops at `info`; the filter below decides.
        .with_max_level(LevelFilter::TRACE)
        .finish()
        .with(filter);
    // Only a second call can fail, and the first logger stays.
    let _ = subscriber.try_init();
}
