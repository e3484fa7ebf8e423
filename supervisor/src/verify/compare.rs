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
mod tests;
