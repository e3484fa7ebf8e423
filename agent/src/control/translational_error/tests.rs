use super::*;
use crate::control::avoidance::PairwiseAvoidance;
use nalgebra::UnitQuaternion;

fn own(position: Vector3<f64>, velocity: Vector3<f64>) -> OwnState {
    OwnState {
        position,
        velocity: Some(velocity),
        attitude: UnitQuaternion::identity(),
        angular_velocity: Vector3::zeros(),
        age_s: 0.0,
    }
}

/// Ω and α_v along a straight-line approach of two vehicles: α̇_v matches the central
/// difference of α_v.
#[test]
fn virtual_velocity_rate_is_the_derivative_of_alpha_v() {
    let avoidance = Avoidance::Pairwise(PairwiseAvoidance::from_radii(0.6, 2.2));
    let reference = ReferencePoint {
        position: Vector3::new(1.0, 0.0, -2.0),
        velocity: Vector3::new(0.2, 0.0, 0.0),
        acceleration: Vector3::zeros(),
        heading: 0.0,
        heading_rate: 0.0,
        heading_acceleration: 0.0,
    };
    let (v_self, v_other) = (Vector3::new(0.5, 0.1, 0.0), Vector3::new(-0.4, 0.0, 0.1));
    let state = |t: f64| {
        let p_self = Vector3::new(0.0, 0.0, -2.0) + v_self * t;
        let p_other = Vector3::new(1.5, 0.3, -2.0) + v_other * t;
        let reference = ReferencePoint {
            position: reference.position + reference.velocity * t,
            ..reference
        };
        let neighbour = Neighbour {
            id: 1,
            relative_position: p_self - p_other,
            relative_velocity: Some(v_self - v_other),
            age_s: 0.0,
        };
        TranslationalError::new(
            1.5,
            &own(p_self, v_self),
            &reference,
            &[neighbour],
            Some(&avoidance),
        )
    };
    // α_v = v − v_e.
    let alpha_v = |e: &TranslationalError| v_self - e.velocity;
    let h = 1e-6;
    for i in 0..10 {
        let t = 0.1 * i as f64;
        let numeric = (alpha_v(&state(t + h)) - alpha_v(&state(t - h))) / (2.0 * h);
        let e = state(t);
        assert!(
            e.avoidance.norm() > 0.0,
            "inside the avoidance radius at t = {t}"
        );
        assert!((numeric - e.virtual_velocity_rate).norm() < 1e-6, "t = {t}");
    }
}
