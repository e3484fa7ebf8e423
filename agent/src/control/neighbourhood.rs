//! The avoidance term A = Σ_j β′_j p_ij (+ Σ_o β′_o p_io) of Ω and its exact rate Ȧ, for
//! the two kinds of formation the thesis has:
//!
//! - virtual structure (Controllers 1–3, (4.17), (4.92)): the one-sided β of (4.3) between
//!   every pair inside the sensing radius;
//! - leader–follower (Controllers 4 and 5, (4.127), (4.136), (4.176), (4.184)): the
//!   two-sided β of (4.120)/(4.169) with the pull fixed (`TwoSidedAvoidance`), and
//!   obstacles measured by their surface distance.
//!
//! With α = ½‖·‖² (DESIGN.md), ∂α_ij/∂p_i = p_ij and ∂α_io/∂p_i = p_io, where
//! p_io = p − q_o and q_o is the point of obstacle o nearest to p (the gradient of half the
//! squared distance to a convex body), so α_io = ½ d_o² with d_o the surface distance.
//! Ȧ = Σ_j (β″ α̇_ij p_ij + β′ v_ij) + Σ_o (β″ α̇_io p_io + β′ J_o v), with α̇_ij = p_ijᵀv_ij,
//! α̇_io = p_ioᵀv and J_o = ∂p_io/∂p, the analytic Jacobian of the distance vector to a
//! cylinder: nothing is differentiated numerically.
//!
//! Which pairs pull (leader–follower). (4.124)/(4.173) sum the two-sided β over every
//! vehicle in range, so every pair that ever came within sensing range would be held
//! there; but the thesis's own formations (4.192) end with pairs 15 m apart and a 10 m
//! sensing range, and its vehicles all start within 6.4 m of each other: a pull between
//! all pairs traps those pairs at the sensing edge, a local minimum of V1 where
//! p_e = −β′p_ij ≠ 0 (docs/design-notes.md, "The pull between pairs"). The link the laws need is
//! follower–leader (the follower's reference is built from its leader, module
//! `reference_follower`), so the pull acts on that pair only, from both ends so the pair's
//! β stays one shared term of V1; every other pair, and every obstacle, gets the push
//! alone. (4.168) puts obstacles in the same β, whose pull would draw a vehicle towards
//! an obstacle at the edge of its range.
//!
//! With `obstacle_circulation` κ > 0, each obstacle's push comes with a tangential term
//! C_o that leads the vehicle round the obstacle (module `circulation`, with its
//! derivation); A then also holds Σ_o C_o, and Ȧ its exact rate.
//!
//! With `obstacle_yield_m` R, each obstacle's push β′_o p_io becomes (1 − y) β′_o p_io,
//! which fades out over the last R metres before the distance of the vehicle's reference
//! from that obstacle, so a reference inside a push zone is an equilibrium (module
//! `obstacle_yield`, with its derivation); its rate takes the reference's motion.

use nalgebra::{Matrix3, Vector3};
use swarm_schemas::Scenario;
use swarm_schemas::scenario::{Cylinder, Role, TwoSided};

use super::avoidance::{PairwiseAvoidance, Potential, TwoSidedAvoidance};
use super::circulation::{Bearings, circulation};
use super::obstacle_yield::{Clearances, ObstaclePush, ObstacleYield};
use crate::reference::ReferencePoint;
use crate::sensing::Neighbour;

/// The avoidance a formation law applies.
#[derive(Debug, Clone, PartialEq)]
pub enum Avoidance {
    /// The one-sided β of (4.3) between every pair in range (virtual structure).
    Pairwise(PairwiseAvoidance),
    /// The two-sided β on leader–follower links, the push elsewhere and from obstacles.
    LeaderFollower(LeaderFollowerAvoidance),
}

/// A, Ȧ and this vehicle's share of the avoidance potential at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AvoidanceField {
    /// A = Σ_j β′_j p_ij + Σ_o β′_o p_io.
    pub push: Vector3<f64>,
    /// Ȧ, exact.
    pub rate: Vector3<f64>,
    /// ½ Σ_j β_ij + Σ_o β_io: the share of V1 (each pair is shared by its two vehicles).
    pub potential: f64,
}

impl Avoidance {
    /// The avoidance of vehicle `id` in a validated `scenario`: two-sided for the
    /// leader–follower controllers, one-sided between the avoidance radii otherwise.
    pub fn for_vehicle(scenario: &Scenario, id: u32) -> Self {
        match scenario.avoidance.two_sided {
            Some(two_sided) => Avoidance::LeaderFollower(LeaderFollowerAvoidance::for_vehicle(
                scenario, id, two_sided,
            )),
            None => Avoidance::Pairwise(PairwiseAvoidance::from_radii(
                scenario.avoidance.inner_radius_m,
                scenario.avoidance.outer_radius_m,
            )),
        }
    }

    /// The field at own position `p`, velocity `v`, with `neighbours` (relative
    /// velocities required) and the vehicle's `reference` (which only the circulation
    /// round obstacles and the yield to the reference look at). Thesis (4.17), (4.92), (4.127), (4.136), (4.176),
    /// (4.184): A of Ω, with its exact rate.
    pub fn field(
        &self,
        p: &Vector3<f64>,
        v: &Vector3<f64>,
        reference: &ReferencePoint,
        neighbours: &[Neighbour],
    ) -> AvoidanceField {
        let mut field = AvoidanceField {
            push: Vector3::zeros(),
            rate: Vector3::zeros(),
            potential: 0.0,
        };
        for n in neighbours {
            let v_ij = n
                .relative_velocity
                .expect("avoidance needs the relative velocities (measured or estimated)");
            let alpha = 0.5 * n.relative_position.norm_squared();
            let beta = match self {
                Avoidance::Pairwise(pairwise) => pairwise.potential(alpha),
                Avoidance::LeaderFollower(lf) => lf.pair_potential(n.id, alpha),
            };
            field.add(
                beta.d1,
                beta.d2 * n.relative_position.dot(&v_ij),
                &n.relative_position,
                &v_ij,
            );
            field.potential += 0.5 * beta.value;
        }
        if let Avoidance::LeaderFollower(lf) = self {
            // Obstacles push only, and the push ends at α^S + δ, inside the pull zone
            // (α^R − δ, α^R) by validation: an obstacle acts only from inside the sensing
            // radius without a range test of its own.
            for c in &lf.obstacles {
                // Inside an obstacle (a collision, which the supervisor counts) there is no
                // outward direction to push along.
                let Some((p_io, jacobian)) = obstacle_offset(c, p) else {
                    continue;
                };
                let alpha = 0.5 * p_io.norm_squared();
                let beta = lf.pairs.push(alpha);
                let (alpha_rate, p_io_rate) = (p_io.dot(v), jacobian * v);
                // Without the yield, or where it is idle, the thesis's push, computed
                // exactly as without the option.
                let push = lf
                    .obstacle_yield
                    .filter(|_| beta.value != 0.0)
                    .and_then(|y| {
                        let (p_ro, _) = obstacle_offset(c, &reference.position)?;
                        let p_e = p - reference.position;
                        let at = Clearances {
                            vehicle: alpha,
                            vehicle_rate: alpha_rate,
                            reference: 0.5 * p_ro.norm_squared(),
                            reference_rate: p_ro.dot(&reference.velocity),
                            error: 0.5 * p_e.norm_squared(),
                            error_rate: p_e.dot(&(v - reference.velocity)),
                        };
                        y.push(&beta, &at)
                    })
                    .unwrap_or_else(|| ObstaclePush::thesis(&beta, alpha_rate));
                field.add(push.d1, push.d1_rate, &p_io, &p_io_rate);
                field.potential += push.value;
                // κ = 0 is the thesis's law, computed exactly as without the option.
                if lf.circulation > 0.0 && push.d1 != 0.0 {
                    let bearings = Bearings {
                        position: p,
                        velocity: v,
                        reference: &reference.position,
                        reference_velocity: &reference.velocity,
                    };
                    let round = circulation(
                        lf.circulation,
                        c,
                        (push.d1, push.d1_rate),
                        &p_io,
                        &p_io_rate,
                        &bearings,
                    );
                    field.push += round.term;
                    field.rate += round.rate;
                }
            }
        }
        field
    }
}

impl AvoidanceField {
    /// One term β′ x, with rate (β′)˙ x + β′ ẋ ((β′)˙ = β″ α̇ for a β of α alone).
    fn add(&mut self, d1: f64, d1_rate: f64, x: &Vector3<f64>, x_rate: &Vector3<f64>) {
        self.push += d1 * x;
        self.rate += d1_rate * x + d1 * x_rate;
    }
}

/// The leader–follower avoidance of one vehicle (module doc). Thesis (4.168)–(4.169).
#[derive(Debug, Clone, PartialEq)]
pub struct LeaderFollowerAvoidance {
    /// β of (4.169) between vehicles, pull as fixed in `TwoSidedAvoidance`.
    pub pairs: TwoSidedAvoidance,
    /// Whether the pull acts at all (`TwoSided::pull`).
    pub pull: bool,
    /// The vehicles this one is pulled towards: its leader, or a leader's followers.
    pub pull_partners: Vec<u32>,
    /// The known obstacle map; each acts only while its surface is in the push zone.
    pub obstacles: Vec<Cylinder>,
    /// κ of the circulation round obstacles (`TwoSided::obstacle_circulation`, module
    /// `circulation`); 0: none, the thesis's law.
    pub circulation: f64,
    /// The obstacles' yield to the reference (`TwoSided::obstacle_yield_m`, module
    /// `obstacle_yield`); `None`: the thesis's push.
    pub obstacle_yield: Option<ObstacleYield>,
}

impl LeaderFollowerAvoidance {
    /// Vehicle `id` of a validated leader–follower `scenario` with the zones of `two_sided`.
    pub fn for_vehicle(scenario: &Scenario, id: u32, two_sided: TwoSided) -> Self {
        let groups = &scenario.fleet.groups;
        let pull_partners = match scenario.role(id as usize) {
            Some((g, Role::Leader)) => groups[g].followers.iter().map(|&f| f as u32).collect(),
            Some((g, Role::Follower(_))) => vec![groups[g].leader as u32],
            None => Vec::new(),
        };
        LeaderFollowerAvoidance {
            pairs: TwoSidedAvoidance::new(
                scenario.avoidance.safety_radius_m,
                scenario.sensing.radius_m,
                two_sided.delta_m2,
                two_sided.avoidance_gain,
            ),
            pull: two_sided.pull,
            pull_partners,
            obstacles: scenario.cylinders(),
            circulation: two_sided.obstacle_circulation,
            obstacle_yield: two_sided.obstacle_yield_m.map(|r| {
                let safety = scenario.avoidance.safety_radius_m;
                let edge = (2.0 * (0.5 * safety * safety + two_sided.delta_m2)).sqrt();
                ObstacleYield::new(r, safety, edge)
            }),
        }
    }

    /// β between this vehicle and `other`: two-sided for a leader–follower link unless
    /// the pull is switched off, the push alone otherwise (module doc).
    fn pair_potential(&self, other: u32, alpha: f64) -> Potential {
        if self.pull && self.pull_partners.contains(&other) {
            self.pairs.potential(alpha)
        } else {
            self.pairs.push(alpha)
        }
    }
}

/// p_io = p − q_o and J_o = ∂p_io/∂p for a point outside the cylinder; `None` inside or
/// on it.
pub fn obstacle_offset(c: &Cylinder, p: &Vector3<f64>) -> Option<(Vector3<f64>, Matrix3<f64>)> {
    if c.surface_distance((*p).into()) <= 0.0 {
        return None;
    }
    let h = Vector3::new(p.x - c.centre_m[0], p.y - c.centre_m[1], 0.0);
    let r = h.norm();
    let mut dq = Matrix3::zeros();
    let mut q = *p;
    if r > c.radius_m {
        // q_h = c + R e_r, ∂q_h/∂p_h = (R/r)(I − e_r e_rᵀ).
        let e = h / r;
        q.x = c.centre_m[0] + c.radius_m * e.x;
        q.y = c.centre_m[1] + c.radius_m * e.y;
        let tangential =
            Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0) - e * e.transpose();
        dq += (c.radius_m / r) * tangential;
    } else {
        dq[(0, 0)] = 1.0;
        dq[(1, 1)] = 1.0;
    }
    // The solid spans z ∈ [−height, 0] (NED).
    if p.z < -c.height_m {
        q.z = -c.height_m;
    } else if p.z > 0.0 {
        q.z = 0.0;
    } else {
        dq[(2, 2)] = 1.0;
    }
    Some((p - q, Matrix3::identity() - dq))
}

#[cfg(test)]
mod tests;
