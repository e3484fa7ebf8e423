//! Thrust and attitude extraction of Lemma 2.2: from the specific force F that the
//! translational loop asks for and the heading ψ_d, the thrust T and desired attitude Q_d,
//! and from Euler-angle rates the desired body rate ω_d.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// T and the ZYX Euler angles of Q_d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extraction {
    pub thrust: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
}

/// Solves F = (T/m) R_Qᵀ(Q_d) e3 for T and the roll and pitch of Q_d, given its yaw.
/// Thesis (2.17).
///
/// The thesis writes α_θ = arctan(·/F3), which needs F3 > 0; atan2 solves the same
/// equations for every F ≠ 0 (the thrust limits keep F3 > 0 in closed loop anyway).
/// For F = 0 any attitude is a solution: T = 0 and level.
pub fn extract(force: &Vector3<f64>, yaw: f64, mass: f64) -> Extraction {
    let norm = force.norm();
    if norm == 0.0 {
        return Extraction {
            thrust: 0.0,
            roll: 0.0,
            pitch: 0.0,
            yaw,
        };
    }
    let (s, c) = yaw.sin_cos();
    let forward = c * force.x + s * force.y;
    let right = s * force.x - c * force.y;
    Extraction {
        thrust: mass * norm,
        roll: (right / norm).clamp(-1.0, 1.0).asin(),
        pitch: forward.atan2(force.z),
        yaw,
    }
}

/// The unit quaternion of ZYX Euler angles. Thesis (2.17), as written there.
pub fn quaternion_from_euler(roll: f64, pitch: f64, yaw: f64) -> UnitQuaternion<f64> {
    let (sr, cr) = (0.5 * roll).sin_cos();
    let (sp, cp) = (0.5 * pitch).sin_cos();
    let (sy, cy) = (0.5 * yaw).sin_cos();
    UnitQuaternion::new_unchecked(Quaternion::new(
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ))
}

/// The matrix W(φ, θ) mapping ZYX Euler-angle rates to body rates, the inverse of K_η of
/// (2.3). Thesis (2.18).
pub fn euler_rate_matrix(roll: f64, pitch: f64) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    Matrix3::new(1.0, 0.0, -sp, 0.0, cr, sr * cp, 0.0, -sr, cr * cp)
}

/// Euler angles (φ, θ, ψ) with their first and second time derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerMotion {
    pub angles: Vector3<f64>,
    pub rates: Vector3<f64>,
    pub accelerations: Vector3<f64>,
}

/// ω_d = W(φ, θ)·[φ̇, θ̇, ψ̇] of (2.18) and its derivative ω̇_d = Ẇ·[φ̇, θ̇, ψ̇] + W·[φ̈, θ̈, ψ̈].
/// Thesis (2.18).
pub fn body_rate(motion: &EulerMotion) -> (Vector3<f64>, Vector3<f64>) {
    let (roll, pitch) = (motion.angles.x, motion.angles.y);
    let w = euler_rate_matrix(roll, pitch);
    let w_dot = euler_rate_matrix_rate(roll, pitch, motion.rates.x, motion.rates.y);
    (
        w * motion.rates,
        w_dot * motion.rates + w * motion.accelerations,
    )
}

/// Ẇ, the time derivative of W(φ, θ) for roll and pitch rates φ̇, θ̇.
pub fn euler_rate_matrix_rate(roll: f64, pitch: f64, dr: f64, dp: f64) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    Matrix3::new(
        0.0,
        0.0,
        -cp * dp,
        0.0,
        -sr * dr,
        cr * cp * dr - sr * sp * dp,
        0.0,
        -cr * dr,
        -sr * cp * dr - cr * sp * dp,
    )
}

#[cfg(test)]
mod tests;
