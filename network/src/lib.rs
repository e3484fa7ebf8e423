//! The network layer of a swarm run: every message between the agents and the world, and
//! between agents, passes through one model of its link, in simulated time (DESIGN.md,
//! "Communication, in simulated time"). It holds no transport: the world's scheduler asks
//! it what becomes of each message and delivers accordingly, in the world process and in
//! the in-process runner alike, so a lockstep run with any model on repeats bit for bit.
//!
//! Channels: `command` (agent i → its vehicle, one link per agent) and `beacon` (group
//! leader → each follower, one link per pair). Each link draws from its own seeded stream
//! (module `link`); what the links did is counted per channel ([`ChannelStats`]).

mod histogram;
pub mod link;

pub use histogram::Histogram;
pub use link::{Ends, Fate, Link};

use swarm_schemas::Scenario;
use swarm_schemas::scenario::comm::{ChannelName, Comm, Failsafe};
use swarm_schemas::wire::{Beacon, LinkStats};

use link::LinkSetup;

/// Root of every link's random stream: the run's seed with this mixed in, so the links
/// draw numbers unrelated to the world truth's.
const COMM_DOMAIN: u64 = 0x636f_6d6d_6c69_6e6b;

/// What the links of one channel did over a run.
#[derive(Debug, Default)]
pub struct ChannelStats {
    pub sent: u64,
    pub delivered: u64,
    pub lost: u64,
    pub rate_limited: u64,
    pub blackout: u64,
    /// Age of each delivered message when it took effect (simulated ns).
    pub age: Histogram,
}

impl ChannelStats {
    fn count(&mut self, fate: Fate) {
        self.sent += 1;
        match fate {
            Fate::Delivered(_) => {}
            Fate::Lost => self.lost += 1,
            Fate::RateLimited => self.rate_limited += 1,
            Fate::Blackout => self.blackout += 1,
        }
    }

    /// A message sent at `sent_ns` took effect at `now_ns`.
    pub fn delivered(&mut self, sent_ns: u64, now_ns: u64) {
        self.delivered += 1;
        self.age.record(now_ns.saturating_sub(sent_ns));
    }

    /// The counts in their wire form.
    pub fn to_wire(&self) -> LinkStats {
        LinkStats {
            sent: self.sent,
            delivered: self.delivered,
            lost: self.lost,
            rate_limited: self.rate_limited,
            blackout: self.blackout,
            age: self.age.stats(),
        }
    }
}

/// Every link of a run.
pub struct Network {
    radius_m: f64,
    /// Per vehicle: its agent's command link.
    commands: Vec<Link>,
    /// Per vehicle: if it leads a group, each follower and the link to it.
    beacons: Vec<Vec<(u32, Link)>>,
    failsafe: Failsafe,
    pub command_stats: ChannelStats,
    pub beacon_stats: ChannelStats,
}

impl Network {
    /// The links of a (validated) `scenario`: its `[comm]` table, or perfect links.
    pub fn new(scenario: &Scenario) -> Network {
        let count = scenario.fleet.count;
        let default = Comm::default();
        let comm = scenario.comm.as_ref().unwrap_or(&default);
        let groups = &scenario.fleet.groups;
        let group_of = |v: usize| {
            groups
                .iter()
                .position(|g| g.leader == v || g.followers.contains(&v))
        };
        let link = |channel: ChannelName, index: u64, ends: Ends, spec| {
            Link::new(LinkSetup {
                channel,
                ends,
                spec,
                overrides: &comm.overrides,
                blackouts: &comm.blackouts,
                group_of: &group_of,
                rng: Link::stream(scenario.seed, COMM_DOMAIN, index, ends),
            })
        };
        let commands = (0..count)
            .map(|v| {
                let ends = Ends { from: v, to: None };
                link(ChannelName::Command, 0, ends, comm.command.as_ref())
            })
            .collect();
        let mut beacons: Vec<Vec<(u32, Link)>> = (0..count).map(|_| Vec::new()).collect();
        for group in groups {
            beacons[group.leader] = group
                .followers
                .iter()
                .map(|&f| {
                    let ends = Ends {
                        from: group.leader,
                        to: Some(f),
                    };
                    (
                        f as u32,
                        link(ChannelName::Beacon, 1, ends, comm.beacon.as_ref()),
                    )
                })
                .collect();
        }
        Network {
            radius_m: scenario.sensing.radius_m,
            commands,
            beacons,
            failsafe: comm.failsafe,
            command_stats: ChannelStats::default(),
            beacon_stats: ChannelStats::default(),
        }
    }

    /// What the command failsafe does, and when.
    pub fn failsafe(&self) -> Failsafe {
        self.failsafe
    }

    /// The fate of vehicle `vehicle`'s command sent at `sent_ns`; `None` for an id that
    /// names no vehicle (the world rejects it).
    pub fn send_command(&mut self, vehicle: u32, sent_ns: u64) -> Option<Fate> {
        let link = self.commands.get_mut(vehicle as usize)?;
        let fate = link.send(sent_ns, None, self.radius_m);
        self.command_stats.count(fate);
        Some(fate)
    }

    /// Sends `beacon` from its leader to each of the leader's followers, `distance(a, b)`
    /// apart; `delivered` gets each copy the link carries, addressed to its follower, and
    /// its due time.
    pub fn send_beacon(
        &mut self,
        beacon: &Beacon,
        distance: impl Fn(u32, u32) -> f64,
        mut delivered: impl FnMut(Beacon, u64),
    ) {
        let Some(links) = self.beacons.get_mut(beacon.leader as usize) else {
            return;
        };
        for (follower, link) in links {
            let d = distance(beacon.leader, *follower);
            let fate = link.send(beacon.sim_time_ns, Some(d), self.radius_m);
            self.beacon_stats.count(fate);
            if let Fate::Delivered(due) = fate {
                let copy = Beacon {
                    recipient: *follower,
                    ..*beacon
                };
                delivered(copy, due);
            }
        }
    }
}
