use super::*;

const POST: Cylinder = Cylinder {
    centre_m: [1.0, -2.0],
    radius_m: 0.8,
    height_m: 3.0,
};

#[test]
fn obstacle_offset_is_the_distance_vector_with_its_jacobian() {
    let h = 1e-6;
    // Beside the side wall, above the top, and beyond the rim.
    for p in [
        Vector3::new(3.0, -1.0, -1.5),
        Vector3::new(1.2, -2.1, -4.0),
        Vector3::new(3.0, 0.5, -5.0),
    ] {
        let (offset, jacobian) = obstacle_offset(&POST, &p).unwrap();
        let d = POST.surface_distance(p.into());
        assert!(
            (offset.norm() - d).abs() < 1e-12,
            "‖p_io‖ is the surface distance"
        );
        for k in 0..3 {
            let e = Vector3::ith(k, h);
            let (plus, _) = obstacle_offset(&POST, &(p + e)).unwrap();
            let (minus, _) = obstacle_offset(&POST, &(p - e)).unwrap();
            let column = (plus - minus) / (2.0 * h);
            assert!(
                (column - jacobian.column(k)).norm() < 1e-6,
                "∂p_io/∂p_{k} at {p}"
            );
        }
    }
    assert!(obstacle_offset(&POST, &Vector3::new(1.0, -2.0, -1.0)).is_none());
}

fn leader_follower(pull: bool) -> Avoidance {
    Avoidance::LeaderFollower(LeaderFollowerAvoidance {
        pairs: TwoSidedAvoidance::new(0.3, 10.0, 0.5, 1.0),
        pull,
        pull_partners: vec![1],
        obstacles: vec![POST],
        circulation: 0.0,
        obstacle_yield: None,
    })
}

/// A reference at rest at the origin.
fn still() -> ReferencePoint {
    ReferencePoint {
        position: Vector3::zeros(),
        velocity: Vector3::zeros(),
        acceleration: Vector3::zeros(),
        heading: 0.0,
        heading_rate: 0.0,
        heading_acceleration: 0.0,
    }
}

fn neighbour(id: u32, x: f64) -> Neighbour {
    Neighbour {
        id,
        relative_position: Vector3::new(x, 0.0, 0.0),
        relative_velocity: Some(Vector3::new(0.1, 0.0, 0.0)),
        age_s: 0.0,
    }
}

#[test]
fn only_the_leader_follower_link_pulls_at_the_sensing_edge() {
    let far = Vector3::new(50.0, 50.0, -1.0); // no obstacle in range
    let v = Vector3::zeros();
    let edge = [neighbour(1, 9.98)];
    let pulled = leader_follower(true).field(&far, &v, &still(), &edge);
    // The vehicle moves along −Ω = −A: a pull towards j (along −p_ij) has β′ > 0.
    assert!(pulled.push.x > 0.0, "pulled: {}", pulled.push);
    let other = [neighbour(2, 9.98)];
    assert_eq!(
        leader_follower(true).field(&far, &v, &still(), &other).push,
        Vector3::zeros()
    );
    assert_eq!(
        leader_follower(false).field(&far, &v, &still(), &edge).push,
        Vector3::zeros()
    );
}

#[test]
fn the_field_rate_is_the_derivative_of_the_field() {
    // Beside the post and 0.7 m from vehicle 2: both pushes act.
    let a = leader_follower(true);
    let v = Vector3::new(0.3, -0.2, 0.1);
    let v_2 = Vector3::new(-0.1, 0.4, 0.0);
    let at = |t: f64| {
        let p = Vector3::new(2.3, -1.5, -1.0) + t * v;
        let n = Neighbour {
            id: 2,
            relative_position: p - (Vector3::new(2.8, -1.0, -1.0) + t * v_2),
            relative_velocity: Some(v - v_2),
            age_s: 0.0,
        };
        a.field(&p, &v, &still(), &[n])
    };
    let now = at(0.0);
    assert!(now.push.norm() > 0.1);
    let h = 1e-6;
    let numeric = (at(h).push - at(-h).push) / (2.0 * h);
    assert!(
        (numeric - now.rate).norm() < 1e-5 * now.rate.norm().max(1.0),
        "Ȧ {} vs {numeric}",
        now.rate
    );
}
