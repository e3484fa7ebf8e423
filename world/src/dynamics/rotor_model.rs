//! The optional rotor model of thesis (2.11): the mixer that turns (T, τ) into rotor
//! speeds, the speed limits, a first-order motor lag, and the map from the speeds the
//! rotors actually turn at back to (T, τ).
//!
//! Rotors are numbered as in thesis Figure 2.1 (X layout): 2 and 4 on the roll axis, 1
//! and 3 on the pitch axis, 1 and 3 spinning opposite to 2 and 4.

use nalgebra::Vector4;
use swarm_schemas::scenario::{QuadrotorParams, RotorParams};

use super::quadrotor::ThrustTorque;

/// Coefficients and limits of one vehicle's four rotors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorModel {
    /// Kt in f = Kt G² (N s²).
    pub thrust_coefficient: f64,
    /// Kd in the yaw torque of (2.11) (N m s²).
    pub drag_coefficient: f64,
    /// l, centre to rotor axis (m).
    pub arm_length: f64,
    /// Slowest a rotor turns (rad/s), ≥ 0.
    pub min_speed: f64,
    /// Fastest a rotor turns (rad/s).
    pub max_speed: f64,
    /// Time constant of each motor's first-order lag (s); 0 means the speed follows the
    /// command instantly.
    pub time_constant: f64,
}

impl RotorModel {
    /// The model of a scenario's quadrotor with rotor limits.
    pub fn new(quadrotor: &QuadrotorParams, rotor: &RotorParams) -> RotorModel {
        RotorModel {
            thrust_coefficient: quadrotor.thrust_coefficient,
            drag_coefficient: quadrotor.drag_coefficient,
            arm_length: quadrotor.arm_length_m,
            min_speed: rotor.min_speed_rad_s,
            max_speed: rotor.max_speed_rad_s,
            time_constant: rotor.time_constant_s,
        }
    }

    /// Thesis (2.11), inverted: the squared speeds [G1², G2², G3², G4²] that produce
    /// `input` exactly. Entries are negative when no rotor speeds can.
    ///
    /// With a = T/Kt, b = τx/(Kt l), c = τy/(Kt l), d = τz/(Kd l), (2.11) reads
    /// Σ G² = a, G4² − G2² = b, G3² − G1² = c, (G2² + G4²) − (G1² + G3²) = d; so
    /// G2² + G4² = (a + d)/2 and G1² + G3² = (a − d)/2, and each pair splits by b or c.
    pub fn squared_speeds(&self, input: &ThrustTorque) -> Vector4<f64> {
        let lever = self.thrust_coefficient * self.arm_length;
        let a = input.thrust / self.thrust_coefficient;
        let b = input.torque.x / lever;
        let c = input.torque.y / lever;
        let d = input.torque.z / (self.drag_coefficient * self.arm_length);
        let odd = 0.25 * (a - d);
        let even = 0.25 * (a + d);
        Vector4::new(odd - 0.5 * c, even - 0.5 * b, odd + 0.5 * c, even + 0.5 * b)
    }

    /// The speeds the motors are driven towards for `input`: the exact solution of the
    /// mixer where it is feasible, each speed clamped to [min, max] where it is not
    /// (a negative G² asks for a rotor to pull, and gets the minimum speed).
    pub fn commanded_speeds(&self, input: &ThrustTorque) -> Vector4<f64> {
        self.squared_speeds(input)
            .map(|g2| g2.max(0.0).sqrt().clamp(self.min_speed, self.max_speed))
    }

    /// Speeds `elapsed` seconds after `speeds`, driven towards `commanded`: the exact
    /// solution of the lag Ġ = (G_cmd − G)/time_constant for a held command, so the
    /// step is stable and exact for any time constant, 0 included.
    pub fn lagged_speeds(
        &self,
        speeds: &Vector4<f64>,
        commanded: &Vector4<f64>,
        elapsed: f64,
    ) -> Vector4<f64> {
        if self.time_constant <= 0.0 {
            return *commanded;
        }
        let remaining = (-elapsed / self.time_constant).exp();
        commanded + (speeds - commanded) * remaining
    }

    /// Thesis (2.11): the thrust and torque of rotors turning at `speeds`.
    pub fn thrust_torque(&self, speeds: &Vector4<f64>) -> ThrustTorque {
        let g2 = speeds.component_mul(speeds);
        let lever = self.thrust_coefficient * self.arm_length;
        ThrustTorque {
            thrust: self.thrust_coefficient * g2.sum(),
            torque: [
                lever * (g2[3] - g2[1]),
                lever * (g2[2] - g2[0]),
                self.drag_coefficient * self.arm_length * (-g2[0] + g2[1] - g2[2] + g2[3]),
            ]
            .into(),
        }
    }
}

/// The rotors of one vehicle: the model, the speeds they turn at and the speeds the held
/// command drives them towards. The speeds are part of the vehicle's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotors {
    pub model: RotorModel,
    /// Actual speeds [G1..G4] (rad/s).
    pub speeds: Vector4<f64>,
    /// Targets of the held command (rad/s).
    pub commanded: Vector4<f64>,
}

impl Rotors {
    /// Rotors settled on `input`.
    pub fn settled(model: RotorModel, input: &ThrustTorque) -> Rotors {
        let commanded = model.commanded_speeds(input);
        Rotors {
            model,
            speeds: commanded,
            commanded,
        }
    }

    /// Drives the motors towards `input` from now on.
    pub fn command(&mut self, input: &ThrustTorque) {
        self.commanded = self.model.commanded_speeds(input);
    }

    /// Thrust and torque `elapsed` seconds from now.
    pub fn output_after(&self, elapsed: f64) -> ThrustTorque {
        let speeds = self
            .model
            .lagged_speeds(&self.speeds, &self.commanded, elapsed);
        self.model.thrust_torque(&speeds)
    }

    /// Moves the speeds `h` seconds on.
    pub fn advance(&mut self, h: f64) {
        self.speeds = self.model.lagged_speeds(&self.speeds, &self.commanded, h);
    }
}

#[cfg(test)]
mod tests;
