//! From the specific force F a translational loop settles on to what its attitude loop
//! tracks, shared by every quadrotor controller: thrust and attitude extraction (2.17)
//! with the heading ψ_d, then the command filter on the extracted roll and pitch, whose
//! rates give ω_d of (2.18) and its derivative (DESIGN.md: no raw differencing).

use nalgebra::{UnitQuaternion, Vector3};

use super::attitude_law::AttitudeReference;
pub use super::attitude_law::Shaped;
use super::command_filter::CommandFilter;
use super::extraction::{
    EulerMotion, body_rate, euler_rate_matrix, extract, quaternion_from_euler,
};
use crate::reference::ReferencePoint;

/// Extraction followed by the roll and pitch command filters of one vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeShaper {
    roll: CommandFilter,
    pitch: CommandFilter,
    period: f64,
}

impl AttitudeShaper {
    /// Both angles through `filter`, stepped every `period` seconds.
    pub fn new(filter: CommandFilter, period: f64) -> Self {
        AttitudeShaper {
            roll: filter,
            pitch: filter,
            period,
        }
    }

    /// A controller joining a flight under way (its first step is not frame 0: a restarted
    /// agent): both filters start from the roll and pitch the vehicle holds, `attitude`,
    /// and their rates, from its body rates `body_rate` through the inverse of W(φ, θ) of
    /// (2.18). Started at rest on the first demand instead, the attitude reference would
    /// step to it at once — at the thrust limits a tilt of up to `max_tilt` away from the
    /// vehicle's — and a vehicle low in its climb was flown into the ground. At a pitch of
    /// ±90° (W singular) the rates start at zero.
    pub fn join(&mut self, attitude: &UnitQuaternion<f64>, body_rate: &Vector3<f64>) {
        let (roll, pitch, _) = attitude.euler_angles();
        let rates = euler_rate_matrix(roll, pitch)
            .try_inverse()
            .map_or_else(Vector3::zeros, |w_inverse| w_inverse * body_rate);
        self.roll.start_at(roll, rates.x);
        self.pitch.start_at(pitch, rates.y);
    }

    /// T and the attitude reference for `force` (m/s²) and the heading of `reference`,
    /// for a vehicle of (estimated) `mass`. Thesis (2.17), (2.18).
    pub fn shape(&mut self, force: &Vector3<f64>, reference: &ReferencePoint, mass: f64) -> Shaped {
        let extraction = extract(force, reference.heading, mass);
        let roll = self.roll.update(extraction.roll, self.period);
        let pitch = self.pitch.update(extraction.pitch, self.period);
        let motion = EulerMotion {
            angles: Vector3::new(roll.value, pitch.value, reference.heading),
            rates: Vector3::new(roll.rate, pitch.rate, reference.heading_rate),
            accelerations: Vector3::new(
                roll.acceleration,
                pitch.acceleration,
                reference.heading_acceleration,
            ),
        };
        let (rate, acceleration) = body_rate(&motion);
        Shaped {
            thrust: extraction.thrust,
            motion,
            attitude: AttitudeReference {
                attitude: quaternion_from_euler(roll.value, pitch.value, reference.heading),
                rate,
                acceleration,
            },
        }
    }
}
