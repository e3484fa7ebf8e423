//! What a [`Recorder`](super::Recorder) is asked to record ([`RecordOptions`]: channels,
//! rates, the live view) and the [`RecordCounts`] of what it wrote.

use std::time::Duration;

use super::Topic;
use super::TopicSet;
use crate::live::LiveServer;

/// Messages written per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecordCounts {
    pub(super) counts: [u64; Topic::ALL.len()],
}

impl RecordCounts {
    /// Messages written on `topic`.
    pub fn get(&self, topic: Topic) -> u64 {
        self.counts[topic.index()]
    }

    /// Messages written on all channels.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Every channel with its count, in [`Topic::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Topic, u64)> + '_ {
        Topic::ALL.iter().map(|&t| (t, self.get(t)))
    }
}

/// Longest wall time between two flushes of [`Recorder::flush_if_due`](super::Recorder::flush_if_due): what a process
/// killed outright loses at most, besides the messages still on their way to it.
pub const FLUSH_PERIOD: Duration = Duration::from_millis(500);

/// What a run records (`swarm run --record`, `--tf-rate`, `--sample-rate`, `--full-rate`)
/// and serves live (`--live`).
#[derive(Debug, Clone, PartialEq)]
pub struct RecordOptions {
    /// The channels written; none writes no file at all.
    pub topics: TopicSet,
    /// `/tf` messages per simulated second, at most one per frame: the 3D view needs far
    /// fewer than the control rate, and `/frame` keeps every frame. The first and the
    /// final frame are always written.
    pub tf_rate_hz: f64,
    /// `/telemetry`, `/command` and `/command_sent`: ticks kept per simulated second, by
    /// the tick a message answers (every `round(control rate / rate)`-th tick from tick
    /// 0), so that a kept tick has every agent's telemetry and command, sent and applied;
    /// `None`: every tick. These are most of a full-rate file and can be computed again
    /// from `/frame` (`swarm verify`, `swarm replay --agent`).
    pub sample_rate_hz: Option<f64>,
    /// `/safety`: measurements kept per simulated second, on the same kind of grid of
    /// ticks, and every frame in which a pair newly came inside the safety radius, and the
    /// final frame; `None`: every frame.
    pub safety_rate_hz: Option<f64>,
    /// Also publish every topic on this live view, whatever `topics` records: each
    /// message that a client subscribed to is encoded once, for the file and the view.
    pub live: Option<LiveServer>,
}

impl RecordOptions {
    /// The `/tf` rate unless told otherwise.
    pub const DEFAULT_TF_RATE_HZ: f64 = 50.0;
    /// The rate of `/telemetry`, `/command` and `/command_sent` unless told otherwise.
    pub const DEFAULT_SAMPLE_RATE_HZ: f64 = 10.0;
    /// The rate of `/safety` unless told otherwise: that of `/metrics`.
    pub const DEFAULT_SAFETY_RATE_HZ: f64 = swarm_measure::swarm_metrics::RATE_HZ;

    /// These options with every message of every topic kept: `/tf` at every frame, the
    /// sampled topics at every tick (`swarm run --full-rate`).
    pub fn full_rate(self) -> RecordOptions {
        RecordOptions {
            tf_rate_hz: f64::INFINITY,
            sample_rate_hz: None,
            safety_rate_hz: None,
            ..self
        }
    }
}

impl Default for RecordOptions {
    fn default() -> Self {
        RecordOptions {
            topics: TopicSet::ALL,
            tf_rate_hz: RecordOptions::DEFAULT_TF_RATE_HZ,
            sample_rate_hz: Some(RecordOptions::DEFAULT_SAMPLE_RATE_HZ),
            safety_rate_hz: Some(RecordOptions::DEFAULT_SAFETY_RATE_HZ),
            live: None,
        }
    }
}

/// Every how many ticks of `period_s` a topic at `rate_hz` is kept: at least 1 (every
/// tick), and 1 for `None`.
pub(super) fn ticks_between(rate_hz: Option<f64>, period_s: f64) -> u64 {
    rate_hz.map_or(1, |hz| ((1.0 / (hz * period_s)).round() as u64).max(1))
}
