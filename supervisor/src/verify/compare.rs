//! The comparison of a re-run's frames with a recording's, number by number and bit for
//! bit: plain data in, counts, the first divergence and the largest differences out.

use swarm_schemas::wire::{FrameHeader, VehicleState};

use swarm_recorder::RecordedFrame;

/// A quantity of a vehicle's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    Position,
    Velocity,
    Attitude,
    AngularVelocity,
}

impl Quantity {
    pub const ALL: [Quantity; 4] = [
        Quantity::Position,
        Quantity::Velocity,
        Quantity::Attitude,
        Quantity::AngularVelocity,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Attitude => "attitude",
            Quantity::AngularVelocity => "angular_velocity",
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Position => "m",
            Quantity::Velocity => "m/s",
            Quantity::Attitude => "",
            Quantity::AngularVelocity => "rad/s",
        }
    }

    fn components(self) -> &'static [&'static str] {
        match self {
            Quantity::Attitude => &["w", "x", "y", "z"],
            _ => &["x", "y", "z"],
        }
    }

    fn of(self, state: &VehicleState) -> &[f64] {
        match self {
            Quantity::Position => &state.position,
            Quantity::Velocity => &state.velocity,
            Quantity::Attitude => &state.attitude,
            Quantity::AngularVelocity => &state.angular_velocity,
        }
    }
}

/// One number of a vehicle's state, e.g. `position.z`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    pub quantity: Quantity,
    pub component: usize,
}

impl std::fmt::Display for Field {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let component = self.quantity.components()[self.component];
        write!(f, "{}.{component}", self.quantity.name())
    }
}

/// What differs in a frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Mismatch {
    /// A number of a vehicle's state differs in its bits.
    Value {
        vehicle: u32,
        field: Field,
        recorded: f64,
        rerun: f64,
    },
    /// The frame itself: its time, its number of vehicles or their ids.
    Frame(String),
}

/// The first frame that differs, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    pub tick: u64,
    pub sim_time_ns: u64,
    pub mismatch: Mismatch,
}

/// The largest absolute difference of one quantity over the compared frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Largest {
    pub difference: f64,
    pub tick: u64,
    pub vehicle: u32,
    pub field: Field,
}

/// How far the re-run's positions are from the recorded ones at one frame: the largest
/// distance over the vehicles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deviation {
    pub tick: u64,
    pub sim_time_ns: u64,
    pub distance_m: f64,
    pub vehicle: u32,
}

/// Compares a re-run, frame by frame as it runs, with the recorded frames (in tick
/// order). Frames up to `exact_through` (all without it) must be identical; later ones
/// are measured only.
#[derive(Debug)]
pub struct FrameComparison<'r> {
    recorded: &'r [RecordedFrame],
    next: usize,
    exact_through: Option<u64>,
    outcome: Comparison,
}

/// What the comparison found.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Comparison {
    /// Frames present in both.
    pub compared: u64,
    /// Of those, frames that had to be identical.
    pub compared_exact: u64,
    /// Re-run frames before the recording's last one that the recording lacks (lost by
    /// the recorder).
    pub missing: u64,
    /// Re-run frames after the recording's last one (the run ended early, or a
    /// recovered file lost its end).
    pub after_end: u64,
    /// Recorded frames the re-run has no counterpart for (a repeated tick, or ticks past
    /// the re-run's end): a difference too.
    pub unmatched: u64,
    /// Ticks of the first and the last compared frame.
    pub ticks: Option<(u64, u64)>,
    /// The first difference in a frame that had to be identical.
    pub first: Option<Divergence>,
    /// Per quantity, in [`Quantity::ALL`]'s order: the largest difference over every
    /// compared frame.
    pub largest: [Option<Largest>; 4],
    /// Per compared frame after `exact_through`: the position deviation.
    pub deviation: Vec<Deviation>,
}

impl Comparison {
    /// Whether every frame that had to be identical is, and nothing recorded is left
    /// without a counterpart.
    pub fn identical(&self) -> bool {
        self.first.is_none() && self.unmatched == 0
    }
}

impl<'r> FrameComparison<'r> {
    /// A comparison with `recorded`, sorted by tick.
    pub fn new(recorded: &'r [RecordedFrame], exact_through: Option<u64>) -> FrameComparison<'r> {
        FrameComparison {
            recorded,
            next: 0,
            exact_through,
            outcome: Comparison::default(),
        }
    }

    /// Compares the re-run's frame `header` with the recorded frame of its tick, if any.
    pub fn observe(&mut self, header: &FrameHeader, states: &[VehicleState]) {
        let tick = header.tick;
        while self.recorded.get(self.next).is_some_and(|r| r.tick < tick) {
            self.outcome.unmatched += 1;
            self.next += 1;
        }
        let Some(recorded) = self.recorded.get(self.next).filter(|r| r.tick == tick) else {
            if self.next < self.recorded.len() {
                self.outcome.missing += 1;
            } else {
                self.outcome.after_end += 1;
            }
            return;
        };
        self.next += 1;
        let exact = self.exact_through.is_none_or(|last| tick <= last);
        let outcome = &mut self.outcome;
        outcome.compared += 1;
        outcome.ticks = Some((outcome.ticks.map_or(tick, |(first, _)| first), tick));
        if exact {
            outcome.compared_exact += 1;
        }
        let mismatch = compare(recorded, header.sim_time_ns, states, &mut outcome.largest);
        if exact && outcome.first.is_none() {
            outcome.first = mismatch.map(|mismatch| Divergence {
                tick,
                sim_time_ns: header.sim_time_ns,
                mismatch,
            });
        }
        if !exact {
            let deviation = recorded
                .states
                .iter()
                .zip(states)
                .map(|(r, s)| (distance(&r.position, &s.position), s.id))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((distance_m, vehicle)) = deviation {
                outcome.deviation.push(Deviation {
                    tick,
                    sim_time_ns: header.sim_time_ns,
                    distance_m,
                    vehicle,
                });
            }
        }
    }

    /// The outcome, once the re-run has ended; recorded frames not reached count as
    /// unmatched.
    pub fn finish(mut self) -> Comparison {
        self.outcome.unmatched += (self.recorded.len() - self.next) as u64;
        self.outcome
    }
}

/// The first mismatch of a recorded frame with the re-run's, in vehicle and field order;
/// updates `largest` with every number.
fn compare(
    recorded: &RecordedFrame,
    sim_time_ns: u64,
    states: &[VehicleState],
    largest: &mut [Option<Largest>; 4],
) -> Option<Mismatch> {
    if recorded.sim_time_ns != sim_time_ns {
        return Some(Mismatch::Frame(format!(
            "simulated time: recorded {} ns, re-run {sim_time_ns} ns",
            recorded.sim_time_ns
        )));
    }
    if recorded.states.len() != states.len() {
        return Some(Mismatch::Frame(format!(
            "vehicles: recorded {}, re-run {}",
            recorded.states.len(),
            states.len()
        )));
    }
    let mut first = None;
    for (r, s) in recorded.states.iter().zip(states) {
        if r.id != s.id {
            first.get_or_insert_with(|| {
                Mismatch::Frame(format!("vehicle ids: recorded {}, re-run {}", r.id, s.id))
            });
            continue;
        }
        for (q, quantity) in Quantity::ALL.into_iter().enumerate() {
            for (component, (&a, &b)) in quantity.of(r).iter().zip(quantity.of(s)).enumerate() {
                let field = Field {
                    quantity,
                    component,
                };
                let difference = (a - b).abs();
                if largest[q].is_none_or(|l| difference > l.difference) {
                    largest[q] = Some(Largest {
                        difference,
                        tick: recorded.tick,
                        vehicle: s.id,
                        field,
                    });
                }
                if a.to_bits() != b.to_bits() {
                    first.get_or_insert(Mismatch::Value {
                        vehicle: s.id,
                        field,
                        recorded: a,
                        rerun: b,
                    });
                }
            }
        }
    }
    first
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(id: u32, x: f64) -> VehicleState {
        VehicleState {
            position: [x, 0.0, -1.0],
            attitude: [1.0, 0.0, 0.0, 0.0],
            id,
            ..VehicleState::default()
        }
    }

    fn frame(tick: u64, xs: &[f64]) -> RecordedFrame {
        RecordedFrame {
            tick,
            sim_time_ns: tick * 2_000_000,
            states: xs
                .iter()
                .enumerate()
                .map(|(i, &x)| state(i as u32, x))
                .collect(),
        }
    }

    fn header(tick: u64) -> FrameHeader {
        FrameHeader {
            tick,
            sim_time_ns: tick * 2_000_000,
            flags: 0,
        }
    }

    /// Feeds re-run frames `rerun` (tick, positions) to a comparison with `recorded`.
    fn run(recorded: &[RecordedFrame], exact: Option<u64>, rerun: &[RecordedFrame]) -> Comparison {
        let mut comparison = FrameComparison::new(recorded, exact);
        for f in rerun {
            comparison.observe(&header(f.tick), &f.states);
        }
        comparison.finish()
    }

    #[test]
    fn identical_frames_compare_equal() {
        let frames: Vec<_> = (0..5).map(|t| frame(t, &[t as f64, 1.0])).collect();
        let c = run(&frames, None, &frames);
        assert!(c.identical());
        assert_eq!(
            (c.compared, c.compared_exact, c.ticks),
            (5, 5, Some((0, 4)))
        );
        assert_eq!(c.largest[0].unwrap().difference, 0.0);
    }

    #[test]
    fn one_bit_is_a_divergence_located_by_tick_vehicle_and_field() {
        let rerun: Vec<_> = (0..5).map(|t| frame(t, &[0.5, 1.0])).collect();
        let mut recorded = rerun.clone();
        let z = &mut recorded[3].states[1].position[2];
        *z = f64::from_bits(z.to_bits() + 1);
        recorded[4].states[0].velocity[0] = 2.0;
        let c = run(&recorded, None, &rerun);
        assert!(!c.identical());
        let first = c.first.unwrap();
        assert_eq!(first.tick, 3);
        let Mismatch::Value {
            vehicle,
            field,
            recorded: a,
            rerun: b,
        } = first.mismatch
        else {
            panic!("{:?}", first.mismatch)
        };
        assert_eq!((vehicle, field.to_string()), (1, "position.z".to_owned()));
        assert_eq!((a, b), (recorded[3].states[1].position[2], -1.0));
        let velocity = c.largest[1].unwrap();
        assert_eq!((velocity.difference, velocity.tick), (2.0, 4));
        assert_eq!(velocity.field.to_string(), "velocity.x");
    }

    #[test]
    fn negative_zero_differs_from_zero() {
        let rerun = [frame(0, &[0.0])];
        let recorded = [frame(0, &[-0.0])];
        assert!(!run(&recorded, None, &rerun).identical());
    }

    #[test]
    fn missing_frames_are_counted_not_compared() {
        let rerun: Vec<_> = (0..10).map(|t| frame(t, &[1.0])).collect();
        let recorded: Vec<_> = rerun
            .iter()
            .filter(|f| ![2, 3, 8, 9].contains(&f.tick))
            .cloned()
            .collect();
        let c = run(&recorded, None, &rerun);
        assert!(c.identical());
        assert_eq!((c.compared, c.missing, c.after_end), (6, 2, 2));
    }

    #[test]
    fn past_exact_through_differences_are_measured_not_judged() {
        let rerun: Vec<_> = (0..4).map(|t| frame(t, &[0.0, 5.0])).collect();
        let recorded: Vec<_> = (0..4).map(|t| frame(t, &[0.1 * t as f64, 5.0])).collect();
        let c = run(&recorded, Some(0), &rerun);
        assert!(c.identical(), "{:?}", c.first);
        assert_eq!((c.compared, c.compared_exact), (4, 1));
        let ticks: Vec<u64> = c.deviation.iter().map(|d| d.tick).collect();
        assert_eq!(ticks, [1, 2, 3]);
        for d in &c.deviation {
            assert!((d.distance_m - 0.1 * d.tick as f64).abs() < 1e-15, "{d:?}");
        }
        assert!(c.deviation.iter().all(|d| d.vehicle == 0));
        assert!(!run(&recorded, Some(1), &rerun).identical());
    }

    #[test]
    fn recorded_frames_without_a_counterpart_are_a_difference() {
        let rerun: Vec<_> = (0..3).map(|t| frame(t, &[1.0])).collect();
        let mut recorded = rerun.clone();
        recorded.push(frame(3, &[1.0]));
        let c = run(&recorded, None, &rerun);
        assert_eq!(c.unmatched, 1);
        assert!(!c.identical());
        let c = run(&recorded[..2], None, &rerun[..2]);
        assert!(c.identical());
        let wrong_time = RecordedFrame {
            sim_time_ns: 1,
            ..frame(0, &[1.0])
        };
        let c = run(&[wrong_time], None, &rerun[..1]);
        assert!(matches!(c.first.unwrap().mismatch, Mismatch::Frame(_)));
    }
}
