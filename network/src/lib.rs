//! The network layer of a swarm run: every message between the agents and the world, and
//! between agents, passes through one model of its link, in simulated time (DESIGN.md,
//! "Communication, in simulated time"). It holds no transport: the world's scheduler asks
//! it what becomes of each message and delivers accordingly, in the world process and in
//! the in-process runner alike, so a lockstep run with any model on repeats bit for bit.
//!
//! Channels: `command` (agent i → its vehicle, one link per agent), `beacon` (group
//! leader → each follower, one link per pair), and, when the scenario models them,
//! `own_state` (vehicle i's state → agent i) and `neighbour_state` (vehicle j's state →
//! agent i, one link per ordered pair). Each link draws from its own seeded stream
//! (module `link`); what the links did is counted per channel ([`ChannelCounts`]).

mod histogram;
pub mod link;

pub use histogram::Histogram;
pub use link::{Ends, Fate, LinkState};

use swarm_schemas::Scenario;
use swarm_schemas::channel::Channel;
use swarm_schemas::scenario::comm::{ChannelName, Comm, Failsafe};
use swarm_schemas::wire::{AgentLinkStats, Beacon, LinkCounts, LinkStats};

use link::LinkSetup;

/// Root of every link's random stream: the run's seed with this mixed in, so the links
/// draw numbers unrelated to the world truth's.
const COMM_DOMAIN: u64 = 0x636f_6d6d_6c69_6e6b;

/// What the links of one channel did over a run, in all and per vehicle.
#[derive(Debug, Default)]
pub struct ChannelCounts {
    pub counts: LinkCounts,
    /// Age of each delivered message when it took effect (simulated ns).
    pub age: Histogram,
    /// The same counts per vehicle (the sender of a command, the recipient of a beacon or
    /// a state), with the age's sum and maximum instead of a histogram.
    per_vehicle: Vec<VehicleCounts>,
}

#[derive(Debug, Clone, Copy, Default)]
struct VehicleCounts {
    counts: LinkCounts,
    age_sum_ns: u64,
    age_max_ns: u64,
}

/// The counter of `counts` that a message of fate `fate` adds to, beside `sent`; `None`
/// for a delivery, which is counted when it takes effect.
fn tally(counts: &mut LinkCounts, fate: Fate) -> Option<&mut u64> {
    match fate {
        Fate::Delivered(_) => None,
        Fate::Lost => Some(&mut counts.lost),
        Fate::RateLimited => Some(&mut counts.rate_limited),
        Fate::Blackout => Some(&mut counts.blackout),
    }
}

impl ChannelCounts {
    fn for_fleet(count: usize) -> ChannelCounts {
        ChannelCounts {
            per_vehicle: vec![VehicleCounts::default(); count],
            ..ChannelCounts::default()
        }
    }

    /// What became of a message for `vehicle`.
    fn count(&mut self, vehicle: usize, fate: Fate) {
        let each = self.per_vehicle.get_mut(vehicle).map(|v| &mut v.counts);
        for counts in std::iter::once(&mut self.counts).chain(each) {
            counts.sent += 1;
            if let Some(n) = tally(counts, fate) {
                *n += 1;
            }
        }
    }

    /// A message for `vehicle` sent at `sent_ns` took effect at `now_ns`.
    pub fn delivered(&mut self, vehicle: usize, sent_ns: u64, now_ns: u64) {
        let age = now_ns.saturating_sub(sent_ns);
        self.counts.delivered += 1;
        self.age.record(age);
        if let Some(v) = self.per_vehicle.get_mut(vehicle) {
            v.counts.delivered += 1;
            v.age_sum_ns += age;
            v.age_max_ns = v.age_max_ns.max(age);
        }
    }

    /// Vehicle `vehicle`'s counts on this channel (`channel`, an [`AgentLinkStats`]
    /// constant).
    fn vehicle_stats(&self, vehicle: usize, channel: u32) -> AgentLinkStats {
        let v = self.per_vehicle.get(vehicle).copied().unwrap_or_default();
        AgentLinkStats {
            vehicle: vehicle as u32,
            channel,
            counts: v.counts,
            age_mean_ns: v.age_sum_ns.checked_div(v.counts.delivered).unwrap_or(0),
            age_max_ns: v.age_max_ns,
        }
    }

    /// The counts in their wire form.
    pub fn to_wire(&self) -> LinkStats {
        LinkStats {
            counts: self.counts,
            age: self.age.stats(),
        }
    }
}

/// Every link of a run.
pub struct Network {
    /// The scenario has a `[comm]` table (links may be perfect all the same).
    modelled: bool,
    radius_m: f64,
    /// Per vehicle: its agent's command link.
    commands: Vec<LinkState>,
    /// Per vehicle: if it leads a group, each follower and the link to it.
    beacons: Vec<Vec<(u32, LinkState)>>,
    /// The state channels, when modelled.
    states: Option<StateLinks>,
    failsafe: Failsafe,
    pub command_stats: ChannelCounts,
    pub beacon_stats: ChannelCounts,
    pub own_state_stats: ChannelCounts,
    pub neighbour_state_stats: ChannelCounts,
}

/// The links of the state channels.
struct StateLinks {
    count: usize,
    /// Per vehicle: its state to its own agent.
    own: Vec<LinkState>,
    /// Vehicle `from`'s state to agent `to` at `from * count + to` (the diagonal unused).
    neighbour: Vec<LinkState>,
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
            LinkState::new(LinkSetup {
                channel,
                ends,
                spec,
                overrides: &comm.overrides,
                blackouts: &comm.blackouts,
                group_of: &group_of,
                rng: LinkState::stream(scenario.seed, COMM_DOMAIN, index, ends),
            })
        };
        let commands = (0..count)
            .map(|v| {
                let ends = Ends { from: v, to: None };
                link(ChannelName::Command, 0, ends, comm.command.as_ref())
            })
            .collect();
        let mut beacons: Vec<Vec<(u32, LinkState)>> = (0..count).map(|_| Vec::new()).collect();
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
        let states = comm.models_states().then(|| {
            let own = (0..count)
                .map(|v| {
                    let ends = Ends {
                        from: v,
                        to: Some(v),
                    };
                    link(ChannelName::OwnState, 2, ends, comm.own_state.as_ref())
                })
                .collect();
            let neighbour = (0..count * count)
                .map(|k| {
                    let ends = Ends {
                        from: k / count,
                        to: Some(k % count),
                    };
                    link(
                        ChannelName::NeighbourState,
                        3,
                        ends,
                        comm.neighbour_state.as_ref(),
                    )
                })
                .collect();
            StateLinks {
                count,
                own,
                neighbour,
            }
        });
        Network {
            modelled: scenario.comm.is_some(),
            radius_m: scenario.sensing.radius_m,
            commands,
            beacons,
            states,
            failsafe: comm.failsafe,
            command_stats: ChannelCounts::for_fleet(count),
            beacon_stats: ChannelCounts::for_fleet(count),
            own_state_stats: ChannelCounts::for_fleet(count),
            neighbour_state_stats: ChannelCounts::for_fleet(count),
        }
    }

    /// Every vehicle's counts on every channel so far, into `out` (cleared first): in
    /// vehicle order, the channels in the order of the [`AgentLinkStats`] constants.
    pub fn vehicle_stats(&self, out: &mut Vec<AgentLinkStats>) {
        out.clear();
        let channels = [
            (&self.command_stats, Channel::Command.number()),
            (&self.beacon_stats, Channel::Beacon.number()),
            (&self.own_state_stats, Channel::OwnState.number()),
            (
                &self.neighbour_state_stats,
                Channel::NeighbourState.number(),
            ),
        ];
        for vehicle in 0..self.commands.len() {
            for (stats, channel) in channels {
                out.push(stats.vehicle_stats(vehicle, channel));
            }
        }
    }

    /// Whether the scenario has a `[comm]` table, so that what the links do is reported.
    pub fn is_modelled(&self) -> bool {
        self.modelled
    }

    /// Whether the state channels are modelled, so agents perceive what they deliver
    /// rather than the frame.
    pub fn models_states(&self) -> bool {
        self.states.is_some()
    }

    /// The fate of vehicle `vehicle`'s state, measured at `sent_ns`, on its way to its
    /// own agent; `None` without state channels.
    pub fn send_own_state(&mut self, vehicle: usize, sent_ns: u64) -> Option<Fate> {
        let link = self.states.as_mut()?.own.get_mut(vehicle)?;
        let fate = link.send(sent_ns, None, self.radius_m);
        self.own_state_stats.count(vehicle, fate);
        Some(fate)
    }

    /// The fate of vehicle `from`'s state, measured at `sent_ns`, on its way to agent
    /// `to`, `distance_m` away; `None` without state channels.
    pub fn send_neighbour_state(
        &mut self,
        from: usize,
        to: usize,
        sent_ns: u64,
        distance_m: f64,
    ) -> Option<Fate> {
        let states = self.states.as_mut()?;
        let link = states.neighbour.get_mut(from * states.count + to)?;
        let fate = link.send(sent_ns, Some(distance_m), self.radius_m);
        self.neighbour_state_stats.count(to, fate);
        Some(fate)
    }

    /// The sensing radius, m: the farthest a neighbour's state is sent.
    pub fn radius_m(&self) -> f64 {
        self.radius_m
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
        self.command_stats.count(vehicle as usize, fate);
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
            self.beacon_stats.count(*follower as usize, fate);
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
