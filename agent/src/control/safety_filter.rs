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
//! infeasible or degenerate case reaches; the result is then moved into the bound). Where
//! Dykstra stalls, the exact projection from the active set its increments mark is tried
//! every [`STALLED`] cycles and kept when it meets the KKT conditions (module
//! `active_set`); with the delay-aware barrier's cones among the sets, Newton's method on
//! those conditions every [`CURVED_STALLED`] cycles (module `curved`), and a projection
//! that does not converge within [`CURVED_CYCLES`] is handled as module `reachable` says
//! ("When the sets do not meet").
//! Buffers are sized for the fleet once; nothing is allocated per tick.

use nalgebra::Vector3;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::ThrustLimits;

use super::thrust_limits::clip;
use crate::sensing::{Neighbour, OwnState};

mod active_set;
mod curved;
mod reachable;

use reachable::Cap;
pub use reachable::Delay;

/// At most this many Dykstra cycles. Most cases converge in tens; where a half-space
/// meets the tilt cone at a shallow angle Dykstra can stall for thousands of cycles
/// (docs/design-notes.md, "Dykstra's cycles"). The cap bounds the time of such a case and
/// of an infeasible one.
const MAX_CYCLES: usize = 20_000;

/// Every this many cycles without convergence, the exact projection from the active set
/// Dykstra's iterate suggests is tried (module `active_set`): well beyond the tens of
/// cycles a usual case takes, so only a stalled one reaches it.
const STALLED: usize = 1_000;

/// With the delay-aware barrier's cones among the sets, every this many cycles without
/// convergence the exact projection by Newton's method (module `curved`) is tried: two
/// such cones active at once stall Dykstra far longer than the other cases take
/// (docs/performance.md). Without them the filter's path is [`STALLED`]'s alone, as
/// before the delay-aware barrier.
const CURVED_STALLED: usize = 50;

/// With those cones among the sets, this many cycles before the filter takes them as not
/// meeting within the acceleration ball, or only just (no multipliers), where Dykstra
/// creeps: far beyond the cycles at which Newton's step finds the others
/// (docs/performance.md). Sets without a cone get [`MAX_CYCLES`] and keep the ball.
const CURVED_CYCLES: usize = 1_000;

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
    /// The delay-aware half-condition over a cap of normals (module `reachable`).
    Cap(Cap),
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
            Set::Cap(cap) => cap.violation(a),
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
            Set::Cap(cap) => cap.project(a),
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
    /// in every set, else Dykstra's iterate after convergence (or the cycle cap), with
    /// whether it converged.
    fn project(&mut self, x0: &Vector3<f64>, cycles: usize) -> Option<(Vector3<f64>, bool)> {
        let mut violated = self.sets.iter().filter(|s| s.violation(x0) > 0.0);
        let first = violated.next()?;
        if violated.next().is_none()
            && let Set::HalfSpace(_) = first
        {
            let x = first.project(x0);
            let tolerance = FEASIBLE * (1.0 + x.norm());
            if self.sets.iter().all(|s| s.violation(&x) <= tolerance) {
                return Some((x, true));
            }
        }
        Some(self.iterate(x0, cycles))
    }

    /// Dykstra's iteration: x ← P_k(x + p_k), p_k ← x + p_k − P_k(x + p_k), cyclically,
    /// for at most `cycles` cycles; the iterate and whether it converged.
    fn iterate(&mut self, x0: &Vector3<f64>, cycles: usize) -> (Vector3<f64>, bool) {
        self.increments.clear();
        self.increments
            .extend(std::iter::repeat_n(Vector3::zeros(), self.sets.len()));
        let mut x = *x0;
        let scale = 1.0 + x0.norm_squared();
        let curved = self.sets.iter().any(|s| matches!(s, Set::Cap(_)));
        for cycle in 1..=cycles {
            let mut change = 0.0;
            for (set, increment) in self.sets.iter().zip(&mut self.increments) {
                let y = x + *increment;
                x = set.project(&y);
                let next = y - x;
                change += (next - *increment).norm_squared();
                *increment = next;
            }
            let tolerance = FEASIBLE * (1.0 + x.norm());
            if change <= CONVERGED * scale && self.sets.iter().all(|s| s.violation(&x) <= tolerance)
            {
                return (x, true);
            }
            if curved
                && cycle % CURVED_STALLED == 0
                && let Some(exact) =
                    curved::exact_projection(&self.sets, &self.increments, x0, &x, tolerance)
            {
                return (exact, true);
            }
            if cycle % STALLED == 0
                && let Some(exact) =
                    active_set::exact_projection(&self.sets, &self.increments, x0, tolerance)
            {
                return (exact, true);
            }
        }
        (x, false)
    }
}

/// One vehicle's safety filter: its barrier, with `[safety_filter.delay_aware]` the
/// bounds of its reachable sets, and the buffers for its constraints.
#[derive(Debug, Clone, PartialEq)]
pub struct SafetyFilter {
    barrier: Barrier,
    delay: Option<Delay>,
    projection: Dykstra,
}

/// The sets of the bound besides the neighbours' constraints: at most five (floor, ball,
/// cone, and the delay-aware barrier's ball of radius A and ground).
const BOUND_PIECES: usize = 5;

impl SafetyFilter {
    /// The filter with `barrier`, for up to `neighbours` neighbours without allocating.
    pub fn new(barrier: Barrier, neighbours: usize) -> Self {
        SafetyFilter {
            barrier,
            delay: None,
            projection: Dykstra::with_capacity(neighbours + BOUND_PIECES),
        }
    }

    /// This filter with the delay-aware barrier of bounds `delay` (module `reachable`).
    pub fn with_delay(self, delay: Option<Delay>) -> Self {
        SafetyFilter { delay, ..self }
    }

    /// The filter of a validated `scenario`, `None` without `[safety_filter]`.
    pub fn for_scenario(scenario: &Scenario) -> Option<Self> {
        Barrier::of(scenario).map(|b| {
            SafetyFilter::new(b, scenario.fleet.count)
                .with_delay(scenario.delay_bounds().map(Delay::from))
        })
    }

    /// The admissible acceleration nearest to `demanded` that keeps every perceived
    /// neighbour's half-constraint (relative velocities required; a neighbour without
    /// one is skipped); `None` when `demanded` already meets them and the bound. With
    /// the delay-aware barrier each constraint holds over the pair's reachable set from
    /// the ages of `own` and of each neighbour's state; ‖a‖ ≤ A and the ground's
    /// barrier are two more sets (module `reachable`).
    pub fn filter(
        &mut self,
        demanded: &Vector3<f64>,
        bound: &Bound,
        own: &OwnState,
        neighbours: &[Neighbour],
    ) -> Option<Vector3<f64>> {
        let sets = &mut self.projection.sets;
        sets.clear();
        let mut own_ball = None;
        match &self.delay {
            None => sets.extend(neighbours.iter().filter_map(|n| {
                let v = n.relative_velocity?;
                self.barrier
                    .half_constraint(&n.relative_position, &v)
                    .map(Set::HalfSpace)
            })),
            Some(delay) => {
                sets.extend(neighbours.iter().filter_map(|n| {
                    let set = delay.reachable(own, n)?;
                    self.barrier.robust_constraint(&set)
                }));
                own_ball = Some(sets.len());
                sets.push(Set::Ball {
                    centre: Vector3::zeros(),
                    radius: delay.acceleration,
                });
                sets.extend(delay.ground(&self.barrier, own).map(Set::HalfSpace));
            }
        }
        sets.extend(bound.pieces());
        let cones = sets.iter().any(|s| matches!(s, Set::Cap(_)));
        let Some(at) = own_ball.filter(|_| cones) else {
            let (a, _) = self.projection.project(demanded, MAX_CYCLES)?;
            return Some(bound.admit(&a));
        };
        let (a, converged) = self.projection.project(demanded, CURVED_CYCLES)?;
        if converged {
            return Some(bound.admit(&a));
        }
        // The constraints do not meet within ‖a‖ ≤ A, or only just: keep the pairs' and
        // the thrust's and let this vehicle exceed A; where those do not meet either, as
        // far as Dykstra gets with them (module `reachable`, "When the sets do not meet").
        self.projection.sets.remove(at);
        match self.projection.project(demanded, CURVED_CYCLES) {
            Some((b, _)) => Some(bound.admit(&b)),
            None => Some(bound.admit(demanded)),
        }
    }
}

#[cfg(test)]
mod tests;
