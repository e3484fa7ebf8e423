//! The one interface between the runtime and the control laws: a perception in, a
//! command out.

use swarm_schemas::Scenario;
use swarm_schemas::scenario::{ControllerSpec, VehicleModel};
use swarm_schemas::wire::{Command, Telemetry};

use crate::control::avoidance::PairwiseAvoidance;
use crate::control::formation_c1::FormationC1;
use crate::control::formation_c2::FormationC2;
use crate::control::formation_c3::FormationC3;
use crate::control::formation_c5::FormationC5;
use crate::control::tracker_euler::EulerTracker;
use crate::control::tracker_quaternion::QuaternionTracker;
use crate::reference::ReferenceTrajectory;
use crate::sensing::{Perception, Sensing};

/// A vehicle's control law, stepped once per control period.
pub trait Controller {
    /// The command for the tick `perception` describes.
    fn step(&mut self, perception: &Perception) -> Command;

    /// What the last step computed.
    fn telemetry(&self) -> Telemetry;
}

/// What an agent runs: its sensing layer and its controller, built from the scenario.
pub struct Agent {
    pub sensing: Sensing,
    pub controller: Box<dyn Controller + Send>,
}

impl Agent {
    /// The agent of vehicle `id` in a validated `scenario`.
    pub fn new(scenario: &Scenario, id: u32) -> Agent {
        let index = id as usize;
        // The virtual-structure reference; c5 builds its leader or follower reference itself.
        let reference =
            || ReferenceTrajectory::for_vehicle(&scenario.reference, index, scenario.fleet.count);
        let avoidance = PairwiseAvoidance::from_radii(
            scenario.avoidance.inner_radius_m,
            scenario.avoidance.outer_radius_m,
        );
        let period = scenario.timing.control_period_s;
        let controller: Box<dyn Controller + Send> =
            match (&scenario.controller, &scenario.fleet.model) {
                (ControllerSpec::C1(gains), VehicleModel::Quadrotor(params)) => Box::new(
                    FormationC1::new(id, *gains, params, reference(), avoidance, period),
                ),
                (ControllerSpec::C1(_), VehicleModel::PointMass(_)) => {
                    unreachable!("validation rejects c1 on point-mass vehicles")
                }
                (ControllerSpec::C2(gains), VehicleModel::Quadrotor(params)) => {
                    Box::new(FormationC2::new(
                        id,
                        scenario.fleet.count,
                        *gains,
                        params,
                        reference(),
                        avoidance,
                        period,
                    ))
                }
                (ControllerSpec::C2(_), VehicleModel::PointMass(_)) => {
                    unreachable!("validation rejects c2 on point-mass vehicles")
                }
                (ControllerSpec::C3(gains), VehicleModel::Quadrotor(params)) => Box::new(
                    FormationC3::new(id, gains, params, reference(), avoidance, period),
                ),
                (ControllerSpec::C5(gains), VehicleModel::PointMass(params)) => {
                    Box::new(FormationC5::new(scenario, id, *gains, params.mass_kg))
                }
                (ControllerSpec::C5(_), VehicleModel::Quadrotor(_)) => {
                    unreachable!("validation rejects c5 on quadrotors")
                }
                (ControllerSpec::Ch3Euler(gains), VehicleModel::Quadrotor(params)) => {
                    Box::new(EulerTracker::new(id, *gains, params, reference(), period))
                }
                (ControllerSpec::Ch3Quaternion(gains), VehicleModel::Quadrotor(params)) => {
                    Box::new(QuaternionTracker::new(
                        id,
                        gains,
                        params,
                        reference(),
                        period,
                    ))
                }
                (
                    ControllerSpec::C3(_)
                    | ControllerSpec::Ch3Euler(_)
                    | ControllerSpec::Ch3Quaternion(_),
                    VehicleModel::PointMass(_),
                ) => unreachable!("validation rejects quadrotor laws on point-mass vehicles"),
            };
        Agent {
            sensing: Sensing {
                id,
                radius_m: scenario.sensing.radius_m,
                velocity: scenario.controller.measures_linear_velocity(),
            },
            controller,
        }
    }
}
