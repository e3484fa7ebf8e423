//! The exact projection from a guessed active set, for the cases where Dykstra's
//! iteration stalls.
//!
//! Dykstra converges to the projection but can take tens of thousands of cycles where the
//! answer is a vertex of half-spaces lying just inside the ball (a constraint that is
//! *nearly* active keeps taking its turn), or where a half-space meets the tilt cone at a
//! shallow angle. Its increments then still tell which sets are active (a set the iterate
//! was inside at its last turn has none). For a guessed active set of half-spaces with
//! normals N (rows, k ≤ 3, independent) and offsets b, optionally with one ball (centre
//! c, radius R), the point is found in closed form and accepted only if it is the
//! projection, which for a convex problem the Karush–Kuhn–Tucker conditions decide: it
//! meets every set, and x₀ − x = Nᵀλ + μ (x − c) with λ, μ ≥ 0.
//!
//! # Half-spaces only
//! The projection of z onto the affine set L = {x : N x = b} is z − Nᵀλ with
//! (N Nᵀ) λ = N z − b; for z = x₀ that λ is the KKT multiplier itself.
//!
//! # Half-spaces and the ball
//! Let p = P_L(x₀) (multiplier λ_p) and q = P_L(c) (multiplier λ_c), so c = q + Nᵀλ_c.
//! The sphere meets L in a circle about q of radius r = √(R² − ‖q − c‖²), and the point of
//! it nearest x₀ is x = q + r (p − q)/‖p − q‖ (x₀ − p is normal to L, so only p − q
//! matters within L). Splitting x₀ − x = Nᵀλ + μ (x − c) into its part within L,
//! p − x = μ (x − q), and its part normal to L gives
//!
//!   μ = (‖p − q‖ − r) / r,   λ = λ_p + μ λ_c,
//!
//! since x₀ − p = Nᵀλ_p and q − c = −Nᵀλ_c. μ ≥ 0 says p lies outside the circle.
//!
//! Active sets including the tilt cone are not solved here: where the cone has an
//! increment the step returns at once and Dykstra goes on.

use nalgebra::{SMatrix, SVector, Vector3};

use super::{HalfSpace, Set};

/// A set whose Dykstra increment is longer than this (relative to the demand) is
/// guessed active: a set the iterate was inside at its last turn has an increment of
/// exactly zero.
pub(super) const ACTIVE: f64 = 1e-12;

/// At most this many half-spaces guessed active are tried, in subsets of up to three
/// (41 subsets): more at once is a degenerate case that Dykstra is left to.
pub(super) const MAX_GUESSED: usize = 6;

/// How negative a multiplier may be and still count as ≥ 0 (relative).
pub(super) const MULTIPLIER: f64 = 1e-12;

/// The projection of `x0` onto the intersection of `sets`, if an active set of at most
/// three of the half-spaces Dykstra's `increments` (one per set) mark as active, with or
/// without the (first) ball, yields a point that meets every set to `tolerance` and the
/// KKT conditions. `None` at once when the tilt cone is marked active.
pub(super) fn exact_projection(
    sets: &[Set],
    increments: &[Vector3<f64>],
    x0: &Vector3<f64>,
    tolerance: f64,
) -> Option<Vector3<f64>> {
    let threshold = ACTIVE * (1.0 + x0.norm());
    let active = || {
        sets.iter()
            .zip(increments)
            .filter(move |(_, p)| p.norm() > threshold)
            .map(|(s, _)| s)
    };
    if active().any(|s| matches!(s, Set::Cone { .. } | Set::Cap(_))) {
        return None;
    }
    let half_spaces = || {
        active().filter_map(|s| match s {
            Set::HalfSpace(h) => Some(h),
            _ => None,
        })
    };
    if half_spaces().count() > MAX_GUESSED {
        return None;
    }
    // The ball Dykstra marks, else the first (the delay-aware barrier adds a second).
    let as_ball = |s: &Set| match *s {
        Set::Ball { centre, radius } => Some((centre, radius)),
        _ => None,
    };
    let ball = active()
        .find_map(as_ball)
        .or_else(|| sets.iter().find_map(as_ball));
    let floor = -MULTIPLIER * (1.0 + x0.norm());
    // The KKT point with `planes` active, then with the ball as well, if one meets
    // every set.
    let solve = |planes: &[&HalfSpace]| {
        let alone = match *planes {
            [] => None,
            [a] => on_planes([a], x0, floor),
            [a, b] => on_planes([a, b], x0, floor),
            [a, b, c] => on_planes([a, b, c], x0, floor),
            _ => unreachable!("at most three planes are guessed"),
        };
        let with_ball = || {
            let (centre, radius) = ball?;
            match *planes {
                [] => on_sphere([], x0, &centre, radius, floor),
                [a] => on_sphere([a], x0, &centre, radius, floor),
                [a, b] => on_sphere([a, b], x0, &centre, radius, floor),
                _ => None,
            }
        };
        let feasible = |y: &Vector3<f64>| sets.iter().all(|s| s.violation(y) <= tolerance);
        alone
            .filter(feasible)
            .or_else(|| with_ball().filter(feasible))
    };
    if let Some(y) = solve(&[]) {
        return Some(y);
    }
    for (i, a) in half_spaces().enumerate() {
        if let Some(y) = solve(&[a]) {
            return Some(y);
        }
        for (j, b) in half_spaces().enumerate().skip(i + 1) {
            if let Some(y) = solve(&[a, b]) {
                return Some(y);
            }
            for c in half_spaces().skip(j + 1) {
                if let Some(y) = solve(&[a, b, c]) {
                    return Some(y);
                }
            }
        }
    }
    None
}

/// P_L(z) and its multiplier λ for L = {x : N x = b}; `None` if the normals are dependent.
fn onto_affine<const K: usize>(
    planes: &[&HalfSpace; K],
    z: &Vector3<f64>,
) -> Option<(Vector3<f64>, SVector<f64, K>)> {
    let gram = SMatrix::<f64, K, K>::from_fn(|r, c| planes[r].normal.dot(&planes[c].normal));
    let excess = SVector::<f64, K>::from_fn(|r, _| planes[r].violation(z));
    let lambda = gram.try_inverse()? * excess;
    let step = planes
        .iter()
        .zip(lambda.iter())
        .fold(Vector3::zeros(), |sum, (h, l)| sum + h.normal * *l);
    Some((z - step, lambda))
}

/// The KKT point with exactly `planes` active.
fn on_planes<const K: usize>(
    planes: [&HalfSpace; K],
    x0: &Vector3<f64>,
    floor: f64,
) -> Option<Vector3<f64>> {
    let (x, lambda) = onto_affine(&planes, x0)?;
    lambda.iter().all(|l| *l >= floor).then_some(x)
}

/// The KKT point with `planes` and the sphere ‖x − centre‖ = radius active.
fn on_sphere<const K: usize>(
    planes: [&HalfSpace; K],
    x0: &Vector3<f64>,
    centre: &Vector3<f64>,
    radius: f64,
    floor: f64,
) -> Option<Vector3<f64>> {
    let (p, lambda_p) = onto_affine(&planes, x0)?;
    let (q, lambda_c) = onto_affine(&planes, centre)?;
    let r = (radius * radius - (q - centre).norm_squared()).sqrt();
    let within = (p - q).norm();
    if !(r > 0.0 && within > 0.0) {
        return None;
    }
    let mu = (within - r) / r;
    let lambda = lambda_p + lambda_c * mu;
    (mu >= floor && lambda.iter().all(|l| *l >= floor)).then(|| q + (p - q) * (r / within))
}

#[cfg(test)]
mod tests;
