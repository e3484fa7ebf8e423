//! Changes to a scenario given on the command line (`--duration`, `--seed`, and the quick
//! link settings `--latency`, `--jitter`, `--loss` on the channels `--links` names, and
//! `--agent-cmd`):
//! merged into the file's values before
//! the scenario is validated, once, here, so every check sees what will run.

use std::path::Path;

use swarm_schemas::Scenario;
use swarm_schemas::channel::Channel;
use swarm_schemas::scenario::comm::{Comm, Jitter, Link};
use swarm_schemas::scenario::{External, ScenarioError};

/// Command-line overrides of a scenario.
#[derive(Debug, Clone, Default, PartialEq, clap::Args)]
pub struct Overrides {
    /// Simulated time to run instead of the scenario's duration.
    #[arg(long, value_name = "SECONDS", value_parser = positive)]
    pub duration: Option<f64>,
    /// Seed instead of the scenario's.
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Latency of every link of the `--links` channels, e.g. `5ms` (a bare number is
    /// seconds); replaces their `[comm.<channel>]` `latency_s`.
    #[arg(long, value_name = "DURATION", value_parser = duration_s)]
    pub latency: Option<f64>,
    /// Uniform jitter of every link of the `--links` channels, from 0 to this, e.g. `1ms`.
    #[arg(long, value_name = "DURATION", value_parser = duration_s)]
    pub jitter: Option<f64>,
    /// Probability that a message on the `--links` channels is lost, in [0, 1].
    #[arg(long, value_name = "P")]
    pub loss: Option<f64>,
    /// The channels `--latency`, `--jitter` and `--loss` set [default: command,beacon].
    /// `own_state` and `neighbour_state` make the agents perceive states through their
    /// links instead of the frame (given alone, with perfect links).
    #[arg(long, value_name = "CHANNEL,...", value_delimiter = ',', value_parser = channel_parser())]
    pub links: Vec<Channel>,
    /// Fly the scenario's `[external]` vehicles (every vehicle, if it has no such table)
    /// with this program, one process each: its words, split at spaces, replace
    /// `external.command`, with `{id}`, `{run}`, `{scenario}` and `{out}` replaced per
    /// vehicle (docs/external-agents.md). E.g. `--agent-cmd 'python3 my_agent.py'`.
    #[arg(long, value_name = "COMMAND")]
    pub agent_cmd: Option<String>,
}

/// The channels the quick link settings apply to by default.
pub const DEFAULT_CHANNELS: [Channel; 2] = [Channel::Command, Channel::Beacon];

/// `--links`'s parser: a channel by its name, the names listed in `--help`.
pub fn channel_parser() -> impl clap::builder::TypedValueParser<Value = Channel> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(Channel::ALL.map(Channel::name))
        .map(|name: String| Channel::from_name(&name).expect("one of the names offered"))
}

/// `channel`'s link model in `comm`, if the table is there.
pub fn link_of(comm: &Comm, channel: Channel) -> Option<&Link> {
    match channel {
        Channel::Command => comm.command.as_ref(),
        Channel::Beacon => comm.beacon.as_ref(),
        Channel::OwnState => comm.own_state.as_ref(),
        Channel::NeighbourState => comm.neighbour_state.as_ref(),
    }
}

fn link_mut(comm: &mut Comm, channel: Channel) -> &mut Option<Link> {
    match channel {
        Channel::Command => &mut comm.command,
        Channel::Beacon => &mut comm.beacon,
        Channel::OwnState => &mut comm.own_state,
        Channel::NeighbourState => &mut comm.neighbour_state,
    }
}

impl Overrides {
    /// Loads `path` with these overrides and validates the result.
    pub fn load(&self, path: &Path) -> Result<Scenario, ScenarioError> {
        let keys = self.keys();
        let keys: Vec<&str> = keys.iter().map(String::as_str).collect();
        Scenario::load_with(path, &keys, |s| self.apply(s))
    }

    /// The channels the quick link settings apply to.
    pub fn channels(&self) -> &[Channel] {
        if self.links.is_empty() {
            &DEFAULT_CHANNELS
        } else {
            &self.links
        }
    }

    /// The scenario keys these overrides set.
    fn keys(&self) -> Vec<String> {
        let mut keys = Vec::new();
        if self.duration.is_some() {
            keys.push("timing.duration_s".to_owned());
        }
        if self.seed.is_some() {
            keys.push("seed".to_owned());
        }
        if self.agent_cmd.is_some() {
            keys.push("external.command".to_owned());
        }
        for (set, field) in [
            (self.latency.is_some(), "latency_s"),
            (self.jitter.is_some(), "jitter"),
            (self.loss.is_some(), "loss"),
        ] {
            if set {
                for channel in self.channels() {
                    keys.push(format!("comm.{}.{field}", channel.name()));
                }
            }
        }
        keys
    }

    /// Writes the overrides into `s`.
    pub fn apply(&self, s: &mut Scenario) {
        if let Some(duration) = self.duration {
            s.timing.duration_s = duration;
        }
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        if let Some(command) = &self.agent_cmd {
            let external = s.external.get_or_insert_with(External::default);
            external.command = command.split_whitespace().map(str::to_owned).collect();
        }
        // `--links` alone puts those channels' links in place, perfect unless set.
        let settings = self.latency.is_some() || self.jitter.is_some() || self.loss.is_some();
        if !settings && self.links.is_empty() {
            return;
        }
        let comm = s.comm.get_or_insert_with(Comm::default);
        for channel in self.channels() {
            let link = link_mut(comm, *channel).get_or_insert_with(Link::default);
            if let Some(latency) = self.latency {
                link.latency_s = latency;
            }
            if let Some(width) = self.jitter {
                link.jitter = Some(Jitter::Uniform { width_s: width });
            }
            if let Some(loss) = self.loss {
                link.loss = loss;
            }
        }
    }
}

/// A positive finite number of seconds (or other unit), for `value_parser`.
pub fn positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
        Ok(s) => Err(format!("must be a positive number, got {s}")),
        Err(e) => Err(e.to_string()),
    }
}

/// A finite number ≥ 0 (a simulated time, s), for `value_parser`.
pub fn non_negative(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s >= 0.0 => Ok(s),
        Ok(s) => Err(format!("must be a number ≥ 0, got {s}")),
        Err(e) => Err(e.to_string()),
    }
}

/// A duration in seconds from `5ms`, `250us`, `1.5s`, `2ns` or a bare number of seconds.
pub fn duration_s(text: &str) -> Result<f64, String> {
    let text = text.trim();
    let split = text
        .find(|c: char| c.is_ascii_alphabetic() || c == 'µ')
        .unwrap_or(text.len());
    let (number, unit) = text.split_at(split);
    let scale = match unit {
        "" | "s" => 1.0,
        "ms" => 1e-3,
        "us" | "µs" => 1e-6,
        "ns" => 1e-9,
        other => {
            return Err(format!(
                "unknown unit `{other}` (hint: use s, ms, us or ns)"
            ));
        }
    };
    match number.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v * scale),
        Ok(v) => Err(format!("must be a duration >= 0, got {v}")),
        Err(_) => Err(format!("`{text}` is not a duration (e.g. 5ms, 0.5s, 0)")),
    }
}

#[cfg(test)]
mod tests;
