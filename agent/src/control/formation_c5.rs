//! Controller 5 (thesis §4.6): leader–follower formation of second-order (point-mass)
//! vehicles with two-sided avoidance of neighbours and avoidance of obstacles,
//! (4.164)–(4.189).
//!
//! Every vehicle, leader or follower, runs the same law on its own reference p_d:
//! leaders p_Ldi = p_d + L_LdLi(t) (Control Objective 4.5; `crate::reference`), followers
//! p_FLdij = p_Li + L_FLdij(t) from the perceived leader (`crate::reference_follower`):
//!   p_e = p − p_d                                                  (4.171)
//!   Ω = p_e + Σ_j β′_j p_ij + Σ_o β′_o p_io                        (4.176), (4.184)
//!   α_v = −k1 Ω + ṗ_d,  v_e = v − α_v                              (4.177), (4.185)
//!   F = −k2 v_e + α̇_v − Ω                                          (4.180), (4.188)
//! with α = ½‖·‖² (DESIGN.md), j over the vehicles inside the sensing radius and o over
//! the obstacles whose surface is inside it; p_io = p − q_o with q_o the point of
//! obstacle o nearest to p, so α_io = ½ d_o² with d_o the surface distance.
//!
//! Derivation (the Lyapunov function of (4.173), (4.178)). With
//! V1 = Σ_i [½‖p_ei‖² + ½Σ_j β_ij + Σ_o β_io] (each pair shared by its two vehicles) and
//! ∂α_ij/∂p_i = p_ij, ∂α_io/∂p_i = p_io (q_o is the nearest point of a convex body):
//!   V̇1 = Σ_i Ω_iᵀ v_i − p_eiᵀ ṗ_di = Σ_i Ω_iᵀ(v_ei − k1 Ω_i) + A_iᵀ ṗ_di,
//! where A_i = Ω_i − p_ei. The last term is what the thesis drops by writing
//! ṗ_ijmn = v_eij − v_emn (4.174): it vanishes when the references of i and j move alike
//! and wherever the avoidance is idle (A = 0), which is where the tolerance of a scenario
//! is met. With V2 = V1 + ½Σ‖v_ei‖², V̇2 = Σ_i [−k1‖Ω_i‖² + v_eiᵀ(F_i − α̇_vi + Ω_i)] +
//! A_iᵀṗ_di, and F of (4.180)/(4.188) leaves V̇2 = −Σ(k1‖Ω‖² + k2‖v_e‖²) + Σ A_iᵀṗ_di:
//! the thesis's F is consistent with its V2 and is used as printed.
//!
//! The sign that is not: (4.169) subtracts the pull h(α, α^R − δ, α^R)/α, (4.120) adds
//! it, and neither attracts across the whole pull zone. The pairwise β is
//! `TwoSidedAvoidance`, which fixes that (its doc has the derivation).
//!
//! Which pairs pull. (4.173) sums the two-sided β over every vehicle in range, so every
//! pair that ever came within sensing range would be held there; but the thesis's own
//! formations (4.192) end with pairs 15 m apart and a 10 m sensing range, and its
//! vehicles all start within 6.4 m of each other: a pull between all pairs traps those
//! pairs at the sensing edge, a local minimum of V1 where p_e = −β′p_ij ≠ 0 (measured on
//! c5-goal: 0.5 m). The link the law needs is follower–leader (the follower's reference
//! is built from its leader, `crate::reference_follower`), so the pull acts on that pair
//! only, from both ends so the pair's β stays one shared term of V1; every other pair,
//! and every obstacle, gets the push alone. (4.168) puts obstacles in the same β, whose
//! pull would draw a vehicle towards an obstacle at the edge of its range.
//!
//! α̇_v = −k1 Ω̇ + p̈_d is exact: Ω̇ = v − ṗ_d + Σ_j (β″ α̇_ij p_ij + β′ v_ij) +
//! Σ_o (β″ α̇_io p_io + β′ J_o v), with α̇_ij = p_ijᵀ v_ij, α̇_io = p_ioᵀ v and J_o =
//! ∂p_io/∂p, the analytic Jacobian of the distance vector to a cylinder.

use nalgebra::{Matrix3, Vector3};
use swarm_schemas::Scenario;
use swarm_schemas::scenario::{C5Gains, Cylinder, Role};
use swarm_schemas::wire::{Command, Telemetry};

use super::avoidance::{PairwiseAvoidance, Potential, TwoSidedAvoidance, alpha_of_distance};
use crate::controller::Controller;
use crate::reference::{ReferencePoint, ReferenceTrajectory};
use crate::reference_follower::{FollowerTrajectory, LeaderContact};
use crate::sensing::Perception;

const MEASURED_VELOCITY: &str = "c5 runs with velocity sensing (measures_linear_velocity)";

/// Where a vehicle's reference comes from.
#[derive(Debug, Clone)]
enum Reference {
    Leader(ReferenceTrajectory),
    Follower(FollowerTrajectory),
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

/// Controller 5 of one vehicle.
#[derive(Debug, Clone)]
pub struct FormationC5 {
    id: u32,
    gains: C5Gains,
    mass: f64,
    reference: Reference,
    /// β of (4.169) between vehicles, pull as fixed in `TwoSidedAvoidance`.
    pairs: TwoSidedAvoidance,
    /// The vehicles this one is pulled towards: its leader, or a leader's followers.
    pull_partners: Vec<u32>,
    /// The known obstacle map; each is measured only while its surface is in range.
    obstacles: Vec<Cylinder>,
    sensing_m: f64,
    telemetry: Telemetry,
    /// An obstacle surface was measured at or inside zero distance at the last step.
    pub touched_obstacle: bool,
}

impl FormationC5 {
    /// Controller 5 for vehicle `id` of a validated c5 `scenario` on point-mass vehicles.
    pub fn new(scenario: &Scenario, id: u32, gains: C5Gains, mass: f64) -> Self {
        let index = id as usize;
        let groups = &scenario.fleet.groups;
        let (group, role) = scenario
            .role(index)
            .expect("validation: every vehicle in a group");
        let reference = match role {
            Role::Leader => Reference::Leader(ReferenceTrajectory::for_vehicle(
                &scenario.reference,
                group,
                groups.len(),
            )),
            Role::Follower(_) => Reference::Follower(
                FollowerTrajectory::for_vehicle(scenario, index)
                    .expect("validation: followers have a formation"),
            ),
        };
        let pull_partners = match role {
            Role::Leader => groups[group].followers.iter().map(|&f| f as u32).collect(),
            Role::Follower(_) => vec![groups[group].leader as u32],
        };
        FormationC5 {
            id,
            gains,
            mass,
            reference,
            pull_partners,
            pairs: TwoSidedAvoidance::new(
                scenario.avoidance.safety_radius_m,
                scenario.sensing.radius_m,
                gains.delta_m2,
                gains.avoidance_gain,
            ),
            obstacles: scenario.cylinders(),
            sensing_m: scenario.sensing.radius_m,
            telemetry: Telemetry {
                id,
                ..Telemetry::default()
            },
            touched_obstacle: false,
        }
    }

    /// The follower's contact with its leader at the last step; `None` for a leader.
    pub fn leader_contact(&self) -> Option<LeaderContact> {
        match &self.reference {
            Reference::Leader(_) => None,
            Reference::Follower(f) => Some(f.contact()),
        }
    }

    /// β between this vehicle and `other`: two-sided for a leader–follower link unless
    /// the gains switch the pull off, the push alone otherwise (module doc).
    fn pair_potential(&self, other: u32, alpha: f64) -> Potential {
        if self.gains.pull && self.pull_partners.contains(&other) {
            self.pairs.potential(alpha)
        } else {
            self.push(alpha)
        }
    }

    /// k_β (1 − h(α, α^S, α^S + δ))/α: the push of (4.169) alone, which is all an
    /// obstacle gets (module doc).
    fn push(&self, alpha: f64) -> Potential {
        let p = PairwiseAvoidance {
            a: self.pairs.safety,
            b: self.pairs.safety + self.pairs.delta,
        }
        .potential(alpha);
        let k = self.pairs.gain;
        Potential {
            value: k * p.value,
            d1: k * p.d1,
            d2: k * p.d2,
        }
    }
}

impl Controller for FormationC5 {
    fn step(&mut self, perception: &Perception) -> Command {
        let (k1, k2) = (self.gains.k1, self.gains.k2);
        let t = perception.time_s;
        let r: ReferencePoint = match &mut self.reference {
            Reference::Leader(l) => l.at(t),
            Reference::Follower(f) => {
                f.update(perception);
                f.at(t)
            }
        };
        let own = &perception.own;
        let v = own.velocity.expect(MEASURED_VELOCITY);
        // A = Σ β′ p, Ȧ, as in (4.176)/(4.184).
        let (mut a, mut a_rate) = (Vector3::zeros(), Vector3::zeros());
        for n in &perception.neighbours {
            let v_ij = n.relative_velocity.expect(MEASURED_VELOCITY);
            let beta = self.pair_potential(n.id, 0.5 * n.relative_position.norm_squared());
            a += beta.d1 * n.relative_position;
            a_rate +=
                beta.d2 * n.relative_position.dot(&v_ij) * n.relative_position + beta.d1 * v_ij;
        }
        self.touched_obstacle = false;
        let sensing_alpha = alpha_of_distance(self.sensing_m);
        for c in &self.obstacles {
            match obstacle_offset(c, &own.position) {
                Some((p_io, jacobian)) => {
                    let alpha = 0.5 * p_io.norm_squared();
                    if alpha > sensing_alpha {
                        continue;
                    }
                    let beta = self.push(alpha);
                    a += beta.d1 * p_io;
                    a_rate += beta.d2 * p_io.dot(&v) * p_io + beta.d1 * (jacobian * v);
                }
                None => self.touched_obstacle = true,
            }
        }
        let p_e = own.position - r.position; // (4.171)
        let omega = p_e + a; // (4.176), (4.184)
        let alpha_v = -k1 * omega + r.velocity; // (4.177), (4.185)
        let v_e = v - alpha_v; // (4.171)
        let omega_rate = v - r.velocity + a_rate;
        let alpha_v_rate = -k1 * omega_rate + r.acceleration;
        let force = -k2 * v_e + alpha_v_rate - omega; // (4.180), (4.188)

        self.telemetry = Telemetry {
            tick: perception.tick,
            position_error: p_e.into(),
            velocity_error: v_e.into(),
            demanded_force: force.into(),
            force: force.into(),
            avoidance: a.into(),
            velocity_estimate: v.into(),
            neighbours: perception.neighbours.len() as u32,
            id: self.id,
            ..Telemetry::default()
        };
        // The thesis's F is an acceleration (4.164); the wire carries newtons.
        Command::force(self.id, perception.tick, (self.mass * force).into())
    }

    fn telemetry(&self) -> Telemetry {
        self.telemetry
    }
}

#[cfg(test)]
mod tests {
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
}
