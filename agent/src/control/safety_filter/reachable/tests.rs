//! Tests of module `reachable`: the cone's projection, the cone inside the robust set,
//! and a pair of double integrators that perceive each other late and act late, kept
//! outside D by the delay-aware barrier and not by the plain one (the negative control).

use std::collections::VecDeque;

use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;

use super::super::tests::{neighbour, own, projection};
use super::super::{Barrier, Bound, MAX_CYCLES, SafetyFilter, Set};
use super::{Cap, Delay};
use crate::sensing::{Neighbour, OwnState};

fn vector(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_map(move |(x, y, z)| Vector3::new(x, y, z) * scale)
}

fn unit() -> impl Strategy<Value = Vector3<f64>> {
    vector(1.0)
        .prop_filter("not too short", |v| v.norm() > 0.1)
        .prop_map(|v| v.normalize())
}

fn cap(axis: Vector3<f64>, phi: f64, offset: f64) -> Cap {
    let (sin, cos) = phi.sin_cos();
    Cap {
        axis,
        cos,
        sin,
        offset,
    }
}

/// A deterministic stream of uniform numbers in [−1, 1).
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
    move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

proptest! {
    /// The projection lies in the cone and no sampled point of the cone is nearer.
    #[test]
    fn the_cap_projection_is_the_nearest_point(
        axis in unit(),
        phi in 0.01..1.4f64,
        offset in -5.0..5.0f64,
        a in vector(10.0),
        seed in any::<u64>(),
    ) {
        let c = cap(axis, phi, offset);
        let x = c.project(&a);
        prop_assert!(c.violation(&x) <= 1e-9 * (1.0 + x.norm()), "{x} outside: {}", c.violation(&x));
        let best = (x - a).norm();
        let mut u = uniform(seed);
        for k in 0..5_000 {
            let radius = if k % 2 == 0 { 0.05 } else { 2.0 };
            let y = x + Vector3::new(u(), u(), u()) * radius;
            prop_assert!(c.violation(&y) > 0.0 || (y - a).norm() >= best - 1e-9, "{y} nearer than {x}");
        }
    }

    /// Every point of K(max(β, β cos φ)) meets nᵀa ≥ β for every n within φ of the axis.
    #[test]
    fn the_cap_lies_inside_the_robust_set(
        axis in unit(),
        phi in 0.01..1.4f64,
        beta in -5.0..5.0f64,
        a in vector(10.0),
        seed in any::<u64>(),
    ) {
        let c = cap(axis, phi, beta.max(beta * phi.cos()));
        let a = c.project(&a);
        let mut u = uniform(seed);
        for _ in 0..2_000 {
            // A normal within φ of the axis: the axis tilted by up to φ.
            let across = Vector3::new(u(), u(), u()).cross(&axis);
            let Some(across) = across.try_normalize(1e-9) else { continue };
            let (s, co) = (phi * 0.5 * (u() + 1.0)).sin_cos();
            let n = axis * co + across * s;
            prop_assert!(n.dot(&a) >= beta - 1e-9 * (1.0 + a.norm()), "n·a = {} < β = {beta}", n.dot(&a));
        }
    }
}

/// Two double integrators under a full push at each other: each perceives the other's
/// state `age_s` late, and its command reaches it `delay_s` late and is held for one
/// control period. Returns the closest distance over 4 s.
struct Pair {
    barrier: Barrier,
    acceleration: f64,
    age_s: f64,
    delay_s: f64,
    period_s: f64,
}

const STEP_S: f64 = 2.5e-4;

#[derive(Debug, Clone, Copy)]
struct Motion {
    p: Vector3<f64>,
    v: Vector3<f64>,
}

impl Pair {
    fn filter(&self, delay_aware: bool) -> SafetyFilter {
        let delay = delay_aware.then_some(Delay {
            acceleration: self.acceleration,
            command_delay: self.delay_s,
            hold: self.period_s,
        });
        SafetyFilter::new(self.barrier, 1).with_delay(delay)
    }

    fn closest(&self, start: [Motion; 2], wander: Vector3<f64>, delay_aware: bool) -> f64 {
        let steps = |t: f64| (t / STEP_S).round() as usize;
        let (lag, delay, period) = (
            steps(self.age_s),
            steps(self.delay_s),
            steps(self.period_s).max(1),
        );
        let mut filters = [self.filter(delay_aware), self.filter(delay_aware)];
        let mut now = start;
        // Each vehicle's past states, newest last (the start before t = 0).
        let mut history: [VecDeque<Motion>; 2] = [
            VecDeque::from(vec![start[0]; lag + 1]),
            VecDeque::from(vec![start[1]; lag + 1]),
        ];
        // Commands on their way: (due step, acceleration).
        let mut sent: [VecDeque<(usize, Vector3<f64>)>; 2] = [VecDeque::new(), VecDeque::new()];
        let mut applied = [Vector3::zeros(); 2];
        let mut closest = f64::INFINITY;
        let bound = Bound::Ball(self.acceleration);
        for k in 0..steps(4.0) {
            closest = closest.min((now[0].p - now[1].p).norm());
            if k % period == 0 {
                for i in 0..2 {
                    let other = history[1 - i][0];
                    let own = OwnState {
                        position: now[i].p,
                        velocity: Some(now[i].v),
                        attitude: UnitQuaternion::identity(),
                        angular_velocity: Vector3::zeros(),
                        age_s: 0.0,
                    };
                    let neighbour = Neighbour {
                        id: 1 - i as u32,
                        relative_position: now[i].p - other.p,
                        relative_velocity: Some(now[i].v - other.v),
                        age_s: self.age_s,
                    };
                    let toward = (other.p - now[i].p).normalize();
                    let sign = if i == 0 { 1.0 } else { -1.0 };
                    let desired =
                        (toward * 0.8 + wander * sign * 0.2).normalize() * self.acceleration;
                    let a = filters[i]
                        .filter(&desired, &bound, &own, &[neighbour])
                        .unwrap_or(desired);
                    sent[i].push_back((k + delay, a));
                }
            }
            for i in 0..2 {
                while sent[i].front().is_some_and(|(due, _)| *due <= k) {
                    applied[i] = sent[i].pop_front().unwrap().1;
                }
                let m = &mut now[i];
                m.p += m.v * STEP_S + applied[i] * (0.5 * STEP_S * STEP_S);
                m.v += applied[i] * STEP_S;
                history[i].push_back(*m);
                history[i].pop_front();
            }
        }
        closest
    }

    /// h⁻ at the start, as vehicle 0 sees it: at least 0 for the guarantee to apply.
    fn starts_safe(&self, start: [Motion; 2]) -> bool {
        let own = OwnState {
            position: start[0].p,
            velocity: Some(start[0].v),
            attitude: UnitQuaternion::identity(),
            angular_velocity: Vector3::zeros(),
            age_s: 0.0,
        };
        let neighbour = Neighbour {
            id: 1,
            relative_position: start[0].p - start[1].p,
            relative_velocity: Some(start[0].v - start[1].v),
            age_s: self.age_s,
        };
        let delay = Delay {
            acceleration: self.acceleration,
            command_delay: self.delay_s,
            hold: self.period_s,
        };
        let set = delay.reachable(&own, &neighbour).unwrap();
        self.barrier.robust_value(&set).is_some_and(|h| h >= 0.0)
    }
}

fn head_on(separation: f64, speed: f64) -> [Motion; 2] {
    [
        Motion {
            p: Vector3::new(separation, 0.0, 0.0),
            v: Vector3::new(-speed, 0.0, 0.0),
        },
        Motion {
            p: Vector3::zeros(),
            v: Vector3::new(speed, 0.0, 0.0),
        },
    ]
}

/// The negative control: closing at 8 m/s, 90 ms old states and a 10 ms command delay
/// bring the plain barrier's pair to 2 cm (D = 0.5 m); the delay-aware one keeps it out.
#[test]
fn late_states_break_the_plain_barrier_and_not_the_delay_aware_one() {
    let pair = Pair {
        barrier: Barrier {
            braking: 6.0,
            rate: 20.0,
            distance: 0.5,
        },
        acceleration: 6.0,
        age_s: 0.09,
        delay_s: 0.01,
        period_s: 0.002,
    };
    let start = head_on(10.0, 4.0);
    assert!(pair.starts_safe(start));
    let wander = Vector3::y();
    let plain = pair.closest(start, wander, false);
    let aware = pair.closest(start, wander, true);
    assert!(
        plain < pair.barrier.distance - 0.05,
        "plain barrier: closest {plain}"
    );
    assert!(
        aware >= pair.barrier.distance - 1e-3,
        "delay-aware: closest {aware}"
    );
}

/// Without ages or delays the delay-aware pair keeps D as the plain one does.
#[test]
fn without_delays_the_delay_aware_barrier_keeps_the_distance() {
    let pair = Pair {
        barrier: Barrier {
            braking: 6.0,
            rate: 5.0,
            distance: 0.5,
        },
        acceleration: 6.0,
        age_s: 0.0,
        delay_s: 0.0,
        period_s: STEP_S,
    };
    let start = head_on(3.0, 2.0);
    let aware = pair.closest(start, Vector3::z(), true);
    assert!(aware >= pair.barrier.distance - 1e-3, "closest {aware}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Any ages up to 150 ms, command delays up to 20 ms and control periods up to 10 ms:
    /// a pair that starts with h⁻ ≥ 0 never comes inside D (to the discretisation's error).
    #[test]
    fn a_delay_aware_pair_never_comes_inside_the_barrier_distance(
        age_s in 0.0..0.15f64,
        delay_s in 0.0..0.02f64,
        period_steps in 1..40usize,
        acceleration in 2.0..12.0f64,
        braking_share in 0.3..1.0f64,
        rate in 0.5..20.0f64,
        separation in 1.0..10.0f64,
        speed in 0.0..4.0f64,
        wander in unit(),
    ) {
        let pair = Pair {
            barrier: Barrier { braking: 2.0 * acceleration * braking_share, rate, distance: 0.5 },
            acceleration,
            age_s,
            delay_s,
            period_s: period_steps as f64 * STEP_S,
        };
        let start = head_on(separation, speed);
        prop_assume!(pair.starts_safe(start));
        let closest = pair.closest(start, wander, true);
        prop_assert!(closest >= pair.barrier.distance - 1e-3, "closest {closest}");
    }
}

#[test]
fn a_set_reaching_inside_the_distance_pushes_apart_at_the_braking_limit() {
    let barrier = Barrier {
        braking: 4.0,
        rate: 5.0,
        distance: 0.5,
    };
    let set = super::Reachable {
        centre: Vector3::new(0.6, 0.0, 0.0),
        radius: 0.2,
        velocity: Vector3::zeros(),
        velocity_radius: 0.0,
    };
    assert_eq!(barrier.robust_value(&set), None);
    match barrier.robust_constraint(&set) {
        Some(Set::HalfSpace(h)) => {
            assert_eq!(h.normal, -Vector3::x());
            assert_eq!(h.offset, -2.0);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn cones_beyond_the_acceleration_bound_are_kept_and_the_bound_exceeded() {
    // Two neighbours 1.5 m away along −x and −y, closing at 5 m/s: each cone asks for
    // a_b/2 = 2 m/s² away from its neighbour over its cap, together more than A = 2.5.
    let barrier = Barrier {
        braking: 4.0,
        rate: 5.0,
        distance: 0.5,
    };
    let delay = Delay {
        acceleration: 2.5,
        command_delay: 0.01,
        hold: 0.002,
    };
    let mut filter = SafetyFilter::new(barrier, 2).with_delay(Some(delay));
    let own = OwnState {
        position: Vector3::new(0.0, 0.0, -5.0),
        ..own()
    };
    let neighbours = [
        neighbour(Vector3::new(1.5, 0.0, 0.0), Vector3::new(-5.0, 0.0, 0.0)),
        neighbour(Vector3::new(0.0, 1.5, 0.0), Vector3::new(0.0, -5.0, 0.0)),
    ];
    let bound = Bound::Ball(20.0);
    let a = filter
        .filter(&Vector3::zeros(), &bound, &own, &neighbours)
        .unwrap();
    // The own ball is gone from the sets; everything else is met, beyond A.
    let sets = filter.projection.sets.clone();
    assert!(matches!(sets[0], Set::Cap(_)) && matches!(sets[1], Set::Cap(_)));
    assert!(sets.iter().all(|s| s.violation(&a) <= 1e-9), "{a}");
    assert!(a.norm() > 2.5, "{a}");
    // Negative control: with ‖a‖ ≤ A kept the sets do not meet, Dykstra does not
    // converge and its iterate leaves a cone violated.
    let mut within = sets;
    within.insert(
        2,
        Set::Ball {
            centre: Vector3::zeros(),
            radius: 2.5,
        },
    );
    let (b, converged) = projection(&within)
        .project(&Vector3::zeros(), MAX_CYCLES)
        .unwrap();
    assert!(!converged);
    assert!(within[..2].iter().any(|s| s.violation(&b) > 1e-3), "{b}");
}
