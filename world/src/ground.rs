//! The ground plane z = 0 (NED: z > 0 is below ground) and how a vehicle rests on it.
//!
//! A deliberately simple contact: after each physics step a vehicle found below the
//! ground is put back on it, and its downward and horizontal velocity are zeroed, so it
//! neither sinks nor slides. There is no bounce, friction model or contact torque; the
//! attitude and angular velocity are left to the rigid-body dynamics. That is enough for
//! the thesis scenarios, which take off from the ground and never land. How fast a body
//! met the ground is what decides a crash (module `crash`).

use nalgebra::Vector3;

/// Puts a body found below the ground back on it at rest, keeping only an upward
/// velocity. Returns the downward speed it had (m/s), 0 if it was not below the ground.
pub fn rest_on_ground(position: &mut Vector3<f64>, velocity: &mut Vector3<f64>) -> f64 {
    if position.z > 0.0 {
        let impact = velocity.z.max(0.0);
        position.z = 0.0;
        *velocity = Vector3::new(0.0, 0.0, velocity.z.min(0.0));
        impact
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests;
