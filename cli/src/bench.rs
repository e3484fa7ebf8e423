//! `swarm bench` and the hidden `swarm bench-udp-agent`: their arguments and handlers over
//! crate `swarm-bench`.

use std::path::PathBuf;

use anyhow::Context;
use swarm_schemas::Scenario;

use std::time::Duration;

use swarm_agent::udp::{UdpAgentOptions, run_udp_agent};
use swarm_ipc::WaitStrategy;
use swarm_schemas::datagram::UdpWait;

use crate::run::ClockArg;
use swarm_supervisor::exit_codes;
use swarm_supervisor::overrides::positive;

/// Which transports `swarm bench` measures beside the in-process runner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TransportArg {
    /// Shared memory: the runtime of `swarm run`.
    Iceoryx2,
    /// UDP loopback sockets, one per agent: a baseline.
    Udp,
    /// Zenoh over the loopback, through the world's gateway (`swarm run --transport
    /// zenoh`; a swarm built with the `zenoh` feature).
    Zenoh,
    /// Every one of them (Zenoh where built in).
    All,
}

/// How the UDP world and agents of `swarm bench` wait for a datagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum UdpWaitArg {
    /// A blocking recv with a timeout.
    Blocking,
    /// A non-blocking recv in a loop.
    BusyPoll,
    /// A non-blocking recv in a loop, yielding the core after each empty one.
    Yield,
    /// Each of them, one row apiece; busy-poll only where every process of the run has a
    /// core of its own (else it takes hours).
    All,
}

impl UdpWaitArg {
    pub(crate) fn waits(self) -> Vec<UdpWait> {
        match self {
            UdpWaitArg::Blocking => vec![UdpWait::Blocking],
            UdpWaitArg::BusyPoll => vec![UdpWait::BusyPoll],
            UdpWaitArg::Yield => vec![UdpWait::Yield],
            UdpWaitArg::All => UdpWait::ALL.to_vec(),
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct BenchUdpAgentArgs {
    /// The vehicle this agent controls.
    #[arg(long, value_name = "N")]
    pub id: u32,
    /// The scenario file of the run.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    /// The world's socket.
    #[arg(long, value_name = "ADDRESS")]
    pub world: std::net::SocketAddr,
    #[arg(long, value_enum, default_value_t = UdpWaitArg::Blocking)]
    pub wait: UdpWaitArg,
}

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// The scenario whose fleet is resized.
    #[arg(value_name = "SCENARIO", default_value = "scenarios/c1-goal.toml")]
    pub scenario: PathBuf,
    /// Fleet sizes to measure [default: 1,12,50,100; with --clock realtime: 2,12].
    #[arg(long, value_name = "N,...", value_delimiter = ',', value_parser = fleet_size)]
    pub vehicles: Option<Vec<usize>>,
    /// `lockstep`: ticks per second against the in-process runner; `realtime`: missed
    /// deadlines of the realtime clock beside the machine's timer floor.
    #[arg(long, value_enum, default_value_t = ClockArg::Lockstep)]
    pub clock: ClockArg,
    /// With --clock realtime: simulated seconds per fleet size.
    #[arg(long, value_name = "SECONDS", value_parser = positive, default_value_t = 10.0,
          conflicts_with = "ticks")]
    pub seconds: f64,
    /// With --clock realtime: simulated seconds per wall-clock second.
    #[arg(long, value_name = "X", value_parser = positive, default_value_t = 1.0)]
    pub speed: f64,
    /// With --clock realtime: `swarm run --rt-priority` (SCHED_FIFO for world and agents).
    #[arg(long, value_name = "PRIORITY", value_parser = clap::value_parser!(u8).range(1..=99))]
    pub rt_priority: Option<u8>,
    /// Control ticks per run.
    #[arg(long, value_name = "TICKS", default_value_t = 2000)]
    pub ticks: u64,
    /// Directory for the runs' outputs, bench.json and bench.png.
    #[arg(long, value_name = "DIR", default_value = "out/bench")]
    pub out: PathBuf,
    /// The multi-process transport measured beside the in-process runner: iceoryx2
    /// (shared memory, the runtime of `swarm run`), udp (a baseline: the same lockstep
    /// loop over UDP loopback sockets, one per agent, whose final states must equal the
    /// in-process run's bit for bit) or all.
    #[arg(long, value_enum, default_value_t = TransportArg::Iceoryx2)]
    pub transport: TransportArg,
    /// With udp: how world and agents wait for a datagram; all gives a row per strategy.
    #[arg(long, value_enum, default_value_t = UdpWaitArg::All)]
    pub udp_wait: UdpWaitArg,
    /// With iceoryx2: the wait strategies (`swarm run --wait`), a row each, e.g.
    /// `event,spin,yield`. With more than one, spin is skipped where there are more
    /// processes than cores (else it takes hours).
    #[arg(long, value_name = "STRATEGY,...", value_delimiter = ',', default_value = "event",
          value_parser = WaitStrategy::parse)]
    pub wait: Vec<WaitStrategy>,
    /// With iceoryx2: the groupings (`swarm run --agents-per-process`), a row each,
    /// e.g. `1,4`.
    #[arg(long, value_name = "K,...", value_delimiter = ',', default_value = "1",
          value_parser = clap::value_parser!(u32).range(1..))]
    pub agents_per_process: Vec<u32>,
    /// Also measure every vehicle flown by this program as an `[external]` agent (a row
    /// `iceoryx2 external`), e.g. the SDK's example,
    /// `target/release/examples/formation`: the cost of a user's own process per vehicle
    /// beside the built-in agent's.
    #[arg(long, value_name = "PROGRAM")]
    pub agent_cmd: Option<PathBuf>,
    /// Also measure iceoryx2 runs that record into run.mcap (a process per vehicle, the
    /// event wait), a row each: `default` (`swarm run`'s sampling) and/or `full-rate`
    /// (`swarm run --full-rate`): what recording costs the lockstep.
    #[arg(long, value_name = "RECORDING,...", value_delimiter = ',', value_enum)]
    pub record: Vec<RecordArg>,
}

/// A recording `swarm bench --record` measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RecordArg {
    /// `swarm run`'s default topics and sampling.
    Default,
    /// Every message of every topic (`swarm run --full-rate`).
    FullRate,
}

impl RecordArg {
    pub(crate) fn recording(self) -> swarm_bench::Recording {
        match self {
            RecordArg::Default => swarm_bench::Recording::Default,
            RecordArg::FullRate => swarm_bench::Recording::FullRate,
        }
    }
}

/// A fleet size for the bench, for `value_parser`: at least one vehicle (the scenario's
/// validation bounds it from above).
pub(crate) fn fleet_size(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(0) => Err("a fleet has at least one vehicle".to_owned()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}

/// `swarm bench --clock realtime`.
pub(crate) fn bench_realtime(args: &BenchArgs) -> anyhow::Result<i32> {
    let lockstep_only = [
        (args.transport != TransportArg::Iceoryx2, "--transport"),
        (args.agents_per_process != [1], "--agents-per-process"),
        (args.agent_cmd.is_some(), "--agent-cmd"),
    ];
    if let Some((_, flag)) = lockstep_only.iter().find(|(given, _)| *given) {
        anyhow::bail!(
            "{flag} is for the lockstep bench; --clock realtime runs `swarm run`'s processes over iceoryx2"
        );
    }
    let [wait] = args.wait[..] else {
        anyhow::bail!(
            "--clock realtime measures one wait strategy at a time, got {}",
            args.wait.len()
        );
    };
    if let Some(priority) = args.rt_priority {
        swarm_supervisor::rt_priority::check(priority)?;
    }
    let scenario = Scenario::load(&args.scenario)?;
    let sizes = args.vehicles.clone().unwrap_or_else(|| vec![2, 12]);
    let options = swarm_bench::realtime::RealtimeOptions {
        seconds: args.seconds,
        speed: args.speed,
        rt_priority: args.rt_priority,
        wait,
    };
    swarm_bench::realtime::run(&scenario, &sizes, &args.out, &options)?;
    Ok(exit_codes::OK)
}

pub(crate) fn bench_udp_agent(args: &BenchUdpAgentArgs) -> anyhow::Result<i32> {
    let scenario = Scenario::load(&args.scenario)?;
    let [wait] = args.wait.waits()[..] else {
        anyhow::bail!("--wait: blocking, busy-poll or yield");
    };
    let options = UdpAgentOptions {
        world: args.world,
        wait,
        idle_timeout: Duration::from_secs(60),
    };
    run_udp_agent(&scenario, args.id, &options)
        .with_context(|| format!("UDP agent {}", args.id))?;
    Ok(exit_codes::OK)
}
