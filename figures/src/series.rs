//! The time series the figures draw, taken from a [`Recording`]: per-vehicle telemetry,
//! the frames' states and the world's truth at a telemetry sample's tick, all on the
//! simulated time of their tick.

use swarm_schemas::wire::{Telemetry, VehicleState, VehicleTruth};

use swarm_recorder::{RecordedFrame, RecordedTruth, Recording};

/// Points (simulated time in s, value) of one line. A non-finite value (a diverged
/// vehicle) breaks the line there.
pub type Points = Vec<(f64, f64)>;

/// A recording, indexed for the figures.
pub struct Run<'a> {
    pub recording: &'a Recording,
    /// Control period, s: tick k is at k × period.
    period_s: f64,
}

impl<'a> Run<'a> {
    pub fn new(recording: &'a Recording) -> Run<'a> {
        Run {
            recording,
            period_s: recording.run.scenario.timing.control_period_s,
        }
    }

    pub fn vehicles(&self) -> usize {
        self.recording.vehicles()
    }

    /// Simulated time of `tick`, s.
    pub fn time_s(&self, tick: u64) -> f64 {
        tick as f64 * self.period_s
    }

    /// From the first frame's time to the last's, s.
    pub fn time_range_s(&self) -> (f64, f64) {
        let frames = &self.recording.frames;
        let time = |f: Option<&RecordedFrame>| f.map_or(0.0, |f| f.sim_time_ns as f64 * 1e-9);
        let (first, last) = (time(frames.first()), time(frames.last()));
        (first, if last > first { last } else { first + 1.0 })
    }

    /// The frame of `tick`, if it was recorded.
    pub fn frame(&self, tick: u64) -> Option<&'a RecordedFrame> {
        at_tick(&self.recording.frames, tick, |f| f.tick)
    }

    /// The world's truth at `tick`, if it was recorded (runs with a `[truth]` table).
    pub fn truth(&self, tick: u64) -> Option<&'a RecordedTruth> {
        at_tick(&self.recording.truth, tick, |t| t.tick)
    }

    /// Per vehicle, `value` of each of its telemetry samples.
    pub fn telemetry(&self, value: impl Fn(&Telemetry) -> f64) -> Vec<Points> {
        self.telemetry_against(|t, _, _| Some(value(t)))
    }

    /// Per vehicle, `value` of each telemetry sample with the vehicle's state and truth
    /// at the sample's tick (`None` where its frame or truth is missing); samples for
    /// which `value` is `None` are left out.
    pub fn telemetry_against(
        &self,
        value: impl Fn(&Telemetry, Option<&VehicleState>, Option<&VehicleTruth>) -> Option<f64>,
    ) -> Vec<Points> {
        let mut lines = vec![Points::new(); self.vehicles()];
        for sample in &self.recording.telemetry {
            let t = &sample.message;
            let Some(line) = lines.get_mut(t.id as usize) else {
                continue;
            };
            let id = t.id as usize;
            let state = self.frame(t.tick).and_then(|f| f.states.get(id));
            let truth = self.truth(t.tick).and_then(|f| f.vehicles.get(id));
            if let Some(v) = value(t, state, truth) {
                line.push((self.time_s(t.tick), v));
            }
        }
        lines
    }

    /// Whether any vehicle's telemetry has a non-zero `value`: a controller leaves the
    /// fields it does not have at zero.
    pub fn has(&self, value: impl Fn(&Telemetry) -> f64) -> bool {
        self.recording
            .telemetry
            .iter()
            .any(|t| value(&t.message) != 0.0)
    }
}

/// The entry of `tick` in `entries`, which are in tick order, if there is one.
fn at_tick<T>(entries: &[T], tick: u64, tick_of: impl FnMut(&T) -> u64) -> Option<&T> {
    entries
        .binary_search_by_key(&tick, tick_of)
        .ok()
        .map(|i| &entries[i])
}
