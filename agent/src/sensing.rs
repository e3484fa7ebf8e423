//! The sensing layer: what one vehicle knows of the world at a tick. The controller sees
//! the world only through the [`Perception`] built here, in-process and in the agent
//! process alike, so limited sensing is enforced in one place.
//!
//! Linear velocity is measured only for controllers that assume it (Controller 2 does
//! not, thesis §4.3): without it, [`OwnState::velocity`] and
//! [`Neighbour::relative_velocity`] are `None`, so a controller cannot read the true
//! velocity by mistake; it must estimate it from positions.
//!
//! A follower's leader reaches it on the leader's beacon (module `beacon`), under the same
//! range limit: [`Sensing::perceive_leader`] accepts a beacon only from inside the sensing
//! radius and no older than [`Beacon::MAX_AGE_S`].
//!
//! With the network layer's state channels, the states come from what the links delivered
//! ([`Heard`], [`Sensing::perceive_heard`]) instead of the frame: each with its age, the
//! own state however old, a neighbour's while its newest state is fresher than the
//! timeout. Controllers use the newest state they have.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use swarm_schemas::wire::{Beacon, FrameHeader, VehicleState};

use crate::heard::Heard;

/// The vehicle's own measured state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnState {
    pub position: Vector3<f64>,
    /// Measured linear velocity; `None` when the sensing layer withholds it.
    pub velocity: Option<Vector3<f64>>,
    pub attitude: UnitQuaternion<f64>,
    pub angular_velocity: Vector3<f64>,
    /// How old the measurement is, s: 0 from the frame, the link's delay with state
    /// channels.
    pub age_s: f64,
}

/// A vehicle inside the sensing radius, seen relative to the observer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbour {
    pub id: u32,
    /// p_ij = p_i − p_j (thesis (4.6)).
    pub relative_position: Vector3<f64>,
    /// v_ij = v_i − v_j; `None` when the sensing layer withholds linear velocity.
    pub relative_velocity: Option<Vector3<f64>>,
    /// How old the neighbour's state is, s (its own; the observer's is in [`OwnState`]).
    pub age_s: f64,
}

/// What a follower knows of its leader from the leader's last beacon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeaderState {
    /// When the leader measured it.
    pub time_s: f64,
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    /// The acceleration the leader's command produces, as the leader estimates it.
    pub acceleration: Vector3<f64>,
    /// The leader's heading reference ψ_d, ψ̇_d, ψ̈_d.
    pub heading: [f64; 3],
}

/// Everything a controller may use at one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Perception {
    pub tick: u64,
    pub time_s: f64,
    pub own: OwnState,
    pub neighbours: Vec<Neighbour>,
    /// A follower's leader, when a usable beacon came from inside the sensing radius.
    pub leader: Option<LeaderState>,
}

impl Perception {
    /// An empty perception with room for `neighbours` without reallocating.
    pub fn with_capacity(neighbours: usize) -> Self {
        Perception {
            tick: 0,
            time_s: 0.0,
            own: OwnState {
                position: Vector3::zeros(),
                velocity: None,
                attitude: UnitQuaternion::identity(),
                angular_velocity: Vector3::zeros(),
                age_s: 0.0,
            },
            neighbours: Vec::with_capacity(neighbours),
            leader: None,
        }
    }
}

/// Why a frame could not be perceived.
#[derive(Debug, Clone, PartialEq)]
pub enum SensingError {
    /// The frame has no entry for this vehicle.
    MissingSelf { id: u32, vehicles: usize },
}

impl std::fmt::Display for SensingError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SensingError::MissingSelf { id, vehicles } => {
                write!(f, "vehicle {id} is not in the frame ({vehicles} vehicles)")
            }
        }
    }
}

impl std::error::Error for SensingError {}

/// Builds one vehicle's perception from a frame of all true states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensing {
    pub id: u32,
    /// Neighbours farther than this are not perceived (α^R of (4.8)), metres.
    pub radius_m: f64,
    /// Whether linear velocities (own and relative) are measured.
    pub velocity: bool,
}

impl Sensing {
    /// This vehicle's entry of `frame` (entry i has id i).
    fn own<'a>(&self, frame: &'a [VehicleState]) -> Result<&'a VehicleState, SensingError> {
        frame
            .get(self.id as usize)
            .filter(|s| s.id == self.id)
            .ok_or(SensingError::MissingSelf {
                id: self.id,
                vehicles: frame.len(),
            })
    }

    /// Fills `out` from `frame` (vehicle order, entry i has id i); reuses `out`'s storage.
    pub fn perceive(
        &self,
        header: &FrameHeader,
        frame: &[VehicleState],
        out: &mut Perception,
    ) -> Result<(), SensingError> {
        let own = self.own(frame)?;
        let others = frame.iter().filter(|s| s.id != self.id).map(|s| (s, 0.0));
        self.fill(header, (own, 0.0), others, out);
        Ok(())
    }

    /// [`perceive`](Self::perceive) looking only at the frame entries `candidates`
    /// (indices, each once, in any order, every vehicle within the sensing radius among
    /// them, as [`Grid::candidates`](swarm_schemas::grid::Grid::candidates) gives for the
    /// own position): the same perception, bit for bit (the neighbours sorted back into id
    /// order), without going through the whole frame.
    pub fn perceive_among(
        &self,
        header: &FrameHeader,
        frame: &[VehicleState],
        candidates: &[u32],
        out: &mut Perception,
    ) -> Result<(), SensingError> {
        let own = self.own(frame)?;
        let others = candidates
            .iter()
            .filter_map(|&j| frame.get(j as usize))
            .filter(|s| s.id != self.id)
            .map(|s| (s, 0.0));
        self.fill(header, (own, 0.0), others, out);
        // Ascending candidates (the cheap case: sort the indices, not the neighbours)
        // give the frame's order already.
        if !candidates.is_sorted() {
            out.neighbours.sort_unstable_by_key(|n| n.id);
        }
        Ok(())
    }

    /// Fills `out` from the states the links delivered; `None` if no own state has come
    /// yet.
    pub fn perceive_heard(
        &self,
        header: &FrameHeader,
        heard: &Heard,
        out: &mut Perception,
    ) -> Option<()> {
        let now = header.sim_time_ns;
        let age = |sent_ns: u64| now.saturating_sub(sent_ns) as f64 * 1e-9;
        let own = heard.own()?;
        let others = heard.neighbours(now).map(|d| (&d.state, age(d.sent_ns)));
        self.fill(header, (&own.state, age(own.sent_ns)), others, out);
        Some(())
    }

    /// Fills `out` from the own state and the others', each with its age (s).
    fn fill<'s>(
        &self,
        header: &FrameHeader,
        (own, own_age_s): (&VehicleState, f64),
        others: impl Iterator<Item = (&'s VehicleState, f64)>,
        out: &mut Perception,
    ) {
        out.tick = header.tick;
        out.time_s = header.sim_time_ns as f64 * 1e-9;
        let velocity = self.velocity.then(|| Vector3::from(own.velocity));
        out.own = OwnState {
            position: Vector3::from(own.position),
            velocity,
            attitude: UnitQuaternion::new_unchecked(Quaternion::new(
                own.attitude[0],
                own.attitude[1],
                own.attitude[2],
                own.attitude[3],
            )),
            angular_velocity: Vector3::from(own.angular_velocity),
            age_s: own_age_s,
        };
        out.neighbours.clear();
        out.leader = None;
        let radius_squared = self.radius_m * self.radius_m;
        for (other, age_s) in others {
            let relative_position = out.own.position - Vector3::from(other.position);
            if relative_position.norm_squared() <= radius_squared {
                out.neighbours.push(Neighbour {
                    id: other.id,
                    relative_position,
                    relative_velocity: velocity.map(|v| v - Vector3::from(other.velocity)),
                    age_s,
                });
            }
        }
    }

    /// Sets `out.leader` from `beacon` if it came from inside the sensing radius of the
    /// own position perceived in `out` and is at most [`Beacon::MAX_AGE_S`] old; call after
    /// [`perceive`](Self::perceive).
    pub fn perceive_leader(&self, beacon: Option<&Beacon>, out: &mut Perception) {
        out.leader = beacon.and_then(|b| {
            let time_s = b.sim_time_ns as f64 * 1e-9;
            let position = Vector3::from(b.position);
            let age = out.time_s - time_s;
            let in_range = (position - out.own.position).norm() <= self.radius_m;
            (in_range && (0.0..=Beacon::MAX_AGE_S).contains(&age)).then(|| LeaderState {
                time_s,
                position,
                velocity: Vector3::from(b.velocity),
                acceleration: Vector3::from(b.acceleration),
                heading: b.heading,
            })
        });
    }
}

#[cfg(test)]
mod tests;
