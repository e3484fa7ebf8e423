//! Tests of module `safety_filter`.

use super::*;
use proptest::prelude::*;

const BARRIER: Barrier = Barrier {
    braking: 4.0,
    rate: 5.0,
    distance: 0.5,
};

const LIMITS: ThrustLimits = ThrustLimits {
    min_vertical_m_s2: 2.943,
    max_tilt_rad: 0.698,
    max_m_s2: 19.62,
};

fn gravity() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, 9.81)
}

fn half_space(normal: Vector3<f64>, offset: f64) -> Set {
    Set::HalfSpace(HalfSpace {
        normal: normal.normalize(),
        offset,
    })
}

pub(super) fn projection(sets: &[Set]) -> Dykstra {
    let mut d = Dykstra::with_capacity(sets.len());
    d.sets.extend_from_slice(sets);
    d
}

/// An own state at rest at the origin, measured now.
pub(super) fn own() -> OwnState {
    OwnState {
        position: Vector3::zeros(),
        velocity: Some(Vector3::zeros()),
        attitude: nalgebra::UnitQuaternion::identity(),
        angular_velocity: Vector3::zeros(),
        age_s: 0.0,
    }
}

pub(super) fn neighbour(p: Vector3<f64>, v: Vector3<f64>) -> Neighbour {
    Neighbour {
        id: 1,
        relative_position: p,
        relative_velocity: Some(v),
        age_s: 0.0,
    }
}

/// Whether no sampled point of the intersection near `x` is nearer to `x0` than `x`
/// (a convex problem's local optimum is global, so sampling near `x` is a brute
/// force check), and `x` itself is in every set.
pub(super) fn brute_force_agrees(
    sets: &[Set],
    x0: &Vector3<f64>,
    x: &Vector3<f64>,
    seed: u64,
) -> bool {
    let tolerance = 1e-7 * (1.0 + x.norm());
    if sets.iter().any(|s| s.violation(x) > tolerance) {
        return false;
    }
    let best = (x - x0).norm();
    let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
    let mut uniform = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..20_000).all(|k| {
        let radius = if k % 2 == 0 { 0.05 } else { 1.0 };
        let y = x + Vector3::new(uniform(), uniform(), uniform()) * radius;
        sets.iter().any(|s| s.violation(&y) > 0.0) || (y - x0).norm() >= best - 1e-9
    })
}

#[test]
fn a_demand_that_meets_every_constraint_is_returned_unchanged() {
    let mut filter = SafetyFilter::new(BARRIER, 4);
    // Two vehicles 3 m apart at rest: h = √(2·4·2.5) > 0 and b < 0.
    let n = [neighbour(Vector3::new(3.0, 0.0, 0.0), Vector3::zeros())];
    let demanded = Vector3::new(-1.0, 0.5, 0.0);
    assert_eq!(
        filter.filter(&demanded, &Bound::Ball(5.0), &own(), &n),
        None
    );
    let bound = Bound::Thrust {
        limits: LIMITS,
        unforced: gravity(),
    };
    assert_eq!(filter.filter(&demanded, &bound, &own(), &n), None);
}

#[test]
fn one_violated_half_space_is_solved_in_closed_form() {
    // Closing at 4 m/s from 1.5 m: the vehicle must accelerate away along +x.
    let p = Vector3::new(1.5, 0.0, 0.0);
    let v = Vector3::new(-4.0, 0.0, 0.0);
    let b = BARRIER.pair_bound(&p, &v).unwrap();
    let mut filter = SafetyFilter::new(BARRIER, 1);
    let demanded = Vector3::new(-3.0, 1.0, 0.5);
    let a = filter
        .filter(&demanded, &Bound::Ball(10.0), &own(), &[neighbour(p, v)])
        .unwrap();
    assert!((a.x - 0.5 * b).abs() < 1e-12, "{a} vs b/2 = {}", 0.5 * b);
    assert_eq!((a.y, a.z), (1.0, 0.5));
}

#[test]
fn the_projection_onto_the_thrust_bound_is_the_nearest_admissible_force() {
    let bound = Bound::Thrust {
        limits: LIMITS,
        unforced: gravity(),
    };
    let sets: Vec<Set> = bound.pieces().collect();
    // Far outside the cone, below the floor, beyond the ball, and both sides.
    for (k, a0) in [
        Vector3::new(15.0, 0.0, 9.0),
        Vector3::new(0.0, -3.0, 9.5),
        Vector3::new(0.0, 0.0, -20.0),
        Vector3::new(-12.0, 12.0, -12.0),
    ]
    .iter()
    .enumerate()
    {
        let (a, converged) = projection(&sets).project(a0, MAX_CYCLES).unwrap();
        assert!(converged);
        assert!(brute_force_agrees(&sets, a0, &a, k as u64), "{a0} → {a}");
    }
}

#[test]
fn the_projection_of_an_infeasible_family_stays_admissible() {
    // Pushed both ways along x by more than the bound allows.
    let sets = [
        half_space(Vector3::x(), -3.0),
        half_space(-Vector3::x(), -3.0),
        Set::Ball {
            centre: Vector3::zeros(),
            radius: 2.0,
        },
    ];
    let (a, converged) = projection(&sets)
        .project(&Vector3::new(0.5, 0.0, 0.0), MAX_CYCLES)
        .unwrap();
    assert!(!converged);
    assert!(
        a.norm() <= 2.0 + 1e-12 && a.iter().all(|x| x.is_finite()),
        "{a}"
    );
}

fn unit() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("a direction", |(x, y, z)| x * x + y * y + z * z > 1e-2)
        .prop_map(|(x, y, z)| Vector3::new(x, y, z).normalize())
}

fn vector(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-scale..scale, -scale..scale, -scale..scale).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

proptest! {
    /// Up to four half-spaces through the neighbourhood of a known feasible point,
    /// with a ball or the thrust bound: the projection is feasible and no sampled
    /// feasible point is nearer.
    #[test]
    fn projection_is_feasible_and_nearest(
        normals in prop::collection::vec(unit(), 1..5),
        slack in prop::collection::vec(0.0..2.0f64, 4),
        inside in vector(1.0),
        x0 in vector(12.0),
        thrust in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let bound = if thrust {
            Bound::Thrust { limits: LIMITS, unforced: gravity() }
        } else {
            Bound::Ball(4.0)
        };
        // `inside` (within 1 m/s² of hover) is admissible for both bounds and meets
        // every half-space.
        let mut sets: Vec<Set> = normals
            .iter()
            .zip(&slack)
            .map(|(n, s)| half_space(*n, n.dot(&inside) + s))
            .collect();
        sets.extend(bound.pieces());
        match projection(&sets).project(&x0, MAX_CYCLES) {
            None => prop_assert!(sets.iter().all(|s| s.violation(&x0) <= 0.0)),
            Some((x, _)) => prop_assert!(brute_force_agrees(&sets, &x0, &x, seed), "{x0} → {x}"),
        }
    }

    /// Two double integrators, each filtered with its half of the pair constraint
    /// and its own acceleration bound, each pushed straight at the other (or along
    /// a random direction) as hard as it can: started with h ≥ 0, they never come
    /// inside D (to the discretisation's error, 1 mm at a 0.5 ms step).
    #[test]
    fn filtered_pair_never_comes_inside_the_barrier_distance(
        separation in 0.05..8.0f64,
        direction in unit(),
        v_i in vector(6.0),
        v_j in vector(6.0),
        a_max in 1.0..20.0f64,
        braking_share in 0.2..1.0f64,
        rate in 0.5..20.0f64,
        push in 0.0..1.0f64,
        wander in unit(),
    ) {
        let barrier = Barrier { braking: 2.0 * a_max * braking_share, rate, distance: 0.3 };
        let mut p_i = direction * (barrier.distance + separation);
        let mut p_j = Vector3::zeros();
        let (mut v_i, mut v_j) = (v_i, v_j);
        prop_assume!(barrier.value(&(p_i - p_j), &(v_i - v_j)) >= 0.0);
        let bound = Bound::Ball(a_max);
        let (mut filter_i, mut filter_j) =
            (SafetyFilter::new(barrier, 1), SafetyFilter::new(barrier, 1));
        let dt = 5e-4;
        let mut closest = f64::INFINITY;
        for _ in 0..8000 {
            let p = p_i - p_j;
            let v = v_i - v_j;
            closest = closest.min(p.norm());
            let toward = -p.normalize();
            let desired = (toward * push + wander * (1.0 - push)).normalize() * a_max;
            let a_i = filter_i
                .filter(&desired, &bound, &own(), &[neighbour(p, v)])
                .unwrap_or(desired);
            let desired_j = (-toward * push + wander * (1.0 - push)).normalize() * a_max;
            let a_j = filter_j
                .filter(&desired_j, &bound, &own(), &[neighbour(-p, -v)])
                .unwrap_or(desired_j);
            prop_assert!(a_i.norm() <= a_max + 1e-9 && a_j.norm() <= a_max + 1e-9);
            p_i += v_i * dt + a_i * (0.5 * dt * dt);
            p_j += v_j * dt + a_j * (0.5 * dt * dt);
            v_i += a_i * dt;
            v_j += a_j * dt;
        }
        prop_assert!(closest >= barrier.distance - 1e-3, "closest {closest}");
    }
}

/// Three half-spaces whose vertex lies 0.14 mm/s² inside the ball, the nearest point to a
/// demand far outside both: Dykstra, with the ball nearly active, was still 7e-5 m/s²
/// outside the half-spaces after 20 000 cycles (found by the property above); the
/// active-set step returns the vertex.
#[test]
fn a_vertex_just_inside_the_ball_is_found_exactly() {
    let normals = [
        Vector3::new(0.7670855349429306, 0.5133818681563926, -0.38473216596688453),
        Vector3::new(
            -0.3737472871139313,
            -0.24052250675855272,
            -0.8958023716856072,
        ),
        Vector3::new(-0.6681850753128876, 0.40505356062926556, 0.6240675589635023),
    ];
    let inside = Vector3::new(
        0.4440022007012238,
        -0.5620012954089284,
        -0.07744492369290859,
    );
    let slack = [1.6651812796165801, 0.7875719494408745, 1.674869399129233];
    let offsets = [0, 1, 2].map(|k| normals[k].dot(&inside) + slack[k]);
    let x0 = Vector3::new(0.0, 7.767312819331479, -4.424523224178064);
    let mut sets: Vec<Set> = normals
        .iter()
        .zip(offsets)
        .map(|(n, b)| half_space(*n, b))
        .collect();
    sets.extend(Bound::Ball(4.0).pieces());
    // The negative control: plain Dykstra for the whole cycle cap.
    let mut increments = vec![Vector3::zeros(); sets.len()];
    let mut plain = x0;
    for _ in 0..MAX_CYCLES {
        for (set, increment) in sets.iter().zip(&mut increments) {
            let y = plain + *increment;
            plain = set.project(&y);
            *increment = y - plain;
        }
    }
    assert!(!brute_force_agrees(&sets, &x0, &plain, 7), "{plain}");
    let (x, converged) = projection(&sets).project(&x0, MAX_CYCLES).unwrap();
    assert!(converged);
    let vertex = nalgebra::Matrix3::from_rows(&normals.map(|n| n.transpose()))
        .try_inverse()
        .unwrap()
        * Vector3::from(offsets);
    assert!((x - vertex).norm() < 1e-12, "{x} vs the vertex {vertex}");
    assert!(
        vertex.norm() < 4.0 && vertex.norm() > 3.9998,
        "{}",
        vertex.norm()
    );
    assert!(brute_force_agrees(&sets, &x0, &x, 7), "{x0} → {x}");
}
