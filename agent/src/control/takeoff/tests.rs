use super::*;

const SPEC: Takeoff = Takeoff {
    climb_s: 2.0,
    horizontal_from_s: 1.0,
    horizontal_s: 3.0,
    attitude: None,
};

/// A reference moving on a parabola, with exact rates.
fn parabola(t: f64) -> ReferencePoint {
    ReferencePoint {
        position: Vector3::new(5.0 + 0.5 * t, 2.0 - 0.1 * t * t, -3.0 + 0.05 * t * t),
        velocity: Vector3::new(0.5, -0.2 * t, 0.1 * t),
        acceleration: Vector3::new(0.0, -0.2, 0.1),
        heading: 0.3 * t,
        heading_rate: 0.3,
        heading_acceleration: 0.0,
    }
}

fn shaped(start: &Vector3<f64>, t0: f64, t: f64) -> ReferencePoint {
    let mut takeoff = TakeoffReference::new(SPEC);
    takeoff.shape(t0, start, true, parabola(t0));
    takeoff.shape(t, start, true, parabola(t))
}

#[test]
fn starts_at_the_vehicle_and_ends_on_the_reference_exactly() {
    let start = Vector3::new(1.0, -1.0, 0.0);
    let first = shaped(&start, 0.5, 0.5);
    assert_eq!(first.position, start);
    assert_eq!(first.velocity, parabola(0.5).velocity, "h′ vanishes at t₀");
    assert_eq!(
        first.heading,
        parabola(0.5).heading,
        "the heading is left alone"
    );
    for t in [4.5, 4.6, 30.0] {
        assert_eq!(shaped(&start, 0.5, t), parabola(t), "over at {t}");
    }
}

#[test]
fn climbs_before_it_moves_over() {
    let start = Vector3::new(1.0, -1.0, 0.0);
    // Before horizontal_from_s the horizontal offset is whole, the vertical fading.
    let r = shaped(&start, 0.0, 0.9);
    let p = parabola(0.9);
    assert!(
        ((r.position - p.position).xy() - (start - parabola(0.0).position).xy()).norm() < 1e-12
    );
    assert!(r.position.z < start.z - 0.5, "{}", r.position.z);
    // After climb_s the height is the reference's.
    assert_eq!(
        shaped(&start, 0.0, 2.5).position.z,
        parabola(2.5).position.z
    );
}

#[test]
fn rates_are_the_derivatives_of_the_shaped_reference() {
    let start = Vector3::new(1.0, -1.0, 0.0);
    let e = 1e-5;
    for i in 1..90 {
        let t = 0.05 * f64::from(i);
        let (before, at, after) = (
            shaped(&start, 0.0, t - e),
            shaped(&start, 0.0, t),
            shaped(&start, 0.0, t + e),
        );
        let velocity = (after.position - before.position) / (2.0 * e);
        let acceleration = (after.velocity - before.velocity) / (2.0 * e);
        assert!(
            (velocity - at.velocity).norm() < 1e-6 * (1.0 + at.velocity.norm()),
            "ṙ at {t}"
        );
        assert!(
            (acceleration - at.acceleration).norm() < 1e-5 * (1.0 + at.acceleration.norm()),
            "r̈ at {t}"
        );
    }
}

#[test]
fn attitude_gains_hold_then_fade_to_the_laws_with_their_exact_rate() {
    use swarm_schemas::scenario::TakeoffAttitude;
    let spec = Takeoff {
        attitude: Some(TakeoffAttitude {
            k3: 30.0,
            k4: 15.0,
            fade_s: 2.0,
        }),
        ..SPEC
    };
    let law = AttitudeGains { k3: 1.0, k4: 2.0 };
    let mut takeoff = TakeoffReference::new(spec);
    let start = Vector3::new(1.0, -1.0, 0.0);
    // Before the take-off has started: its gains.
    let (g, rate) = takeoff.attitude_gains(0.0, law).unwrap();
    assert_eq!((g, rate), (AttitudeGains { k3: 30.0, k4: 15.0 }, 0.0));
    takeoff.shape(0.5, &start, true, parabola(0.5));
    // Until the reference is the law's (end_s = 4 s after t₀ = 0.5 s), the take-off's.
    for t in [0.5, 2.0, 4.5] {
        assert_eq!(
            takeoff.attitude_gains(t, law).unwrap(),
            (AttitudeGains { k3: 30.0, k4: 15.0 }, 0.0),
            "at {t}"
        );
    }
    // From end_s + fade_s on, the law's exactly.
    for t in [6.5, 7.0, 100.0] {
        assert_eq!(
            takeoff.attitude_gains(t, law).unwrap(),
            (law, 0.0),
            "at {t}"
        );
    }
    // In between, monotone and with k̇3 the derivative of k3.
    let e = 1e-6;
    let mut previous = 30.0;
    for i in 1..100 {
        let t = 4.5 + 0.02 * f64::from(i);
        let (g, rate) = takeoff.attitude_gains(t, law).unwrap();
        assert!(
            g.k3 <= previous && g.k3 >= law.k3 && g.k4 >= law.k4,
            "at {t}"
        );
        previous = g.k3;
        let (before, after) = (
            takeoff.attitude_gains(t - e, law).unwrap().0.k3,
            takeoff.attitude_gains(t + e, law).unwrap().0.k3,
        );
        let numeric = (after - before) / (2.0 * e);
        assert!(
            (rate - numeric).abs() < 1e-5 * (1.0 + rate.abs()),
            "k̇3 at {t}"
        );
    }
    // Without the table there is nothing to schedule.
    assert_eq!(TakeoffReference::new(SPEC).attitude_gains(1.0, law), None);
}

#[test]
fn a_follower_waits_for_its_leader() {
    let mut takeoff = TakeoffReference::new(SPEC);
    let start = Vector3::new(1.0, -1.0, 0.0);
    let hold = ReferencePoint {
        position: start,
        ..parabola(0.0)
    };
    assert_eq!(takeoff.shape(0.0, &start, false, hold), hold);
    // Heard at 0.2 s: the offset is taken then, and the clock starts then.
    assert_eq!(
        takeoff.shape(0.2, &start, true, parabola(0.2)).position,
        start
    );
    assert_ne!(
        takeoff.shape(4.1, &start, true, parabola(4.1)),
        parabola(4.1)
    );
    // Over at 0.2 + 4 s; a later loss of the leader does not restart it.
    assert_eq!(
        takeoff.shape(4.2, &start, true, parabola(4.2)),
        parabola(4.2)
    );
    assert_eq!(
        takeoff.shape(4.3, &start, false, parabola(4.3)),
        parabola(4.3)
    );
}
