//! The quaternion attitude loop of Controller 1, thesis (4.25)–(4.32) (the same loop as
//! (3.42)–(3.44) with known inertia): drives Q to the extracted Q_d with body torque τ.
//!
//! Two departures from the printed equations, both from the thesis's own Lyapunov
//! function V4 = ½‖q_e‖² + ½‖ω_e‖²:
//! - ω_d is the body rate of the *desired* frame, so the error kinematics compare ω with
//!   ω_d expressed in the current body frame, R(Q_e)ᵀω_d (DESIGN.md). With
//!   Q_e = Q_d⁻¹ ⊙ Q and ω̃ = ω − R(Q_e)ᵀω_d:  q̇_e = G ω̃,  η̇_e = −½ q_eᵀ ω̃,
//!   G = ½(η_e I + S(q_e)).
//! - α̇_ω, which (4.32) needs and the thesis never gives, is differentiated exactly:
//!   with Gᵀq_e = ½ η_e q_e and d/dt R(Q_e)ᵀ = −S(ω̃) R(Q_e)ᵀ,
//!   α̇_ω = −½k3 (η̇_e q_e + η_e q̇_e) − ω̃ × R(Q_e)ᵀω_d + R(Q_e)ᵀ ω̇_d.
//!
//! Then V̇3 = q_eᵀG(ω_e + α_ω − R(Q_e)ᵀω_d) = −k3‖Gᵀq_e‖² + ω_eᵀGᵀq_e and the torque
//! τ = J(−k4 ω_e + α̇_ω − Gᵀq_e) + ω × Jω of (4.32) gives V̇4 = −k3‖Gᵀq_e‖² − k4‖ω_e‖².
//! Gᵀq_e = ½η_e q_e is unchanged when Q_e flips sign, so the law needs no hemisphere
//! choice and never unwinds; the error is still reported as the shortest rotation.

use nalgebra::{UnitQuaternion, Vector3};
use swarm_schemas::scenario::AttitudeLoop;

use super::attitude_law::{AttitudeLaw, RotationalStep, Shaped};
pub use super::attitude_law::{AttitudeReference, heading_error, wrap_angle};
use crate::sensing::OwnState;

/// Gains of the attitude loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeGains {
    /// k3 of (4.29).
    pub k3: f64,
    /// k4 of (4.32).
    pub k4: f64,
}

impl AttitudeGains {
    /// The gains of the scenario's `[controller.attitude]`.
    pub fn of(spec: &AttitudeLoop) -> Self {
        AttitudeGains {
            k3: spec.k3,
            k4: spec.k4,
        }
    }
}

/// The torque and the errors it came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeOutput {
    pub torque: Vector3<f64>,
    /// Q_e as the shortest rotation (η_e ≥ 0).
    pub error: UnitQuaternion<f64>,
    /// ω_e = ω − α_ω of (4.25).
    pub rate_error: Vector3<f64>,
}

/// Q_e = Q_d⁻¹ ⊙ Q, taken with η_e ≥ 0 so it is the shortest rotation. Thesis (4.25).
pub fn attitude_error(
    desired: &UnitQuaternion<f64>,
    actual: &UnitQuaternion<f64>,
) -> UnitQuaternion<f64> {
    let error = desired.inverse() * actual;
    if error.w < 0.0 {
        UnitQuaternion::new_unchecked(-error.into_inner())
    } else {
        error
    }
}

/// The part of the attitude loop that does not involve the inertia: the errors and the
/// angular acceleration the loop asks for. Shared by the known-inertia torque below and
/// the adaptive loop of Controller 3 (module `adaptive_attitude`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeTracking {
    /// Q_e as the shortest rotation (η_e ≥ 0).
    pub error: UnitQuaternion<f64>,
    /// Gᵀq_e = ½ η_e q_e.
    pub g_q: Vector3<f64>,
    /// ω_e = ω − α_ω of (4.25).
    pub rate_error: Vector3<f64>,
    /// α̇_ω, exact (module doc).
    pub virtual_rate_dot: Vector3<f64>,
}

impl AttitudeTracking {
    /// The errors for attitude `attitude`, body rate `rate` and virtual-control gain k3 of
    /// (4.29). Thesis (4.25)–(4.29).
    pub fn new(
        k3: f64,
        attitude: &UnitQuaternion<f64>,
        rate: &Vector3<f64>,
        reference: &AttitudeReference,
    ) -> Self {
        let error = attitude_error(&reference.attitude, attitude);
        let (eta, q) = (error.w, error.imag());
        let to_body = error.inverse();
        let desired_rate = to_body * reference.rate;
        let relative = rate - desired_rate;
        let eta_dot = -0.5 * q.dot(&relative);
        let q_dot = 0.5 * (eta * relative + q.cross(&relative));
        let g_q = 0.5 * eta * q;
        let g_q_dot = 0.5 * (eta_dot * q + eta * q_dot);
        let virtual_rate = -k3 * g_q + desired_rate;
        let virtual_rate_dot =
            -k3 * g_q_dot - relative.cross(&desired_rate) + to_body * reference.acceleration;
        AttitudeTracking {
            error,
            g_q,
            rate_error: rate - virtual_rate,
            virtual_rate_dot,
        }
    }

    /// The errors for a gain k3 that varies in time at the known rate `k3_rate` (the
    /// take-off's attitude gains, module `takeoff`): α_ω = −k3(t) Gᵀq_e + R(Q_e)ᵀω_d has
    /// the extra rate −k̇3 Gᵀq_e, added to α̇_ω; ω_e and Gᵀq_e are those of [`Self::new`]
    /// with the current k3. V̇3 = −k3(t)‖Gᵀq_e‖² + ω_eᵀGᵀq_e then holds at every instant,
    /// and with the demand below V̇4 = −k3(t)‖Gᵀq_e‖² − k4(t)‖ω_e‖², whatever the gains'
    /// course as long as they stay positive.
    pub fn scheduled(
        k3: f64,
        k3_rate: f64,
        attitude: &UnitQuaternion<f64>,
        rate: &Vector3<f64>,
        reference: &AttitudeReference,
    ) -> Self {
        let mut tracking = AttitudeTracking::new(k3, attitude, rate, reference);
        tracking.virtual_rate_dot -= k3_rate * tracking.g_q;
        tracking
    }

    /// The angular acceleration ω̇ the loop needs for V̇4 = −k3‖Gᵀq_e‖² − k4‖ω_e‖²:
    /// −k4 ω_e + α̇_ω − Gᵀq_e. Thesis (4.32), its bracket.
    pub fn demand(&self, k4: f64) -> Vector3<f64> {
        -k4 * self.rate_error + self.virtual_rate_dot - self.g_q
    }

    /// V4 = ½‖q_e‖² + ½‖ω_e‖², the loop's Lyapunov function without estimates. Thesis
    /// (4.30).
    pub fn lyapunov(&self) -> f64 {
        0.5 * self.error.imag().norm_squared() + 0.5 * self.rate_error.norm_squared()
    }
}

/// The torque of (4.32) with the virtual control (4.29), for inertia diag(J).
/// Thesis (4.25)–(4.32).
pub fn attitude_torque(
    gains: &AttitudeGains,
    inertia: &Vector3<f64>,
    attitude: &UnitQuaternion<f64>,
    rate: &Vector3<f64>,
    reference: &AttitudeReference,
) -> AttitudeOutput {
    // d̂_ω = 0: subtracting +0 leaves every component as it was, bit for bit.
    let no_disturbance = Vector3::zeros();
    attitude_torque_rejecting(gains, inertia, attitude, rate, reference, &no_disturbance)
}

/// The torque of (4.74): that of (4.32) with an estimated rotational disturbance d̂_ω
/// cancelled. Thesis (4.67)–(4.74).
///
/// d̂_ω is an angular acceleration, as the world applies d_ω (ω̇ = J⁻¹(τ − ω × Jω) + d_ω),
/// so (4.74)'s "− d̂_ω" becomes −J d̂_ω:
///   τ = J(−k4 ω_e + α̇_ω − Gᵀq_e − d̂_ω) + ω × Jω,
/// and then V̇4 = −k3‖Gᵀq_e‖² − k4‖ω_e‖² + ω_eᵀ(d_ω − d̂_ω). (The printed V4 of (4.72)
/// lacks the ½ on Σ ω_eᵀω_e; with it the cross terms ±ω_eᵀGᵀq_e cancel as (4.73) says.)
/// With d̂_ω = 0 this is [`attitude_torque`].
pub fn attitude_torque_rejecting(
    gains: &AttitudeGains,
    inertia: &Vector3<f64>,
    attitude: &UnitQuaternion<f64>,
    rate: &Vector3<f64>,
    reference: &AttitudeReference,
    disturbance: &Vector3<f64>,
) -> AttitudeOutput {
    let tracking = AttitudeTracking::new(gains.k3, attitude, rate, reference);
    let angular_acceleration = tracking.demand(gains.k4) - disturbance;
    let torque =
        inertia.component_mul(&angular_acceleration) + rate.cross(&inertia.component_mul(rate));
    AttitudeOutput {
        torque,
        error: tracking.error,
        rate_error: tracking.rate_error,
    }
}

/// Controller 1's rotational step: the quaternion loop for a known inertia diag(J).
/// Thesis (4.25)–(4.32).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnownInertiaLoop {
    pub gains: AttitudeGains,
    /// Principal moments diag(J), kg m².
    pub inertia: Vector3<f64>,
}

impl KnownInertiaLoop {
    /// This loop cancelling `disturbance`, an estimate of d_ω. Thesis (4.74).
    pub fn rejecting(&self, disturbance: Vector3<f64>) -> RejectingLoop {
        RejectingLoop {
            known: *self,
            disturbance,
        }
    }
}

impl AttitudeLaw for KnownInertiaLoop {
    type Output = ();

    /// Thesis (4.25)–(4.32).
    fn step(&self, own: &OwnState, target: &Shaped) -> RotationalStep<()> {
        let out = attitude_torque(
            &self.gains,
            &self.inertia,
            &own.attitude,
            &own.angular_velocity,
            &target.attitude,
        );
        RotationalStep {
            torque: out.torque,
            error: out.error,
            output: (),
        }
    }
}

/// Controller 2's rotational step: the known-inertia loop with an estimated d̂_ω cancelled.
/// Thesis (4.67)–(4.74).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RejectingLoop {
    known: KnownInertiaLoop,
    /// d̂_ω, rad/s².
    disturbance: Vector3<f64>,
}

impl AttitudeLaw for RejectingLoop {
    type Output = ();

    /// Thesis (4.67)–(4.74).
    fn step(&self, own: &OwnState, target: &Shaped) -> RotationalStep<()> {
        let out = attitude_torque_rejecting(
            &self.known.gains,
            &self.known.inertia,
            &own.attitude,
            &own.angular_velocity,
            &target.attitude,
            &self.disturbance,
        );
        RotationalStep {
            torque: out.torque,
            error: out.error,
            output: (),
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::control::extraction::{EulerMotion, body_rate, quaternion_from_euler};

    #[test]
    fn attitude_error_takes_the_shortest_rotation() {
        let desired = UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3);
        let actual = UnitQuaternion::from_euler_angles(0.4, -0.5, 2.9);
        let flipped = UnitQuaternion::new_unchecked(-actual.into_inner());
        for q in [actual, flipped] {
            let e = attitude_error(&desired, &q);
            assert!(e.w >= 0.0);
            assert!((e.angle() - desired.angle_to(&actual)).abs() < 1e-12);
        }
    }

    /// The reference: a smooth attitude manoeuvre with exact ω_d and ω̇_d.
    pub(crate) fn reference(t: f64) -> AttitudeReference {
        let motion = EulerMotion {
            angles: Vector3::new(0.3 * t.sin(), 0.2 * (0.7 * t).cos(), 0.5 * t),
            rates: Vector3::new(0.3 * t.cos(), -0.14 * (0.7 * t).sin(), 0.5),
            accelerations: Vector3::new(-0.3 * t.sin(), -0.098 * (0.7 * t).cos(), 0.0),
        };
        let (rate, acceleration) = body_rate(&motion);
        AttitudeReference {
            attitude: quaternion_from_euler(motion.angles.x, motion.angles.y, motion.angles.z),
            rate,
            acceleration,
        }
    }

    /// One small explicit step of Q̇ = ½ Q ⊙ ω, ω̇ = `acceleration`: the rigid body the
    /// attitude-loop tests fly.
    pub(crate) fn advance(
        attitude: &mut UnitQuaternion<f64>,
        rate: &mut Vector3<f64>,
        acceleration: &Vector3<f64>,
        dt: f64,
    ) {
        let q = attitude.into_inner();
        *attitude = UnitQuaternion::new_normalize(
            q + q * nalgebra::Quaternion::from_imag(*rate) * (0.5 * dt),
        );
        *rate += acceleration * dt;
    }

    /// Rigid body J ω̇ = τ − ω × Jω, Q̇ = ½ Q ⊙ ω under the loop, by small explicit steps;
    /// V4 = ½‖q_e‖² + ½‖ω_e‖² must not grow and the error must vanish.
    #[test]
    fn attitude_loop_decreases_lyapunov_function_and_converges() {
        let gains = AttitudeGains { k3: 5.0, k4: 2.0 };
        let inertia = Vector3::new(15.67e-3, 15.67e-3, 28.34e-3);
        let mut attitude = UnitQuaternion::from_euler_angles(1.2, -0.8, 2.5);
        let mut rate = Vector3::new(1.0, -2.0, 0.5);
        let dt = 1e-4;
        let mut previous = f64::INFINITY;
        for step in 0..200_000 {
            let t = step as f64 * dt;
            let out = attitude_torque(&gains, &inertia, &attitude, &rate, &reference(t));
            let v4 = 0.5 * out.error.imag().norm_squared() + 0.5 * out.rate_error.norm_squared();
            assert!(
                v4 <= previous + 1e-9,
                "V4 grew at t = {t}: {previous} → {v4}"
            );
            previous = v4;
            let accel =
                (out.torque - rate.cross(&inertia.component_mul(&rate))).component_div(&inertia);
            advance(&mut attitude, &mut rate, &accel, dt);
        }
        let end = reference(20.0);
        assert!(attitude_error(&end.attitude, &attitude).angle() < 1e-3);
    }

    /// The largest one-step increase of V4 under gains that vary in time, k3 = 5 + 4 sin 3t
    /// and k4 = 2 + cos 3t, with α̇_ω from [`AttitudeTracking::scheduled`] fed the exact
    /// k̇3 (`exact`) or left without it; the body gets the angular acceleration the loop
    /// demands (its torque with the inertia known).
    fn largest_v4_increase_with_varying_gains(exact: bool) -> f64 {
        let mut attitude = UnitQuaternion::from_euler_angles(1.2, -0.8, 2.5);
        let mut rate = Vector3::new(1.0, -2.0, 0.5);
        let dt = 1e-4;
        let mut previous = f64::INFINITY;
        let mut worst = f64::NEG_INFINITY;
        for step in 0..100_000 {
            let t = step as f64 * dt;
            let (k3, k3_rate, k4) = (
                5.0 + 4.0 * (3.0 * t).sin(),
                12.0 * (3.0 * t).cos(),
                2.0 + (3.0 * t).cos(),
            );
            let rate_used = if exact { k3_rate } else { 0.0 };
            let tracking =
                AttitudeTracking::scheduled(k3, rate_used, &attitude, &rate, &reference(t));
            let v4 = tracking.lyapunov();
            worst = worst.max(v4 - previous);
            previous = v4;
            let accel = tracking.demand(k4);
            advance(&mut attitude, &mut rate, &accel, dt);
        }
        worst
    }

    /// Time-varying gains (a take-off's schedule, module `takeoff`): with the exact k̇3 in
    /// α̇_ω, V̇4 = −k3(t)‖Gᵀq_e‖² − k4(t)‖ω_e‖² and V4 never grows; without that term it
    /// does.
    #[test]
    fn varying_gains_keep_lyapunov_function_decreasing_with_their_rate() {
        let exact = largest_v4_increase_with_varying_gains(true);
        assert!(exact < 1e-9, "V4 grew by {exact} in one step");
        let without = largest_v4_increase_with_varying_gains(false);
        assert!(without > 1e-7, "V4 grew by only {without} without k̇3");
    }

    /// The same body with a constant disturbance ω̇ = … + d_ω that the loop of (4.74)
    /// cancels with d̂_ω = d_ω: V4 must not grow and the error must vanish; with
    /// d̂_ω = 0 the rejecting loop is the plain one, bit for bit.
    #[test]
    fn rejecting_loop_cancels_a_known_disturbance_and_reduces_to_the_plain_one() {
        let gains = AttitudeGains { k3: 5.0, k4: 2.0 };
        let inertia = Vector3::new(15.67e-3, 15.67e-3, 28.34e-3);
        let d = Vector3::new(0.1, 0.3, 1.5);
        let mut attitude = UnitQuaternion::from_euler_angles(0.4, -0.3, 1.0);
        let mut rate = Vector3::new(0.5, -1.0, 0.2);
        let dt = 1e-4;
        let mut previous = f64::INFINITY;
        for step in 0..200_000 {
            let t = step as f64 * dt;
            let r = reference(t);
            let plain = attitude_torque(&gains, &inertia, &attitude, &rate, &r);
            let zero = attitude_torque_rejecting(
                &gains,
                &inertia,
                &attitude,
                &rate,
                &r,
                &Vector3::zeros(),
            );
            assert_eq!(plain, zero);
            let out = attitude_torque_rejecting(&gains, &inertia, &attitude, &rate, &r, &d);
            let v4 = 0.5 * out.error.imag().norm_squared() + 0.5 * out.rate_error.norm_squared();
            assert!(
                v4 <= previous + 1e-9,
                "V4 grew at t = {t}: {previous} → {v4}"
            );
            previous = v4;
            let accel = (out.torque - rate.cross(&inertia.component_mul(&rate)))
                .component_div(&inertia)
                + d;
            advance(&mut attitude, &mut rate, &accel, dt);
        }
        let end = reference(20.0);
        assert!(attitude_error(&end.attitude, &attitude).angle() < 1e-3);
    }
}
