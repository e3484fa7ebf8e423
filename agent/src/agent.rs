//! What a vehicle's software runs: the [`Agent`], its sensing layer and the scenario's
//! control law behind the [`Controller`] interface, and a follower's inbox for its
//! leader's beacons; the one thing every runtime and the in-process runner step.

use swarm_schemas::Scenario;
use swarm_schemas::scenario::{ControllerSpec, Role, VehicleModel};
use swarm_schemas::wire::{Beacon, FrameHeader, StateDelivery, VehicleState};

use crate::beacon::BeaconInbox;
use crate::control::formation_c1::FormationC1;
use crate::control::formation_c2::FormationC2;
use crate::control::formation_c3::FormationC3;
use crate::control::formation_c5::FormationC5;
use crate::control::neighbourhood::Avoidance;
use crate::control::safety_filter::SafetyFilter;
use crate::control::se3::GeometricSe3;
use crate::control::tracker_euler::euler_tracker;
use crate::control::tracker_quaternion::QuaternionTracker;
use crate::controller::{Controller, Step};
use crate::heard::Heard;
use crate::reference::ReferenceTrajectory;
use crate::role::FormationReference;
use crate::sensing::{Perception, Sensing, SensingError};

/// What an agent runs: its sensing layer and its controller, built from the scenario,
/// a follower's inbox for its leader's beacons, and with state channels what it heard.
pub struct Agent {
    pub sensing: Sensing,
    pub controller: Box<dyn Controller + Send>,
    /// A follower's leader and the beacons received from it.
    leader: Option<(u32, BeaconInbox)>,
    /// With state channels: the states the links delivered, perceived instead of the
    /// frame.
    heard: Option<Heard>,
}

impl Agent {
    /// The agent of vehicle `id` in a validated `scenario`, flying the scenario's law.
    pub fn new(scenario: &Scenario, id: u32) -> Agent {
        Agent::with_controller(scenario, id, built_in(scenario, id))
    }

    /// The agent of vehicle `id` in a validated `scenario`, flying `controller` (an
    /// external vehicle's own law, `swarm-agent-sdk`) under the scenario's sensing: the same
    /// sensing radius, beacons from a follower's leader and, with state channels, the
    /// states its links deliver.
    pub fn with_controller(
        scenario: &Scenario,
        id: u32,
        controller: Box<dyn Controller + Send>,
    ) -> Agent {
        let index = id as usize;
        let leader = match scenario.role(index) {
            Some((g, Role::Follower(_))) => Some((
                scenario.fleet.groups[g].leader as u32,
                BeaconInbox::default(),
            )),
            _ => None,
        };
        let heard = scenario
            .comm
            .as_ref()
            .filter(|c| c.models_states())
            .map(|c| Heard::new(id, scenario.fleet.count, c.neighbour_timeout_s()));
        Agent {
            sensing: Sensing {
                id,
                radius_m: scenario.sensing.radius_m,
                velocity: scenario.controller.measures_linear_velocity(),
            },
            controller,
            leader,
            heard,
        }
    }

    /// Whether the agent perceives the states its links deliver rather than the frame.
    pub fn hears_states(&self) -> bool {
        self.heard.is_some()
    }

    /// Takes in a state the links delivered to this agent.
    pub fn receive_state(&mut self, delivery: StateDelivery) {
        if let Some(heard) = &mut self.heard {
            heard.offer(delivery);
        }
    }

    /// Takes in a beacon of this follower's leader addressed to it (others are ignored).
    pub fn receive_beacon(&mut self, beacon: Beacon) {
        let for_me = beacon.recipient == self.sensing.id || beacon.recipient == Beacon::EVERY;
        if let Some((leader, inbox)) = &mut self.leader
            && beacon.leader == *leader
            && for_me
        {
            inbox.offer(beacon);
        }
    }

    /// One control step on `frame`: perceive it, or with state channels what the links
    /// delivered (and the leader's beacon), step the controller; `perception` is reused
    /// storage.
    pub fn step(
        &mut self,
        header: &FrameHeader,
        frame: &[VehicleState],
        perception: &mut Perception,
    ) -> Result<Step, SensingError> {
        self.step_among(header, frame, None, perception)
    }

    /// [`step`](Self::step), perceiving only the frame entries `candidates` when given
    /// (indices, each once, every vehicle within the sensing radius among them: a
    /// [`Grid`](swarm_schemas::grid::Grid)'s candidates for the own position), which gives
    /// the same step bit for bit. With state channels the candidates are not used.
    pub fn step_among(
        &mut self,
        header: &FrameHeader,
        frame: &[VehicleState],
        candidates: Option<&[u32]>,
        perception: &mut Perception,
    ) -> Result<Step, SensingError> {
        match &mut self.heard {
            None => match candidates {
                None => self.sensing.perceive(header, frame, perception)?,
                Some(c) => self.sensing.perceive_among(header, frame, c, perception)?,
            },
            Some(heard) => {
                if let Some(own) = frame.get(self.sensing.id as usize) {
                    heard.know_start(own, header.sim_time_ns);
                }
                self.sensing
                    .perceive_heard(header, heard, perception)
                    .ok_or(SensingError::MissingSelf {
                        id: self.sensing.id,
                        vehicles: frame.len(),
                    })?;
            }
        }
        if let Some((_, inbox)) = &self.leader {
            self.sensing
                .perceive_leader(inbox.before(header.tick), perception);
        }
        Ok(self.controller.step(perception))
    }
}

/// The scenario's own law for vehicle `id`.
fn built_in(scenario: &Scenario, id: u32) -> Box<dyn Controller + Send> {
    let index = id as usize;
    let reference = || FormationReference::for_vehicle(scenario, id);
    // A single vehicle's trajectory (chapter 3).
    let trajectory = || {
        ReferenceTrajectory::for_vehicle(
            &scenario.reference,
            index,
            scenario.fleet.count,
            scenario.seed,
        )
    };
    let avoidance = || Avoidance::for_vehicle(scenario, id);
    let safety = || SafetyFilter::for_scenario(scenario);
    let period = scenario.timing.control_period_s;
    match (&scenario.controller, &scenario.fleet.model) {
        (ControllerSpec::C1(g), VehicleModel::Quadrotor(params)) => Box::new(FormationC1::new(
            scenario,
            id,
            g.k1,
            g.k2,
            &g.attitude,
            params,
        )),
        (ControllerSpec::C2(gains), VehicleModel::Quadrotor(params)) => Box::new(
            FormationC2::new(
                id,
                scenario.fleet.count,
                *gains,
                params,
                trajectory(),
                avoidance(),
                period,
            )
            .with_safety_filter(safety()),
        ),
        (
            ControllerSpec::C3(gains) | ControllerSpec::C4(gains),
            VehicleModel::Quadrotor(params),
        ) => Box::new(
            FormationC3::new(id, gains, params, reference(), avoidance(), period)
                .with_safety_filter(safety()),
        ),
        (ControllerSpec::C5(gains), VehicleModel::PointMass(params)) => {
            Box::new(FormationC5::new(scenario, id, *gains, params.mass_kg))
        }
        (ControllerSpec::C5(g), VehicleModel::Quadrotor(params)) => {
            let attitude = g
                .attitude
                .as_ref()
                .expect("validation: c5 on quadrotors has an attitude loop");
            Box::new(FormationC1::new(scenario, id, g.k1, g.k2, attitude, params))
        }
        (ControllerSpec::Ch3Euler(gains), VehicleModel::Quadrotor(params)) => {
            Box::new(euler_tracker(scenario, id, gains, params))
        }
        (ControllerSpec::Ch3Quaternion(gains), VehicleModel::Quadrotor(params)) => Box::new(
            QuaternionTracker::new(id, gains, params, trajectory(), period),
        ),
        (ControllerSpec::Se3(gains), VehicleModel::Quadrotor(params)) => {
            Box::new(GeometricSe3::new(scenario, id, gains, params))
        }
        (_, VehicleModel::PointMass(_)) => {
            unreachable!("validation rejects quadrotor laws on point-mass vehicles")
        }
    }
}
