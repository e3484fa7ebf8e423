//! The SDK for C and every language that calls C: [`swarm_fly`] runs the agent loop of
//! [`crate::fly`] with a step function of the caller's. The library is built as
//! `libswarm_agent_sdk.so` (`cargo build --release -p swarm-agent-sdk`); its header
//! `sdk/include/swarm_agent.h` is generated from this file by cbindgen (the suite's
//! `c_abi` test fails when the shipped one drifts) and includes `swarm_wire.h` for the
//! wire types. `sdk/examples/c/hover.c` is a complete agent.
//!
//! Every struct here is plain data the library owns for the duration of one call; the step
//! function must not keep pointers into it. A step function that returns non-zero ends the
//! program: the vehicle's log says which tick and code, and the process exits with 1, which
//! the supervisor reports like any agent that died (its vehicle's motors are cut).

use std::ffi::c_void;
use std::panic::AssertUnwindSafe;
use std::process::ExitCode;

use swarm_agent::role::FormationReference;
use swarm_schemas::scenario::VehicleModel;
use swarm_schemas::wire::{Command, VehicleState};

use crate::{Controller, Perception, Step, Vehicle, telemetry};

/// Which vehicle the program flies, and what it is.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct SwarmVehicle {
    /// The vehicle's id: its index in the fleet.
    pub id: u32,
    /// Vehicles in the fleet.
    pub vehicle_count: u32,
    /// 1 for a quadrotor (thrust-torque and setpoint commands), 2 for a point mass
    /// (force commands).
    pub model: u32,
    pub _reserved: u32,
    /// Nominal mass, kg.
    pub mass_kg: f64,
    /// Nominal principal moments of inertia, kg m² (zero for a point mass).
    pub inertia_kg_m2: [f64; 3],
    /// The control period: how much simulated time passes between two steps, s.
    pub control_period_s: f64,
    /// The sensing radius: only neighbours inside it are perceived, m.
    pub sensing_radius_m: f64,
}

/// A neighbour inside the sensing radius, relative to the vehicle.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct SwarmNeighbour {
    pub id: u32,
    /// 1 when `relative_velocity` is measured, 0 when the scenario's controller does not
    /// measure linear velocity (then it is zero).
    pub has_velocity: u32,
    /// p_i − p_j, earth frame (NED), m.
    pub relative_position: [f64; 3],
    /// v_i − v_j, earth frame, m/s.
    pub relative_velocity: [f64; 3],
    /// How old the neighbour's state is, s (0 unless a state channel delays it).
    pub age_s: f64,
}

/// Where the vehicle's place in the formation is now: the reference its built-in law
/// would track (the formation's path plus its offset; a follower's from its leader's
/// beacons).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct SwarmReference {
    /// Earth frame (NED), m.
    pub position: [f64; 3],
    /// m/s.
    pub velocity: [f64; 3],
    /// m/s².
    pub acceleration: [f64; 3],
    /// Heading ψ_d, rad.
    pub heading: f64,
}

/// What the vehicle perceives at one control period.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct SwarmPerception {
    /// The tick the command must answer.
    pub tick: u64,
    /// Simulated time, s.
    pub time_s: f64,
    /// The vehicle's own measured state (velocity zero when not measured).
    pub own: VehicleState,
    /// How old `own` is, s.
    pub own_age_s: f64,
    pub reference: SwarmReference,
    /// `neighbour_count` neighbours, valid during the call only.
    pub neighbours: *const SwarmNeighbour,
    pub neighbour_count: u32,
    pub _reserved: u32,
}

/// The step function: fills `command` (its `id` and `tick` are set, the kind
/// thrust-torque with zero thrust) from `perception`; returns 0 to fly on, anything else
/// to end the program with exit code 1.
pub type SwarmStep = Option<
    unsafe extern "C" fn(
        user: *mut c_void,
        vehicle: *const SwarmVehicle,
        perception: *const SwarmPerception,
        command: *mut Command,
    ) -> i32,
>;

/// Flies the vehicles `swarm run` started this program for (one, or a group with
/// `--agents-per-process`), calling `step` once per vehicle and control period with `user`
/// passed through, until the run ends. Returns the program's exit code: 0 when the run
/// ended, 1 on an error (printed on stderr, the vehicle's log), 2 when `step` is null. A
/// `step` that returns non-zero does not return here: the process exits with 1 at once
/// (its shared-memory ports are left to the run's cleanup of dead processes).
///
/// # Safety
/// `step` must be a function of the [`SwarmStep`] signature that writes at most the one
/// command it is handed; `user` is passed to it as it is.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn swarm_fly(step: SwarmStep, user: *mut c_void) -> i32 {
    let Some(step) = step else {
        eprintln!("error: swarm_fly was called without a step function");
        return 2;
    };
    let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| {
        crate::fly(|vehicle| ForeignStep::new(vehicle, step, user))
    }));
    match outcome {
        Ok(code) if code == ExitCode::SUCCESS => 0,
        Ok(_) => 1,
        Err(_) => {
            eprintln!("error: the agent loop panicked");
            1
        }
    }
}

/// A controller that is a foreign step function.
struct ForeignStep {
    step: unsafe extern "C" fn(
        *mut c_void,
        *const SwarmVehicle,
        *const SwarmPerception,
        *mut Command,
    ) -> i32,
    user: *mut c_void,
    vehicle: SwarmVehicle,
    reference: FormationReference,
    neighbours: Vec<SwarmNeighbour>,
}

// SAFETY: the agent loop steps its controller from the thread that called `swarm_fly`;
// `user` goes back to the caller's own function, on that thread.
unsafe impl Send for ForeignStep {}

impl ForeignStep {
    fn new(
        vehicle: &Vehicle,
        step: unsafe extern "C" fn(
            *mut c_void,
            *const SwarmVehicle,
            *const SwarmPerception,
            *mut Command,
        ) -> i32,
        user: *mut c_void,
    ) -> ForeignStep {
        let s = &vehicle.scenario;
        let (model, mass_kg, inertia_kg_m2) = match &s.fleet.model {
            VehicleModel::Quadrotor(q) => (1, q.mass_kg, q.inertia_kg_m2),
            VehicleModel::PointMass(p) => (2, p.mass_kg, [0.0; 3]),
        };
        ForeignStep {
            step,
            user,
            vehicle: SwarmVehicle {
                id: vehicle.id,
                vehicle_count: s.fleet.count as u32,
                model,
                _reserved: 0,
                mass_kg,
                inertia_kg_m2,
                control_period_s: s.timing.control_period_s,
                sensing_radius_m: s.sensing.radius_m,
            },
            reference: vehicle.reference(),
            neighbours: Vec::with_capacity(s.fleet.count),
        }
    }
}

impl Controller for ForeignStep {
    fn step(&mut self, p: &Perception) -> Step {
        let id = self.vehicle.id;
        let reference = self.reference.at(p);
        self.neighbours.clear();
        self.neighbours
            .extend(p.neighbours.iter().map(|n| SwarmNeighbour {
                id: n.id,
                has_velocity: u32::from(n.relative_velocity.is_some()),
                relative_position: n.relative_position.into(),
                relative_velocity: n.relative_velocity.unwrap_or_default().into(),
                age_s: n.age_s,
            }));
        let own = &p.own;
        let q = own.attitude.quaternion();
        let perception = SwarmPerception {
            tick: p.tick,
            time_s: p.time_s,
            own: VehicleState {
                position: own.position.into(),
                velocity: own.velocity.unwrap_or_default().into(),
                attitude: [q.w, q.i, q.j, q.k],
                angular_velocity: own.angular_velocity.into(),
                id,
                _reserved: 0,
            },
            own_age_s: own.age_s,
            reference: SwarmReference {
                position: reference.position.into(),
                velocity: reference.velocity.into(),
                acceleration: reference.acceleration.into(),
                heading: reference.heading,
            },
            neighbours: self.neighbours.as_ptr(),
            neighbour_count: self.neighbours.len() as u32,
            _reserved: 0,
        };
        let mut command = Command::thrust_torque(id, p.tick, 0.0, [0.0; 3]);
        // SAFETY: every pointer is to data alive for the call; the function is the
        // caller's, of the documented signature.
        let code = unsafe { (self.step)(self.user, &self.vehicle, &perception, &mut command) };
        if code != 0 {
            eprintln!(
                "error: vehicle {id}: the step function returned {code} at tick {}: the program ends",
                p.tick
            );
            std::process::exit(1);
        }
        // The id and tick are the loop's, whatever the function wrote.
        command.id = id;
        command.tick = p.tick;
        Step {
            command,
            telemetry: telemetry(id, p.tick),
            // A leader's beacon says it accelerates as its reference does.
            beacon: self
                .reference
                .beacon(id, p, &reference, &reference.acceleration),
        }
    }
}
