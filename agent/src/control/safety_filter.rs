//! The actuator-aware safety filter (`[safety_filter]`): a control-barrier-function
//! filter on a vehicle's commanded acceleration that keeps every pair at least D apart
//! with the acceleration the vehicles really have. The thesis's avoidance proof (§4.2)
//! assumes unbounded acceleration: with 2 g of thrust and 40° of tilt its β lets crossing
//! vehicles pass inside the safety radius (DESIGN.md).
//!
//! # The barrier
//! For vehicles i, j with p = p_ij = p_i − p_j, v = v_ij, d = ‖p‖, n = p/d and
//! ḋ = nᵀv (negative while they close), take the braking-distance barrier
//!
//!   h = √(2 a_b (d − D)) + ḋ.
//!
//! h ≥ 0 says the pair can still stop closing before d = D by decelerating its
//! separation at a_b: from −ḋ = √(2 a_b (d − D)), braking at a_b stops it exactly at D.
//! Along the double-integrator dynamics ṗ = v, v̇ = a_i − a_j, with s = √(2 a_b (d − D)):
//!
//!   ṡ = a_b ḋ / s,   d/dt ḋ = nᵀ(a_i − a_j) + ṅᵀv = nᵀ(a_i − a_j) + ‖v_⊥‖²/d,
//!
//! since ṅ = (v − n ḋ)/d and v_⊥ = v − n ḋ is the tangential part (which only helps). The
//! condition ḣ ≥ −γ h (a class-K function of h, γ = `rate_1_s`) is therefore the
//! half-space
//!
//!   nᵀ(a_i − a_j) ≥ b,   b = −γ h − a_b ḋ / s − ‖v_⊥‖²/d,
//!
//! linear in the accelerations (relative degree one, which is why the barrier has ḋ in
//! it: a barrier on d alone has relative degree two). It is decentralised by splitting it
//! in halves: i keeps nᵀa_i ≥ b/2 and j keeps (−n)ᵀa_j ≥ b/2; both compute the same b
//! from the relative state each perceives, and the halves add up to the pair's condition.
//!
//! # What is guaranteed, and under which assumptions
//! If (A1) both vehicles perceive p_ij and v_ij exactly and at the same instant, (A2) both
//! run the filter with the same a_b, γ and D, (A3) each vehicle's acceleration is the one
//! the filter returns, (A4) each vehicle's constraints are jointly satisfiable within its
//! bound, and (A5) h ≥ 0 when the pair first comes within sensing range, then h stays
//! ≥ 0 (ḣ ≥ −γh, comparison lemma), so −ḋ ≤ √(2 a_b (d − D)) and d never goes below D
//! (the separation reaches D at most with ḋ = 0, and h = ḋ ≥ 0 there).
//!
//! (A4) holds for a single neighbour: when h ≥ 0, −ḋ ≤ s, so b ≤ −a_b ḋ/s ≤ a_b, and a_i =
//! (b/2) n is admissible whenever a_b/2 is at most the acceleration the vehicle has in
//! every direction (validated: `ThrustLimits::guaranteed_acceleration_m_s2` for quadrotors,
//! the bound itself for point masses). With several neighbours it can fail — a vehicle
//! squeezed between two that close from opposite sides would need both directions at
//! once — and nothing decentralised can promise more: the projection then returns an
//! admissible iterate that meets the constraints as far as it got (module tests).
//! (A5) holds when the sensing radius R admits the closing speeds that occur:
//! −ḋ ≤ √(2 a_b (R − D)) on first sight (validation requires D < R; a scenario starting
//! at rest within range meets it).
//!
//! (A3) is where a quadrotor departs: the filter acts on the virtual control F (the
//! desired acceleration a = g e3 + d̂_v − F) before the thrust and attitude extraction,
//! and the attitude has to turn before the filtered force acts; the adaptive laws'
//! estimated mass and disturbance also make the applied acceleration differ from a. The
//! shipped files absorb that with a_b at half of its bound (each vehicle brakes with half
//! of what it has in every direction, 3.15 of 6.31 m/s² with the shipped limits, the rest
//! left for the inner loop to catch up with) and a distance margin in D (`margin_m`); the
//! closed-loop tests measure that this suffices on the crossings, and that the full bound
//! without a margin does not. When h < 0 after all (lag, a perception delay), b is capped
//! at a_b: the pair brakes as hard as the barrier's model allows, with no guarantee left.
//!
//! # The projection
//! Each vehicle returns the admissible acceleration nearest to the one its law asks for
//! that meets every half-constraint: the Euclidean projection onto the intersection of
//! the half-spaces and the bound (a ball ‖a‖ ≤ a_max for a point mass; for a quadrotor
//! a = g e3 + d̂_v − F with F in the floor, tilt cone and norm ball of module
//! `thrust_limits`). When the demand already meets them it is returned untouched; one
//! violated half-space whose projection is admissible is solved in closed form (then it
//! is the projection onto the intersection too, which lies inside the half-space);
//! otherwise Dykstra's alternating projection, whose iterates converge to the exact
//! projection onto an intersection of closed convex sets, each projected in closed form
//! (to a tolerance far below any physical acceleration, within a cycle cap that only an
//! infeasible or degenerate case reaches; the result is then moved into the bound).
//! Buffers are sized for the fleet once; nothing is allocated per tick.

use nalgebra::Vector3;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::ThrustLimits;

use super::thrust_limits::clip;
use crate::sensing::Neighbour;

/// At most this many Dykstra cycles. Most cases converge in tens; where a half-space
/// meets the tilt cone at a shallow angle Dykstra can stall for thousands of cycles
/// (measured: a case of four half-spaces and the thrust bound, feasible to 1e-2 m/s² after
/// 1000 cycles and exact after 10 000). The cap bounds the time of such a case and of an
/// infeasible one (some 0.3 ms at 10⁴ cycles of seven sets).
const MAX_CYCLES: usize = 20_000;

/// A cycle that changes the Dykstra increments by less than this (relative, squared)
/// while the iterate meets every set to [`FEASIBLE`] ends the iteration: far below any
/// physical acceleration.
const CONVERGED: f64 = 1e-24;

/// How far outside a set an iterate may be and count as in it (relative).
const FEASIBLE: f64 = 1e-11;

/// The barrier every vehicle of the fleet uses (both halves of a pair must agree).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Barrier {
    /// a_b, the relative deceleration the pair brakes with, m/s².
    pub braking: f64,
    /// γ of ḣ ≥ −γ h, 1/s.
    pub rate: f64,
    /// D, the distance the barrier keeps: the safety radius plus the margin, m.
    pub distance: f64,
}

/// {a : nᵀa ≤ offset}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfSpace {
    /// n, of unit length.
    pub normal: Vector3<f64>,
    pub offset: f64,
}

/// The accelerations a vehicle can produce.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// A point mass: ‖a‖ ≤ the radius, m/s².
    Ball(f64),
    /// A quadrotor: a = unforced − F with F inside the thrust limits, where `unforced` is
    /// the acceleration without thrust as the law models it (g e3, plus d̂_v).
    Thrust {
        limits: ThrustLimits,
        unforced: Vector3<f64>,
    },
}

/// A closed convex set with a closed-form projection.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Set {
    HalfSpace(HalfSpace),
    /// ‖a − centre‖ ≤ radius.
    Ball {
        centre: Vector3<f64>,
        radius: f64,
    },
    /// {a : ‖F_xy‖ ≤ F_z tan θ} with F = apex − a: the thrust tilt cone.
    Cone {
        apex: Vector3<f64>,
        tan: f64,
    },
}

impl Barrier {
    /// The barrier of a validated `scenario`'s `[safety_filter]`, if it has one.
    pub fn of(scenario: &Scenario) -> Option<Barrier> {
        scenario.safety_filter.map(|f| Barrier {
            braking: f.braking_m_s2,
            rate: f.rate_1_s,
            distance: scenario.avoidance.safety_radius_m + f.margin_m,
        })
    }

    /// h = √(2 a_b (d − D)) + ḋ for relative position `p` and velocity `v` (with the
    /// square root taken as 0 inside D).
    pub fn value(&self, p: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        let d = p.norm();
        (2.0 * self.braking * (d - self.distance)).max(0.0).sqrt() + p.dot(v) / d
    }

    /// b of the pair condition nᵀ(a_i − a_j) ≥ b for relative position `p` = p_i − p_j
    /// and velocity `v`, capped at a_b; `None` where it cannot bind (separating at D, or
    /// no direction at d = 0).
    pub fn pair_bound(&self, p: &Vector3<f64>, v: &Vector3<f64>) -> Option<f64> {
        let d = p.norm();
        if d <= f64::MIN_POSITIVE {
            return None;
        }
        let n = p / d;
        let closing = n.dot(v);
        let gap = d - self.distance;
        if gap <= 0.0 {
            // Inside D: push apart as hard as the model allows.
            return Some(self.braking);
        }
        let s = (2.0 * self.braking * gap).sqrt();
        let tangential = (v.norm_squared() - closing * closing).max(0.0);
        let b = -self.rate * self.value(p, v) - self.braking * closing / s - tangential / d;
        (b > f64::NEG_INFINITY).then(|| b.min(self.braking))
    }

    /// Vehicle i's half of the pair condition, nᵀa_i ≥ b/2, as a half-space on a_i.
    pub fn half_constraint(&self, p: &Vector3<f64>, v: &Vector3<f64>) -> Option<HalfSpace> {
        let b = self.pair_bound(p, v)?;
        Some(HalfSpace {
            normal: -p.normalize(),
            offset: -0.5 * b,
        })
    }
}

impl HalfSpace {
    fn violation(&self, a: &Vector3<f64>) -> f64 {
        self.normal.dot(a) - self.offset
    }
}

impl Bound {
    /// The sets whose intersection is the bound.
    fn pieces(&self) -> impl Iterator<Item = Set> {
        let (first, rest) = match *self {
            Bound::Ball(radius) => (
                Set::Ball {
                    centre: Vector3::zeros(),
                    radius,
                },
                None,
            ),
            Bound::Thrust { limits, unforced } => (
                // F_z ≥ f_min ⇔ a_z ≤ unforced_z − f_min.
                Set::HalfSpace(HalfSpace {
                    normal: Vector3::z(),
                    offset: unforced.z - limits.min_vertical_m_s2,
                }),
                Some([
                    Set::Ball {
                        centre: unforced,
                        radius: limits.max_m_s2,
                    },
                    Set::Cone {
                        apex: unforced,
                        tan: limits.max_tilt_rad.tan(),
                    },
                ]),
            ),
        };
        std::iter::once(first).chain(rest.into_iter().flatten())
    }

    /// `a` moved into the bound (by at most the rounding of a converged projection).
    fn admit(&self, a: &Vector3<f64>) -> Vector3<f64> {
        match *self {
            Bound::Ball(radius) => Set::Ball {
                centre: Vector3::zeros(),
                radius,
            }
            .project(a),
            Bound::Thrust { limits, unforced } => unforced - clip(&limits, &(unforced - a)),
        }
    }
}

impl Set {
    /// How far `a` is outside (≤ 0 inside), in m/s² (for the cone, of the thrust's
    /// horizontal part beyond the tilt).
    fn violation(&self, a: &Vector3<f64>) -> f64 {
        match self {
            Set::HalfSpace(h) => h.violation(a),
            Set::Ball { centre, radius } => (a - centre).norm() - radius,
            Set::Cone { apex, tan } => {
                let f = apex - a;
                f.xy().norm() - f.z * tan
            }
        }
    }

    /// The nearest point of the set to `a`.
    fn project(&self, a: &Vector3<f64>) -> Vector3<f64> {
        match self {
            Set::HalfSpace(h) => {
                let excess = h.violation(a);
                if excess <= 0.0 {
                    *a
                } else {
                    a - h.normal * excess
                }
            }
            Set::Ball { centre, radius } => {
                let offset = a - centre;
                let norm = offset.norm();
                if norm <= *radius {
                    *a
                } else {
                    centre + offset * (radius / norm)
                }
            }
            Set::Cone { apex, tan } => apex - project_on_cone(&(apex - a), *tan),
        }
    }
}

/// The projection of `f` onto the cone ‖f_xy‖ ≤ f_z tan θ (axis +z, apex 0): itself
/// inside, the apex inside the polar cone (‖f_xy‖ tan θ ≤ −f_z), else its component
/// along the nearest generator (sin θ u, cos θ) with u = f_xy/‖f_xy‖.
fn project_on_cone(f: &Vector3<f64>, tan: f64) -> Vector3<f64> {
    let r = f.xy().norm();
    if r <= f.z * tan {
        return *f;
    }
    if r * tan <= -f.z {
        return Vector3::zeros();
    }
    let (sin, cos) = tan.atan().sin_cos();
    let along = r * sin + f.z * cos;
    let u = f.xy() / r;
    Vector3::new(along * sin * u.x, along * sin * u.y, along * cos)
}

/// Dykstra's alternating projection onto an intersection of [`Set`]s, with its buffers.
#[derive(Debug, Clone, PartialEq)]
struct Dykstra {
    sets: Vec<Set>,
    /// One increment per set, reused across calls.
    increments: Vec<Vector3<f64>>,
}

impl Dykstra {
    fn with_capacity(sets: usize) -> Self {
        Dykstra {
            sets: Vec::with_capacity(sets),
            increments: Vec::with_capacity(sets),
        }
    }

    /// The projection of `x0` onto the intersection of `self.sets`: `None` if `x0` is in
    /// every set, the closed form for a single violated half-space whose projection is
    /// in every set, else Dykstra's iterate after convergence (or the cycle cap).
    fn project(&mut self, x0: &Vector3<f64>) -> Option<Vector3<f64>> {
        let mut violated = self.sets.iter().filter(|s| s.violation(x0) > 0.0);
        let first = violated.next()?;
        if violated.next().is_none()
            && let Set::HalfSpace(_) = first
        {
            let x = first.project(x0);
            let tolerance = FEASIBLE * (1.0 + x.norm());
            if self.sets.iter().all(|s| s.violation(&x) <= tolerance) {
                return Some(x);
            }
        }
        Some(self.iterate(x0))
    }

    /// Dykstra's iteration: x ← P_k(x + p_k), p_k ← x + p_k − P_k(x + p_k), cyclically.
    fn iterate(&mut self, x0: &Vector3<f64>) -> Vector3<f64> {
        self.increments.clear();
        self.increments
            .extend(std::iter::repeat_n(Vector3::zeros(), self.sets.len()));
        let mut x = *x0;
        let scale = 1.0 + x0.norm_squared();
        for _ in 0..MAX_CYCLES {
            let mut change = 0.0;
            for (set, increment) in self.sets.iter().zip(&mut self.increments) {
                let y = x + *increment;
                x = set.project(&y);
                let next = y - x;
                change += (next - *increment).norm_squared();
                *increment = next;
            }
            if change <= CONVERGED * scale {
                let tolerance = FEASIBLE * (1.0 + x.norm());
                if self.sets.iter().all(|s| s.violation(&x) <= tolerance) {
                    break;
                }
            }
        }
        x
    }
}

/// One vehicle's safety filter: its barrier and the buffers for its constraints.
#[derive(Debug, Clone, PartialEq)]
pub struct SafetyFilter {
    barrier: Barrier,
    projection: Dykstra,
}

/// The sets of the bound besides the half-spaces: at most three (floor, ball, cone).
const BOUND_PIECES: usize = 3;

impl SafetyFilter {
    /// The filter with `barrier`, for up to `neighbours` neighbours without allocating.
    pub fn new(barrier: Barrier, neighbours: usize) -> Self {
        SafetyFilter {
            barrier,
            projection: Dykstra::with_capacity(neighbours + BOUND_PIECES),
        }
    }

    /// The filter of a validated `scenario`, `None` without `[safety_filter]`.
    pub fn for_scenario(scenario: &Scenario) -> Option<Self> {
        Barrier::of(scenario).map(|b| SafetyFilter::new(b, scenario.fleet.count))
    }

    /// The admissible acceleration nearest to `demanded` that keeps every perceived
    /// neighbour's half-constraint (relative velocities required; a neighbour without
    /// one is skipped); `None` when `demanded` already meets them and the bound.
    pub fn filter(
        &mut self,
        demanded: &Vector3<f64>,
        bound: &Bound,
        neighbours: &[Neighbour],
    ) -> Option<Vector3<f64>> {
        let sets = &mut self.projection.sets;
        sets.clear();
        sets.extend(neighbours.iter().filter_map(|n| {
            let v = n.relative_velocity?;
            self.barrier
                .half_constraint(&n.relative_position, &v)
                .map(Set::HalfSpace)
        }));
        sets.extend(bound.pieces());
        self.projection.project(demanded).map(|a| bound.admit(&a))
    }
}

#[cfg(test)]
mod tests {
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

    fn projection(sets: &[Set]) -> Dykstra {
        let mut d = Dykstra::with_capacity(sets.len());
        d.sets.extend_from_slice(sets);
        d
    }

    fn neighbour(p: Vector3<f64>, v: Vector3<f64>) -> Neighbour {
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
    fn brute_force_agrees(sets: &[Set], x0: &Vector3<f64>, x: &Vector3<f64>, seed: u64) -> bool {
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
        assert_eq!(filter.filter(&demanded, &Bound::Ball(5.0), &n), None);
        let bound = Bound::Thrust {
            limits: LIMITS,
            unforced: gravity(),
        };
        assert_eq!(filter.filter(&demanded, &bound, &n), None);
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
            .filter(&demanded, &Bound::Ball(10.0), &[neighbour(p, v)])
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
            let a = projection(&sets).project(a0).unwrap();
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
        let a = projection(&sets)
            .project(&Vector3::new(0.5, 0.0, 0.0))
            .unwrap();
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
            match projection(&sets).project(&x0) {
                None => prop_assert!(sets.iter().all(|s| s.violation(&x0) <= 0.0)),
                Some(x) => prop_assert!(brute_force_agrees(&sets, &x0, &x, seed), "{x0} → {x}"),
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
                    .filter(&desired, &bound, &[neighbour(p, v)])
                    .unwrap_or(desired);
                let desired_j = (-toward * push + wander * (1.0 - push)).normalize() * a_max;
                let a_j = filter_j
                    .filter(&desired_j, &bound, &[neighbour(-p, -v)])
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
}
