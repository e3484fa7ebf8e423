//! `comm_ages.png`: what each vehicle's links did over time, from `/comm` (runs with a
//! `[comm]` table): per channel, the mean age of the messages that took effect in each
//! interval between two `/comm` samples (0.1 s), and the share of the messages sent in it
//! that were dropped (lost, above the rate or in a blackout). `/comm` holds counts since
//! the start; the intervals are their differences.

use super::legend;
use super::series::{Points, Run};
use super::time_chart::{Panel, TimeFigure, vehicle_lines};
use swarm_recorder::RecordedLinkCounts;

pub const FILE: &str = "comm_ages.png";

/// The figure, or `None` when the run recorded no link counts or no link carried anything.
pub fn figure(run: &Run) -> Option<TimeFigure> {
    let count = run.vehicles();
    // Per channel, in the order they first appear.
    let mut channels: Vec<(String, Channel)> = Vec::new();
    for sample in &run.recording.comm {
        let time = run.time_s(sample.message.tick);
        for link in &sample.message.links {
            let vehicle = link.vehicle as usize;
            if vehicle >= count {
                continue;
            }
            let index = match channels.iter().position(|(c, _)| *c == link.channel) {
                Some(i) => i,
                None => {
                    channels.push((link.channel.clone(), Channel::new(count)));
                    channels.len() - 1
                }
            };
            channels[index].1.add(vehicle, time, link);
        }
    }
    let panels: Vec<Panel> = channels
        .into_iter()
        .filter(|(_, c)| c.sent > 0)
        .flat_map(|(name, c)| {
            // Spaces, not the TOML names' underscores, which the bundled font sets apart.
            let name = name.replace('_', " ");
            [
                Panel::new(format!("{name}: age (ms)"), vehicle_lines(c.age_ms)).starting_at_zero(),
                Panel::new(format!("{name}: dropped (%)"), vehicle_lines(c.dropped_pct))
                    .starting_at_zero(),
            ]
        })
        .collect();
    if panels.is_empty() {
        return None;
    }
    Some(TimeFigure {
        title: format!(
            "{}: links per vehicle, mean age when taking effect and share dropped, per 0.1 s",
            run.recording.run.scenario.name
        ),
        panels,
        legend: legend::vehicles(&run.recording.run.scenario),
        time_s: run.time_range_s(),
    })
}

/// One channel's lines, built sample by sample.
struct Channel {
    age_ms: Vec<Points>,
    dropped_pct: Vec<Points>,
    previous: Vec<Option<RecordedLinkCounts>>,
    /// Messages sent on the channel, all vehicles.
    sent: u64,
}

impl Channel {
    fn new(count: usize) -> Channel {
        Channel {
            age_ms: vec![Points::new(); count],
            dropped_pct: vec![Points::new(); count],
            previous: vec![None; count],
            sent: 0,
        }
    }

    /// Adds vehicle `v`'s counts at `time`: the interval since its previous sample.
    fn add(&mut self, v: usize, time: f64, now: &RecordedLinkCounts) {
        let zero = RecordedLinkCounts {
            counts: Default::default(),
            age_mean_ms: 0.0,
            ..now.clone()
        };
        let before = self.previous[v].take().unwrap_or(zero);
        self.sent += now.counts.sent.saturating_sub(before.counts.sent);
        let delivered = now.counts.delivered.saturating_sub(before.counts.delivered);
        // The mean over the interval from the two running means and counts; a gap where
        // nothing took effect.
        let age = if delivered > 0 {
            let sum = |c: &RecordedLinkCounts| c.age_mean_ms * c.counts.delivered as f64;
            // The means are rounded to whole nanoseconds: keep a difference of them >= 0.
            ((sum(now) - sum(&before)) / delivered as f64).max(0.0)
        } else {
            f64::NAN
        };
        self.age_ms[v].push((time, age));
        let dropped = |c: &RecordedLinkCounts| c.counts.dropped();
        let sent = now.counts.sent.saturating_sub(before.counts.sent);
        let share = if sent > 0 {
            100.0 * dropped(now).saturating_sub(dropped(&before)) as f64 / sent as f64
        } else {
            f64::NAN
        };
        self.dropped_pct[v].push((time, share));
        self.previous[v] = Some(now.clone());
    }
}
