//! Starting and reaping the processes of a run: the world and one agent per vehicle,
//! each a child of the supervisor.
//!
//! No child outlives the supervisor: each asks the kernel for SIGTERM when its parent dies
//! (PR_SET_PDEATHSIG), so even a SIGKILLed supervisor leaves no orphans, and dropping a
//! [`Children`] terminates and reaps whatever still runs.

use std::ops::Range;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::process::{Child, Command, ExitStatus};
use std::time::{Duration, Instant};

use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use swarm_schemas::summary::Outcome;

/// Which process of the run a child is: the world or the agent of one vehicle (not to be
/// confused with a vehicle's leader or follower role in the scenario).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProcessKind {
    World,
    /// The agent process of vehicles `first` to `first + count - 1` (one, unless the run
    /// groups them: `--agents-per-process`).
    Agents {
        first: u32,
        count: u32,
    },
}

impl ProcessKind {
    /// The agent process of vehicle `id` alone.
    pub fn agent(id: u32) -> Self {
        ProcessKind::Agents {
            first: id,
            count: 1,
        }
    }

    /// The vehicles whose software the process runs.
    pub fn vehicles(&self) -> Range<u32> {
        match *self {
            ProcessKind::World => 0..0,
            ProcessKind::Agents { first, count } => first..first + count,
        }
    }
}

impl std::fmt::Display for ProcessKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            ProcessKind::World => write!(f, "world"),
            ProcessKind::Agents { first, count: 1 } => write!(f, "agent-{first}"),
            ProcessKind::Agents { first, count } => {
                write!(f, "agents-{first}-{}", first + count - 1)
            }
        }
    }
}

/// How a child ended, in words for logs and the summary.
pub fn describe(status: &ExitStatus) -> String {
    match (status.code(), status.signal()) {
        (Some(0), _) => Outcome::COMPLETED.to_owned(),
        (Some(code), _) => format!("exited with code {code}"),
        (None, Some(signal)) => match Signal::try_from(signal) {
            Ok(s) => format!("killed by {s}"),
            Err(_) => format!("killed by signal {signal}"),
        },
        (None, None) => "ended".to_owned(),
    }
}

struct Running {
    kind: ProcessKind,
    child: Child,
    status: Option<ExitStatus>,
}

/// The children of one run.
pub struct Children {
    running: Vec<Running>,
}

/// Why a child could not be started.
#[derive(Debug, thiserror::Error)]
#[error("cannot start the {kind} process, `{program}`{}",
    if source.kind() == std::io::ErrorKind::NotFound {
        " (hint: a program without a `/` is looked up on PATH, a relative path from the \
         directory swarm run was started in)"
    } else { "" })]
pub struct SpawnError {
    pub kind: ProcessKind,
    /// The program it was to run.
    pub program: String,
    #[source]
    pub source: std::io::Error,
}

impl Children {
    /// No children yet.
    pub fn new() -> Self {
        Children {
            running: Vec::new(),
        }
    }

    /// Starts `command` as the `kind` process, under SCHED_FIFO at `rt_priority` if given
    /// (see [`crate::rt_priority`]).
    pub fn spawn(
        &mut self,
        kind: ProcessKind,
        mut command: Command,
        rt_priority: Option<u8>,
    ) -> Result<(), SpawnError> {
        let parent = nix::unistd::getpid();
        // SAFETY: prctl, getppid and sched_setscheduler are async-signal-safe, and nothing
        // here allocates or touches memory of the parent.
        unsafe {
            command.pre_exec(move || {
                nix::sys::prctl::set_pdeathsig(Signal::SIGTERM).map_err(std::io::Error::from)?;
                // A parent that died between the fork and the line above sent no signal:
                // the child would outlive it, so it goes now.
                if nix::unistd::getppid() != parent {
                    return Err(std::io::Error::from(nix::errno::Errno::ESRCH));
                }
                match rt_priority {
                    Some(priority) => crate::rt_priority::enter(priority),
                    None => Ok(()),
                }
            });
        }
        let child = command.spawn().map_err(|source| SpawnError {
            kind,
            program: command.get_program().to_string_lossy().into_owned(),
            source,
        })?;
        tracing::debug!("started the {kind} process, pid {}", child.id());
        self.running.push(Running {
            kind,
            child,
            status: None,
        });
        Ok(())
    }

    /// The process id of the `kind` process, while it runs.
    pub fn pid(&self, kind: ProcessKind) -> Option<u32> {
        self.running
            .iter()
            .find(|r| r.kind == kind && r.status.is_none())
            .map(|r| r.child.id())
    }

    /// Children that ended since the last call, with how.
    pub fn reap(&mut self) -> Vec<(ProcessKind, ExitStatus)> {
        let mut ended = Vec::new();
        for r in self.running.iter_mut().filter(|r| r.status.is_none()) {
            if let Ok(Some(status)) = r.child.try_wait() {
                tracing::debug!("the {} process ended: {status}", r.kind);
                r.status = Some(status);
                ended.push((r.kind, status));
            }
        }
        ended
    }

    /// How the newest process of vehicle `id`'s agent ended, if it has.
    pub fn agent_status(&self, id: u32) -> Option<ExitStatus> {
        self.running
            .iter()
            .rfind(|r| r.kind.vehicles().contains(&id))
            .and_then(|r| r.status)
    }

    /// Whether every child has ended.
    pub fn all_ended(&mut self) -> bool {
        self.reap();
        self.running.iter().all(|r| r.status.is_some())
    }

    /// Waits up to `grace` for every child to end, then SIGTERMs the rest, waits up to
    /// `grace` again and SIGKILLs what is left. Returns the children that had to be
    /// signalled.
    pub fn stop(&mut self, grace: Duration) -> Vec<ProcessKind> {
        self.stop_asking(grace, || {})
    }

    /// [`Children::stop`], calling `ask` about every 50 ms while it waits for the children
    /// to end by themselves: a child that was still starting when it was first asked to
    /// stop may only be listening now.
    pub fn stop_asking(&mut self, grace: Duration, mut ask: impl FnMut()) -> Vec<ProcessKind> {
        const ASK_EVERY: Duration = Duration::from_millis(50);
        let mut signalled = Vec::new();
        for signal in [None, Some(Signal::SIGTERM), Some(Signal::SIGKILL)] {
            if let Some(signal) = signal {
                for r in self.running.iter().filter(|r| r.status.is_none()) {
                    let _ = kill(Pid::from_raw(r.child.id() as i32), signal);
                    if !signalled.contains(&r.kind) {
                        signalled.push(r.kind);
                    }
                }
            }
            let deadline = Instant::now() + grace;
            let mut asked = Instant::now();
            while !self.all_ended() && Instant::now() < deadline {
                if signal.is_none() && asked.elapsed() >= ASK_EVERY {
                    ask();
                    asked = Instant::now();
                }
                std::thread::sleep(Duration::from_millis(5));
            }
            if self.all_ended() {
                break;
            }
        }
        for r in self.running.iter_mut().filter(|r| r.status.is_none()) {
            r.status = r.child.wait().ok();
        }
        signalled
    }
}

impl Default for Children {
    fn default() -> Self {
        Children::new()
    }
}

impl Drop for Children {
    fn drop(&mut self) {
        if self.running.iter().any(|r| r.status.is_none()) {
            self.stop(Duration::from_millis(500));
        }
    }
}
