//! When a vehicle counts as crashed, by the scenario's `[crash]` rule: it touched the
//! ground faster than the landing speed, tipped past 90° (its thrust axis points below
//! the horizon), or left the world's bounds. [`judge`] runs after every physics step of
//! every vehicle, so it is a few comparisons. The world records each vehicle's first
//! crash and goes on simulating the vehicle as before: a crash is reported, not modelled.

use nalgebra::{UnitQuaternion, Vector3};
use swarm_schemas::scenario::CrashRule;
use swarm_schemas::wire::CrashCause;

/// Whether a vehicle at the end of a physics step has crashed by `rule`, why, and how
/// fast it went: `impact_m_s` is the downward speed the ground took from it in the step
/// (0 if it did not touch it), `attitude` is `None` for a point mass, which cannot tip.
/// A ground impact is reported with that speed, the other causes with the vehicle's
/// speed.
pub fn judge(
    rule: &CrashRule,
    impact_m_s: f64,
    position: &Vector3<f64>,
    velocity: &Vector3<f64>,
    attitude: Option<&UnitQuaternion<f64>>,
) -> Option<(CrashCause, f64)> {
    if impact_m_s > rule.landing_speed_m_s {
        return Some((CrashCause::GROUND_IMPACT, impact_m_s));
    }
    let b = rule.bounds_m;
    let cause = if attitude.is_some_and(tipped) {
        CrashCause::TIPPED
    } else if position.x.abs() > b || position.y.abs() > b || -position.z > b {
        CrashCause::OUT_OF_BOUNDS
    } else {
        return None;
    };
    Some((cause, velocity.norm()))
}

/// Whether the thrust axis (body −z, FRD) points below the horizon: the body's z axis in
/// the earth frame has the vertical component R₃₃ = 1 − 2(q1² + q2²) for the unit
/// quaternion [η, q1, q2, q3], which is negative exactly past 90° of tilt.
pub fn tipped(attitude: &UnitQuaternion<f64>) -> bool {
    let q = attitude.quaternion();
    q.i * q.i + q.j * q.j > 0.5
}

#[cfg(test)]
mod tests;
