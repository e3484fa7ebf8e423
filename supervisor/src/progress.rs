//! What a runner reports as it goes ([`Progress`]), and the progress bar on the terminal,
//! hidden when stderr is not a terminal.

use indicatif::{ProgressBar, ProgressStyle};
use swarm_schemas::wire::{FrameHeader, SentCommand, Telemetry, VehicleState};

/// What a runner reports as it goes: ticks done out of the total and, for observers that
/// want them (tests comparing estimates with the truth, `swarm verify` comparing a re-run
/// with a recording), every frame and every agent's telemetry. The in-process runner
/// calls all three; the defaults ignore the data.
pub trait Progress {
    fn advance(&mut self, done: u64, total: u64);

    /// The true state of every vehicle at the tick `header` names, before the agents
    /// answer it (the final frame too).
    fn frame(&mut self, _header: &FrameHeader, _frame: &[VehicleState]) {}

    /// What vehicle `telemetry.id`'s controller computed for the tick `telemetry.tick`,
    /// at simulated time `time_s`, right after its step.
    fn telemetry(&mut self, _time_s: f64, _telemetry: &Telemetry) {}

    /// A command as an agent sent it and the world took it in, with what became of it
    /// (runs with `[comm]` only, in the order taken in): what `/command_sent` records.
    fn command_sent(&mut self, _sent: &SentCommand) {}

    /// Whether the run is to end before its last tick: the in-process runner asks every
    /// few ticks. By default never.
    fn stop_requested(&mut self) -> bool {
        false
    }
}

impl Progress for () {
    fn advance(&mut self, _: u64, _: u64) {}
}

/// The progress bar of one run, in simulated seconds.
pub struct Bar {
    bar: ProgressBar,
    period_s: f64,
}

impl Bar {
    /// A bar for a run of `ticks` control periods of `period_s` seconds.
    pub fn new(ticks: u64, period_s: f64) -> Self {
        let bar = ProgressBar::new(ticks);
        bar.set_style(
            ProgressStyle::with_template("{spinner} [{bar:40}] {msg} ({elapsed}, eta {eta})")
                .expect("the template is valid")
                .progress_chars("=> "),
        );
        Bar { bar, period_s }
    }

    /// A bar that draws nothing (`swarm run --quiet`, `--json`).
    pub fn hidden() -> Self {
        Bar {
            bar: ProgressBar::hidden(),
            period_s: 1.0,
        }
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Progress for Bar {
    /// Ctrl-C (SIGINT, SIGTERM) ends a run with a bar, `swarm run --in-process`.
    fn stop_requested(&mut self) -> bool {
        swarm_ipc::termination_requested()
    }

    fn advance(&mut self, done: u64, total: u64) {
        self.bar.set_position(done);
        self.bar.set_message(format!(
            "{:.1} / {:.1} s simulated",
            done as f64 * self.period_s,
            total as f64 * self.period_s
        ));
    }
}
