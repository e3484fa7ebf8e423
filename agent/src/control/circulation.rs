//! Circulation round obstacles (`avoidance.two_sided.obstacle_circulation` = κ): a term
//! C_o of Ω, beside the push β′_o p_io of (4.176)/(4.184), that turns the push by 90°
//! about the vertical, towards the side of the obstacle the vehicle's reference lies on.
//! Not in the thesis; κ = 0 is its law, and then this module is not called.
//!
//! Why. With the push alone, V1 of (4.173) has critical points where the reference lies
//! behind a cylinder: p_e = −β′_o p_io, the pull of the reference and the push in line. In
//! front of a single cylinder that point is a saddle the vehicle leaves only as fast as
//! its sideways offset grows; among several it can be a minimum (a vehicle wedged between
//! three cylinders while its reference turns away). C_o is non-zero there, so it is no
//! longer an equilibrium of the loop.
//!
//! The term. With u = (p − c)_h and w = (p_d − c)_h the horizontal bearings of the
//! vehicle and of its reference from the cylinder's axis c, θ ∈ (−π, π] the angle from u
//! to w (positive from north towards east), and e_z × x = (−x_e, x_n, 0):
//!   C_o = κ f(θ) β′_o (e_z × p_io),   f(θ) = sgn θ · sin²(θ/2) = sgn θ (1 − cos θ)/2.
//! Since β′_o < 0, −k1 C_o in α_v moves the vehicle round the axis in the sense of θ: the
//! side its reference lies on. f is the sense with a weight: 1 with the reference straight
//! behind the cylinder (|θ| = π), vanishing as θ² where the reference is at the vehicle's
//! own bearing (θ = 0, a reference inside the push zone, whose equilibrium p_e = −β′ p_io
//! it leaves in place instead of circling it with a sign that flips across θ = 0).
//!
//! No chatter. f is continuous, with f′ = |sin θ|/2, except at |θ| = π, where the sense
//! flips. That line repels: moving in the sense of θ turns u towards w, so |θ| decreases
//! from π and the sense it chose holds until the vehicle reaches its reference's bearing
//! (θ → 0, f → 0). The sense flips only when the reference itself crosses the far side,
//! with a step in C_o of at most 2κ‖β′ p_io‖ (which Ċ below omits).
//!
//! What it does to the Lyapunov argument. C_o ⟂ p_io (e_z × x ⟂ x), and p_io is the
//! direction of ∇_p β_o = β′_o p_io: C_o does no work on its obstacle's potential. The
//! rate at which the vehicle climbs that barrier, β̇_o = β′_o p_ioᵀ v with
//! v = v_e − k1(p_e + A + C) + ṗ_d, has no C_o in it: the circulation moves the vehicle
//! along the level sets of its distance to the obstacle, and the barrier keeps it off the
//! surface as without it. With C in Ω̃ = p_e + A + C throughout (α_v = −k1 Ω̃ + ṗ_d,
//! F = −k2 v_e + α̇_v − Ω̃), V2 of (4.178) (module `formation_c5`) has
//!   V̇2 = −Σ(k1‖Ω‖² + k2‖v_e‖²) + Σ Aᵀṗ_d − Σ (k1 Ω + v_e)ᵀ C,
//! and in k1 Ωᵀ C_o the obstacle's own push drops out: what is left is the work
//! C_o does on the tracking error p_e (trading it for a way round: the point of the term),
//! on the other pushes whose zones overlap o's, and on v_e. It is bounded by
//! ‖C_o‖ ≤ κ ‖β′_o p_io‖, at most κ times the push, and it vanishes, with Ċ_o, wherever
//! the vehicle is outside o's push zone (α_io ≥ α^S + δ, where β′_o = β″_o = 0). Outside
//! every obstacle's zone the loop is the thesis's, and so is its convergence: the term
//! adds no equilibrium and leaves no error there.
//!
//! Its rate is exact, like the rest of Ȧ: with ẋ = e_z × (J_o v) and
//! θ̇ = (w × ẇ)/‖w‖² − (u × u̇)/‖u‖² (u̇ = v_h, ẇ = ṗ_d,h, × the vertical component),
//!   Ċ_o = κ [f′ θ̇ β′ x + f (β″ α̇_io x + β′ ẋ)],  x = e_z × p_io.

use nalgebra::Vector3;
use swarm_schemas::scenario::Cylinder;

/// C_o and Ċ_o of one vehicle and one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circulation {
    pub term: Vector3<f64>,
    pub rate: Vector3<f64>,
}

/// Where the vehicle and its reference are, for the bearings u, w and their rates.
#[derive(Debug, Clone, Copy)]
pub struct Bearings<'a> {
    pub position: &'a Vector3<f64>,
    pub velocity: &'a Vector3<f64>,
    pub reference: &'a Vector3<f64>,
    pub reference_velocity: &'a Vector3<f64>,
}

/// The circulation of weight `gain` (κ) round cylinder `c`, whose push is β′ p_io with
/// `(β′, (β′)˙)` = `push` ((β′)˙ = β″ α̇_io for the thesis's β; module `obstacle_yield`
/// for the yielding one) and `p_io_rate` = J_o v.
pub fn circulation(
    gain: f64,
    c: &Cylinder,
    push: (f64, f64),
    p_io: &Vector3<f64>,
    p_io_rate: &Vector3<f64>,
    at: &Bearings<'_>,
) -> Circulation {
    let (f, f_rate) = sense(c, at);
    let (d1, d1_rate) = push;
    let x = turn(p_io);
    let x_rate = turn(p_io_rate);
    Circulation {
        term: gain * f * d1 * x,
        rate: gain * (f_rate * d1 * x + f * (d1_rate * x + d1 * x_rate)),
    }
}

/// e_z × x: x turned by 90° about the vertical (north towards east), its vertical part
/// dropped.
fn turn(x: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(-x.y, x.x, 0.0)
}

/// f(θ) and ḟ = f′(θ) θ̇ (module doc); 0 when either bearing is undefined (the vehicle or
/// its reference on the axis, where the push is vertical or the reference inside the
/// cylinder).
fn sense(c: &Cylinder, at: &Bearings<'_>) -> (f64, f64) {
    let u = (at.position.x - c.centre_m[0], at.position.y - c.centre_m[1]);
    let w = (
        at.reference.x - c.centre_m[0],
        at.reference.y - c.centre_m[1],
    );
    let (uu, ww) = (u.0 * u.0 + u.1 * u.1, w.0 * w.0 + w.1 * w.1);
    if uu == 0.0 || ww == 0.0 {
        return (0.0, 0.0);
    }
    let norms = (uu * ww).sqrt();
    let cross = u.0 * w.1 - u.1 * w.0;
    let cos = (u.0 * w.0 + u.1 * w.1) / norms;
    // θ = 0 exactly has f = 0 either way; θ = π (cross = 0, cos = −1) takes the positive
    // sense.
    let sign = if cross < 0.0 { -1.0 } else { 1.0 };
    let f = sign * 0.5 * (1.0 - cos);
    let f_prime = 0.5 * cross.abs() / norms;
    let (v, r) = (at.velocity, at.reference_velocity);
    let theta_rate = (w.0 * r.y - w.1 * r.x) / ww - (u.0 * v.y - u.1 * v.x) / uu;
    (f, f_prime * theta_rate)
}

#[cfg(test)]
mod tests;
