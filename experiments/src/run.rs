//! Running the points of a sweep: in this process, several at once on std threads, or as
//! multi-process lockstep runs one at a time, each in a directory of its own; with a
//! progress bar on stderr (hidden when stderr is not a terminal).

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;

use indicatif::{ProgressBar, ProgressStyle};
use swarm_ipc::world_process::DEFAULT_DEADLINE;
use swarm_ipc::{WaitStrategy, termination_requested};
use swarm_schemas::Scenario;
use swarm_schemas::summary::Summary;
use swarm_world::Clock;

use super::grid::Point;
use super::{SweepError, create_dir, write_file};
use swarm_figures::plotting::OutputError;
use swarm_recorder::RecordOptions;
use swarm_supervisor::progress::Progress;
use swarm_supervisor::{in_process, supervise};

/// One point to run: the scenario with its overrides, already validated.
pub struct Job {
    /// The point's index in the grid.
    pub index: usize,
    pub point: Point,
    pub scenario: Scenario,
    /// The point in words, for progress and errors.
    pub label: String,
    /// Its directory under `runs/` in a multi-process sweep.
    pub dir_name: String,
}

/// What a runner does with each run as it finishes (journal it).
pub type Done<'a> = dyn FnMut(&Job, &Summary) -> Result<(), OutputError> + 'a;

/// Runs every job in-process, `threads` at a time, handing each summary to `done` as its
/// run finishes. Each run is deterministic, so which thread runs it changes nothing.
/// Once a thread sees Ctrl-C (SIGINT, SIGTERM) it starts no job, the running ones stop
/// within a few ticks and are not handed on, and [`SweepError::Interrupted`] says how many
/// runs were, and that `kept` holds them.
pub fn in_process(
    jobs: &[Job],
    threads: usize,
    done: &mut Done,
    kept: &Path,
) -> Result<(), SweepError> {
    if jobs.is_empty() {
        return Ok(());
    }
    let bar = bar(jobs.len() as u64, "{pos}/{len} runs, last {msg}");
    let next = AtomicUsize::new(0);
    let (sender, finished) = mpsc::channel();
    let outcome = std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, jobs.len()) {
            let (next, sender) = (&next, sender.clone());
            scope.spawn(move || {
                loop {
                    if termination_requested() {
                        return;
                    }
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { return };
                    let summary = in_process::run(&job.scenario, &mut StopOnSignal);
                    // A run Ctrl-C cut short is not handed on: it did not finish.
                    if summary.ticks < job.scenario.timing.ticks() {
                        return;
                    }
                    if sender.send((i, summary)).is_err() {
                        return;
                    }
                }
            });
        }
        drop(sender);
        let mut handed = 0;
        for (count, (i, summary)) in finished.iter().enumerate() {
            bar.set_position(count as u64 + 1);
            bar.set_message(jobs[i].label.clone());
            if let Err(e) = done(&jobs[i], &summary) {
                // No more jobs are taken; the running ones end and are dropped.
                next.store(jobs.len(), Ordering::Relaxed);
                return Err(e.into());
            }
            handed = count + 1;
        }
        if handed < jobs.len() {
            return Err(SweepError::Interrupted {
                done: handed,
                total: jobs.len(),
                runs: kept.to_path_buf(),
            });
        }
        Ok(())
    });
    bar.finish_and_clear();
    outcome
}

/// Runs every job as a multi-process lockstep run, one after the other, each in
/// `out/runs/<point>/` with its `summary.json`, handing each finished run's summary to
/// `done`. Stops at the first run that fails or that Ctrl-C interrupts (that one is not
/// handed on: it did not finish).
pub fn processes(jobs: &[Job], out: &Path, done: &mut Done) -> Result<(), SweepError> {
    let ticks = jobs.first().map_or(0, |j| j.scenario.timing.ticks());
    let bar = bar(jobs.len() as u64 * ticks, "run {msg}");
    let options = supervise::Options {
        clock: Clock::Lockstep,
        deadline: DEFAULT_DEADLINE,
        manual_agents: Vec::new(),
        rt_priority: None,
        record: RecordOptions::default(),
        restart_agents: 0,
        agents_per_process: 1,
        wait: WaitStrategy::Event,
        agent_link: swarm_supervisor::agent_link::AgentLink::Iceoryx2,
    };
    for (k, job) in jobs.iter().enumerate() {
        let dir = out.join("runs").join(&job.dir_name);
        create_dir(&dir)?;
        bar.set_message(format!("{}/{}: {}", k + 1, jobs.len(), job.label));
        let mut progress = Offset {
            bar: &bar,
            offset: k as u64 * ticks,
        };
        let summary =
            supervise::run(&job.scenario, &dir, &options, &mut progress).map_err(|source| {
                SweepError::Run {
                    point: job.label.clone(),
                    source,
                }
            })?;
        let json = serde_json::to_string_pretty(&summary).expect("a summary serialises");
        write_file(&dir.join("summary.json"), &(json + "\n"))?;
        if termination_requested() {
            bar.abandon();
            return Err(SweepError::Interrupted {
                done: k,
                total: jobs.len(),
                runs: out.join("runs"),
            });
        }
        done(job, &summary)?;
    }
    bar.finish_and_clear();
    Ok(())
}

/// The progress of a sweep's in-process run: none shown; Ctrl-C stops it.
struct StopOnSignal;

impl Progress for StopOnSignal {
    fn advance(&mut self, _done: u64, _total: u64) {}

    fn stop_requested(&mut self) -> bool {
        termination_requested()
    }
}

/// A bar of `len` steps, the template's tail after the bar itself.
fn bar(len: u64, tail: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    let template = format!("{{spinner}} [{{bar:40}}] {tail} ({{elapsed}}, eta {{eta}})");
    bar.set_style(
        ProgressStyle::with_template(&template)
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    bar
}

/// One run's ticks on the bar of the whole sweep, after the runs before it.
struct Offset<'a> {
    bar: &'a ProgressBar,
    offset: u64,
}

impl Progress for Offset<'_> {
    fn advance(&mut self, done: u64, _total: u64) {
        self.bar.set_position(self.offset + done);
    }
}
