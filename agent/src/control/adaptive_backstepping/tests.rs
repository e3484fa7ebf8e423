use super::*;
use nalgebra::{Matrix1, Vector1};

/// The scalar plant ẋ1 = x2, ẋ2 = θ1 u + θ2 φ(x) with φ = sin x1 + 1 and Lemma 2.3's
/// control, tracking x_d = sin t; returns the final errors, the smallest gain estimate
/// and the largest one-step increase of V.
fn run(
    parametrization: Parametrization,
    gain0: f64,
    bound: f64,
    theta1: f64,
    theta2: f64,
) -> (f64, f64, f64, f64) {
    let (k1, k2) = (2.0, 3.0);
    let rates = AdaptationRates {
        gain: 2.0,
        weights: Vector1::new(4.0),
    };
    let mut law =
        AdaptiveBackstepping::<1, 1>::new(parametrization, gain0, bound, Matrix1::zeros(), rates);
    let (mut x1, mut x2) = (1.0, 0.0);
    let dt = 1e-4;
    let mut lowest = f64::INFINITY;
    let mut worst_increase = f64::NEG_INFINITY;
    let mut previous: Option<f64> = None;
    let (mut e1, mut e2) = (0.0, 0.0);
    for step in 0..400_000 {
        let t = step as f64 * dt;
        let (xd, xd1, xd2) = (t.sin(), t.cos(), -t.sin());
        let x1e = x1 - xd;
        let alpha = -k1 * x1e + xd1;
        let alpha_dot = -k1 * (x2 - xd1) + xd2;
        let x2e = x2 - alpha;
        let phi = Matrix1::new(x1.sin() + 1.0);
        let w = -k2 * x2e - x1e + alpha_dot - law.compensation(&phi)[0];
        let u = law.input_scale() * w;
        let v =
            0.5 * x1e * x1e + 0.5 * x2e * x2e + law.parameter_energy(theta1, &Matrix1::new(theta2));
        if let Some(p) = previous {
            worst_increase = worst_increase.max(v - p);
        }
        previous = Some(v);
        law.adapt(&Vector1::new(x2e), &Vector1::new(u), &phi, dt);
        lowest = lowest.min(law.projected().value);
        // Semi-implicit Euler of the plant with the input held over the step.
        x2 += dt * (theta1 * u + theta2 * phi[0]);
        x1 += dt * x2;
        (e1, e2) = (x1e, x2e);
    }
    (e1.abs(), e2.abs(), lowest, worst_increase)
}

#[test]
fn inverse_law_tracks_and_keeps_the_estimate_above_its_bound() {
    // θ1 = 0.5 (an unknown mass of 2) starting from a guess of 1/0.8; bound 0.3.
    let (e1, e2, lowest, increase) = run(Parametrization::Inverse, 1.25, 0.3, 0.5, -1.5);
    assert!(e1 < 2e-3 && e2 < 1e-2, "errors {e1}, {e2} from 1, 2");
    assert!(lowest >= 0.3, "θ̂1 fell to {lowest}");
    // V is non-increasing up to the Euler step's O(dt²) per step.
    assert!(increase < 1e-6, "V grew by {increase} in one step");
}

#[test]
fn direct_law_tracks_and_keeps_the_estimate_above_its_bound() {
    // b = 1/θ1 = 2 starting from 0.8, bound 0.5.
    let (e1, e2, lowest, increase) = run(Parametrization::Direct, 0.8, 0.5, 0.5, -1.5);
    assert!(e1 < 2e-3 && e2 < 1e-2, "errors {e1}, {e2} from 1, 2");
    assert!(lowest >= 0.5, "b̂ fell to {lowest}");
    assert!(increase < 1e-6, "V grew by {increase} in one step");
}

/// An initial guess far above the truth drives the estimate down onto its bound; the
/// projection holds it there and tracking still converges.
#[test]
fn projection_holds_the_bound_when_the_update_pushes_through_it() {
    let (e1, e2, lowest, _) = run(Parametrization::Inverse, 4.0, 0.45, 0.5, 2.0);
    assert!(lowest >= 0.45);
    assert!(e1 < 1e-2 && e2 < 1e-2, "errors {e1}, {e2}");
}

#[test]
fn bounds_hold_the_gain_and_the_weights_inside_their_intervals() {
    let rates = AdaptationRates {
        gain: 1.0,
        weights: Vector1::new(1.0),
    };
    let mut law = AdaptiveBackstepping::<1, 1>::new(
        Parametrization::Inverse,
        2.0,
        1.0,
        Matrix1::new(5.0),
        rates,
    )
    .with_bounds(3.0, Vector1::new(2.0));
    assert_eq!(law.weights()[0], 2.0, "the start is moved inside the box");
    // x2e u > 0 raises θ̂1 and x2e φ > 0 raises θ̂2: both run into their upper faces.
    for _ in 0..100 {
        law.adapt(
            &Vector1::new(1.0),
            &Vector1::new(1.0),
            &Matrix1::new(1.0),
            0.1,
        );
    }
    assert_eq!((law.gain_estimate(), law.weights()[0]), (3.0, 2.0));
    assert!(law.projecting());
    // Away from the faces the updates pass again.
    law.adapt(
        &Vector1::new(-1.0),
        &Vector1::new(1.0),
        &Matrix1::new(1.0),
        0.1,
    );
    assert!(law.gain_estimate() < 3.0 && law.weights()[0] < 2.0);
    assert!(!law.projecting());
}

/// Controller 3's translational loop on one axis, ẋ2 = g − θ1 F + θ2 with the force
/// F = (k2 x2e + x1e − α̇ + g + θ̂2)/θ̂1 of (4.96): the update fed ū = −F (the sign V
/// gives, module doc) keeps V non-increasing; fed +F, as the printed (4.97)
/// θ̂̇1 = proj(+γ v_eᵀF) does, it leaves the cross term 2θ̃1 x2e F in V̇ and V grows.
fn largest_v_increase(printed_sign: bool) -> f64 {
    let (k1, k2, g) = (1.0, 2.0, 9.81);
    let (theta1, theta2) = (1.0 / 0.35, 1.0);
    let rates = AdaptationRates {
        gain: 2.0,
        weights: Vector1::new(2.0),
    };
    let mut law = AdaptiveBackstepping::<1, 1>::new(
        Parametrization::Inverse,
        1.0 / 0.5,
        0.5,
        Matrix1::zeros(),
        rates,
    );
    let (mut x1, mut x2) = (1.0, 0.0);
    let dt = 1e-4;
    let mut previous: Option<f64> = None;
    let mut worst = f64::NEG_INFINITY;
    for _ in 0..100_000 {
        let x1e = x1;
        let x2e = x2 + k1 * x1e;
        let alpha_dot = -k1 * x2;
        let force = (k2 * x2e + x1e - alpha_dot + g + law.weights()[0]) / law.gain_estimate();
        let v =
            0.5 * x1e * x1e + 0.5 * x2e * x2e + law.parameter_energy(theta1, &Matrix1::new(theta2));
        if let Some(p) = previous {
            worst = worst.max(v - p);
        }
        previous = Some(v);
        let fed = if printed_sign { force } else { -force };
        law.adapt(
            &Vector1::new(x2e),
            &Vector1::new(fed),
            &Matrix1::new(1.0),
            dt,
        );
        x2 += dt * (g - theta1 * force + theta2);
        x1 += dt * x2;
    }
    worst
}

#[test]
fn the_printed_sign_of_4_97_makes_v_grow() {
    let derived = largest_v_increase(false);
    let printed = largest_v_increase(true);
    assert!(
        derived < 1e-6,
        "derived law: V grew by {derived} in one step"
    );
    assert!(
        printed > 1e-3,
        "printed law: V grew by at most {printed} in one step"
    );
}
