use super::*;

/// Rotates `p` by the unit quaternion `q` (x, y, z, w): p' = q p q*.
fn rotate(q: Quaternion, p: [f64; 3]) -> [f64; 3] {
    let u = [q.x, q.y, q.z];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let t = cross(u, p).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [0, 1, 2].map(|i| p[i] + q.w * t[i] + ut[i])
}

#[test]
fn ned_in_enu_maps_north_east_down_to_east_north_up() {
    let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    // North is ENU's +y, east its +x, down its −z.
    assert!(close(rotate(NED_IN_ENU, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
    assert!(close(rotate(NED_IN_ENU, [0.0, 1.0, 0.0]), [1.0, 0.0, 0.0]));
    assert!(close(rotate(NED_IN_ENU, [0.0, 0.0, 1.0]), [0.0, 0.0, -1.0]));
    // A vehicle 10 m up (z = −10 in NED) is at +10 m in the z-up view.
    assert!(close(
        rotate(NED_IN_ENU, [5.0, 2.0, -10.0]),
        [2.0, 5.0, 10.0]
    ));
}

#[test]
fn time_splits_nanoseconds() {
    let t = time(12_345_678_901);
    assert_eq!((t.sec(), t.nsec()), (12, 345_678_901));
}
