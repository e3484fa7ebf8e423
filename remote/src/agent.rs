//! A vehicle's side: one [`Agent`] on a Zenoh client session to the gateway, anywhere
//! the gateway's endpoint is reachable.
//!
//! It joins (a query the gateway answers with the scenario, so the other machine needs
//! only the `swarm` binary), then runs the one agent loop ([`swarm_agent::agent_loop`])
//! over its [`AgentPort`]; each round: takes the newest frame (the beacons and
//! delivered states of any skipped one are still handed over), steps the agent, and
//! sends its uplink (a leader's beacon, then the command) and its telemetry. It ends at
//! the final frame, or at the gateway's stop, and closes its session so that what it sent
//! goes out first.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use swarm_agent::sensing::{Perception, SensingError};
use swarm_agent::{Agent, AgentExit, AgentPort, LoopTimeouts, Next, PortFrame, Step, fly};
use swarm_ipc::termination_requested;
use swarm_schemas::datagram::{self, DatagramError};
use swarm_schemas::wire::{Beacon, StateDelivery, VehicleState};
use swarm_schemas::{Scenario, ScenarioError};
use zenoh::Wait;
use zenoh::qos::CongestionControl;

use crate::access::{KEY_BYTES, VehicleKey};
use crate::keys;

/// Settings of a remote agent.
#[derive(Debug, Clone, PartialEq)]
pub struct RemoteAgentOptions {
    /// The gateway: `tcp/HOST:PORT`, `HOST:PORT`, `HOST` or `tls/HOST:PORT`.
    pub connect: String,
    /// The vehicle's key for this run ([`crate::access`]).
    pub key: VehicleKey,
    /// For a `tls/` gateway: the CA certificate (PEM) that signed the gateway's.
    pub root_ca: Option<PathBuf>,
    /// The run to join; `None`: the one run whose gateway is at `connect`.
    pub run: Option<String>,
    /// How long to try to reach the gateway and join, and then to wait for frame 0.
    /// Default 60 s.
    pub startup_timeout: Duration,
    /// Wall time without a frame after which the world is taken for dead. Default 10 s.
    pub idle_timeout: Duration,
}

impl RemoteAgentOptions {
    pub fn new(connect: &str, run: Option<&str>, key: VehicleKey) -> RemoteAgentOptions {
        RemoteAgentOptions {
            connect: connect.to_owned(),
            key,
            root_ca: None,
            run: run.map(str::to_owned),
            startup_timeout: Duration::from_secs(60),
            idle_timeout: Duration::from_secs(10),
        }
    }
}

/// Why a remote agent failed.
#[derive(Debug, thiserror::Error)]
pub enum RemoteAgentError {
    #[error("agent {id}: cannot reach the gateway at {connect}: {why}")]
    Unreachable {
        id: u32,
        connect: String,
        why: String,
    },
    #[error(
        "agent {id}: the gateway at {connect} answers but admits no session: {why} (hint: \
         is the key vehicle {id}'s, of the run there? over tls/, does --tls-ca name the CA \
         that signed the gateway's certificate, and does it name {connect}?)"
    )]
    NotAdmitted {
        id: u32,
        connect: String,
        why: String,
    },
    #[error(
        "agent {id}: no gateway at {connect} answered the join within {waited:?} (hint: is \
         `swarm run --transport zenoh` running there, with this vehicle?)"
    )]
    NotJoined {
        id: u32,
        connect: String,
        waited: Duration,
    },
    #[error("agent {id}: the gateway refused the join: {why}")]
    Refused { id: u32, why: String },
    #[error("agent {id}: the scenario the gateway sent is unusable")]
    Scenario {
        id: u32,
        #[source]
        source: ScenarioError,
    },
    #[error("agent {id}: Zenoh {action} failed: {why}")]
    Zenoh {
        id: u32,
        action: &'static str,
        why: String,
    },
    #[error("agent {id}: no frame for {waited:?} (the world died or is stuck)")]
    WorldSilent { id: u32, waited: Duration },
    #[error("agent {id}")]
    Datagram {
        id: u32,
        #[source]
        source: DatagramError,
    },
    #[error("agent {id}: frame of tick {tick} is unusable")]
    Sensing {
        id: u32,
        tick: u64,
        #[source]
        source: SensingError,
    },
    #[error("agent {id}: interrupted by a signal")]
    Interrupted { id: u32 },
}

/// Runs vehicle `id` against the gateway at `options.connect` until the run ends.
pub fn run_remote_agent(
    id: u32,
    options: &RemoteAgentOptions,
) -> Result<AgentExit, RemoteAgentError> {
    let zenoh = |action| {
        move |e: zenoh::Error| RemoteAgentError::Zenoh {
            id,
            action,
            why: e.to_string(),
        }
    };
    let session = open_session(id, options)?;
    // Before the join, so the gateway knows where frame 0 goes once it has answered.
    let frames = session
        .declare_subscriber(keys::frame_of(options.run.as_deref(), id))
        .wait()
        .map_err(zenoh("declaring the frame subscriber"))?;
    let (run, scenario) = join(&session, id, options)?;
    tracing::info!("agent {id}: joined run {run} at {}", options.connect);
    let uplink = session
        .declare_publisher(keys::uplink(&run, id))
        .congestion_control(CongestionControl::Block)
        .express(true)
        .wait()
        .map_err(zenoh("declaring the uplink publisher"))?;
    let count = scenario.fleet.count;
    let mut port = ZenohPort {
        id,
        frames,
        uplink,
        states: Vec::with_capacity(count),
        beacons: Vec::with_capacity(count),
        heard: Vec::with_capacity(count),
        key: options.key.clone(),
        out: Vec::with_capacity(datagram::MAX_DATAGRAM),
        sealed: Vec::with_capacity(KEY_BYTES + datagram::MAX_DATAGRAM),
    };
    let mut agents = [Agent::new(&scenario, id)];
    let mut perception = Perception::with_capacity(count);
    // Frame 0 may wait for other agents to join, as long as the world waits for them.
    let timeouts = LoopTimeouts {
        startup: options.startup_timeout,
        idle: options.idle_timeout,
    };
    let ended = fly(&mut port, &mut agents, &mut perception, timeouts);
    drop(port);
    // Closing flushes what is queued, so the last telemetry reaches the gateway.
    let _ = session.close().wait();
    ended
}

/// A session with the gateway. Zenoh retries a session it was refused as it retries an
/// address where nothing listens, so the port is tried first: once it takes a TCP
/// connection, a session that still fails to open was refused (the key, or TLS), and
/// the agent says so at once instead of after the whole startup wait.
fn open_session(id: u32, options: &RemoteAgentOptions) -> Result<zenoh::Session, RemoteAgentError> {
    const ATTEMPT: Duration = Duration::from_secs(5);
    let unreachable = |why| RemoteAgentError::Unreachable {
        id,
        connect: options.connect.clone(),
        why,
    };
    let endpoint = keys::endpoint(&options.connect);
    let address = endpoint.split_once('/').map_or(&*endpoint, |(_, a)| a);
    let started = Instant::now();
    loop {
        if termination_requested() {
            return Err(RemoteAgentError::Interrupted { id });
        }
        let listening = std::net::ToSocketAddrs::to_socket_addrs(address)
            .map_err(|e| unreachable(format!("{address}: {e}")))?
            .any(|a| std::net::TcpStream::connect_timeout(&a, ATTEMPT).is_ok());
        if listening {
            break;
        }
        if started.elapsed() >= options.startup_timeout {
            return Err(unreachable(format!(
                "nothing listens there after {:?}",
                options.startup_timeout
            )));
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    let config = keys::agent_config(
        &options.connect,
        ATTEMPT,
        id,
        &options.key,
        options.root_ca.as_deref(),
    )
    .map_err(unreachable)?;
    zenoh::open(config)
        .wait()
        .map_err(|e| RemoteAgentError::NotAdmitted {
            id,
            connect: options.connect.clone(),
            why: e.to_string(),
        })
}

/// One vehicle's Zenoh ends, and the buffers a frame is decoded into.
struct ZenohPort<'a> {
    id: u32,
    frames: zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    uplink: zenoh::pubsub::Publisher<'a>,
    states: Vec<VehicleState>,
    beacons: Vec<Beacon>,
    heard: Vec<StateDelivery>,
    key: VehicleKey,
    /// A datagram as encoded, and as sent: after the key.
    out: Vec<u8>,
    sealed: Vec<u8>,
}

impl ZenohPort<'_> {
    /// Sends `self.out` after the vehicle's key.
    fn put(&mut self, action: &'static str) -> Result<(), RemoteAgentError> {
        self.sealed.clear();
        self.sealed.extend_from_slice(self.key.as_bytes());
        self.sealed.extend_from_slice(&self.out);
        self.uplink
            .put(self.sealed.as_slice())
            .wait()
            .map_err(|e| RemoteAgentError::Zenoh {
                id: self.id,
                action,
                why: e.to_string(),
            })
    }
}

impl AgentPort for ZenohPort<'_> {
    type Error = RemoteAgentError;

    /// The newest frame: only it is answered, but what older ones delivered is kept.
    fn next_frame(
        &mut self,
        _index: usize,
        _at_least: Option<u64>,
        timeout: Duration,
        agent: &mut Agent,
    ) -> Result<Next<'_>, RemoteAgentError> {
        let id = self.id;
        let mut next = wait_frame(&self.frames, id, timeout)?;
        let header = loop {
            let bytes = next.payload().to_bytes();
            if datagram::is_stop(&bytes) {
                return Ok(Next::Stopped);
            }
            let h = datagram::decode_frame(
                &bytes,
                &mut self.states,
                &mut self.beacons,
                &mut self.heard,
            )
            .map_err(|source| RemoteAgentError::Datagram { id, source })?;
            self.beacons.iter().for_each(|&b| agent.receive_beacon(b));
            self.heard.iter().for_each(|&d| agent.receive_state(d));
            match self.frames.try_recv() {
                Ok(Some(sample)) => next = sample,
                _ => break h,
            }
        };
        Ok(Next::Frame(PortFrame {
            header,
            states: &self.states,
        }))
    }

    /// The uplink (a leader's beacon, then the command), then the telemetry.
    fn send(&mut self, _index: usize, _tick: u64, step: &Step) -> Result<(), RemoteAgentError> {
        datagram::encode_uplink(step.beacon.as_ref(), &step.command, &mut self.out);
        self.put("sending a command")?;
        datagram::encode_telemetry(&step.telemetry, &mut self.out);
        self.put("sending telemetry")
    }

    fn unusable_frame(&self, _index: usize, tick: u64, source: SensingError) -> RemoteAgentError {
        RemoteAgentError::Sensing {
            id: self.id,
            tick,
            source,
        }
    }
}

/// Queries the join until a gateway answers: the run's id and its scenario.
fn join(
    session: &zenoh::Session,
    id: u32,
    options: &RemoteAgentOptions,
) -> Result<(String, Scenario), RemoteAgentError> {
    const ATTEMPT: Duration = Duration::from_millis(500);
    let started = Instant::now();
    while started.elapsed() < options.startup_timeout {
        if termination_requested() {
            return Err(RemoteAgentError::Interrupted { id });
        }
        let replies = session
            .get(keys::join_of(options.run.as_deref(), id))
            .payload(&options.key.as_bytes()[..])
            .timeout(ATTEMPT)
            .wait()
            .map_err(|e| RemoteAgentError::Zenoh {
                id,
                action: "joining",
                why: e.to_string(),
            })?;
        let attempt = Instant::now();
        while let Ok(reply) = replies.recv() {
            match reply.into_result() {
                Ok(sample) => {
                    let Some((run, _)) = keys::parse(sample.key_expr().as_str()) else {
                        continue;
                    };
                    let text = String::from_utf8_lossy(&sample.payload().to_bytes()).into_owned();
                    let scenario = Scenario::parse(&text, &format!("scenario of run {run}"))
                        .map_err(|source| RemoteAgentError::Scenario { id, source })?;
                    return Ok((run.to_owned(), scenario));
                }
                Err(e) => {
                    let why = String::from_utf8_lossy(&e.payload().to_bytes()).into_owned();
                    return Err(RemoteAgentError::Refused { id, why });
                }
            }
        }
        // No gateway yet: the query came back empty at once, or timed out.
        if let Some(rest) = ATTEMPT.checked_sub(attempt.elapsed()) {
            std::thread::sleep(rest.min(Duration::from_millis(100)));
        }
    }
    Err(RemoteAgentError::NotJoined {
        id,
        connect: options.connect.clone(),
        waited: options.startup_timeout,
    })
}

/// The next message for this agent, waiting at most `timeout`, in slices so a signal is
/// noticed.
fn wait_frame(
    frames: &zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    id: u32,
    timeout: Duration,
) -> Result<zenoh::sample::Sample, RemoteAgentError> {
    let until = Instant::now() + timeout;
    loop {
        let now = Instant::now();
        if now >= until {
            return Err(RemoteAgentError::WorldSilent {
                id,
                waited: timeout,
            });
        }
        if termination_requested() {
            return Err(RemoteAgentError::Interrupted { id });
        }
        let slice = (until - now).min(Duration::from_millis(100));
        match frames.recv_timeout(slice) {
            Ok(Some(sample)) => return Ok(sample),
            Ok(None) => {}
            Err(e) => {
                return Err(RemoteAgentError::Zenoh {
                    id,
                    action: "receiving a frame",
                    why: e.to_string(),
                });
            }
        }
    }
}
