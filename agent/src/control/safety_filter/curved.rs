//! The exact projection from a guessed active set that holds curved sets — the
//! delay-aware barrier's cones (module `reachable`), the tilt cone, balls — for the cases
//! where Dykstra's iteration stalls between them.
//!
//! Where two of the delay-aware cones are active, the projection lies on the curve where
//! their surfaces meet, and Dykstra, alternating between two curved sets that meet at a
//! shallow angle, creeps along it for hundreds of cycles (docs/performance.md). Module `active_set` solves active sets of half-spaces and a
//! ball in closed form; with cones there is no closed form, but Newton's method on the
//! Karush–Kuhn–Tucker conditions, started from Dykstra's iterate, converges in a few steps.
//!
//! # The conditions
//! Write every set as {x : c(x) ≤ 0} with c its `violation`, convex and smooth away from
//! a cone's axis and a ball's centre:
//!
//! - half-space nᵀx ≤ o: c = nᵀx − o, ∇c = n, ∇²c = 0;
//! - ball ‖x − m‖ ≤ R: c = ‖x − m‖ − R, ∇c = u = (x − m)/‖x − m‖, ∇²c = (I − uuᵀ)/‖x − m‖;
//! - tilt cone, f = apex − x: c = ‖f_xy‖ − f_z tan θ, ∇c = (−u_x, −u_y, tan θ) with
//!   u = f_xy/‖f_xy‖, ∇²c = (I₂ − uuᵀ)/‖f_xy‖ in the horizontal block (f and x differ in
//!   sign, which the second derivative does not see);
//! - the delay-aware cone, x⊥ = x − q̂(q̂ᵀx), e = x⊥/‖x⊥‖: c = o − cos φ q̂ᵀx + sin φ ‖x⊥‖,
//!   ∇c = −cos φ q̂ + sin φ e, ∇²c = sin φ (I − q̂q̂ᵀ − eeᵀ)/‖x⊥‖.
//!
//! x is the projection of x₀ onto the intersection with active set S if
//! x − x₀ + Σ_{i∈S} λ_i ∇c_i(x) = 0 and c_i(x) = 0 for i ∈ S, λ ≥ 0, and x meets every set.
//! Newton's step for the 3 + |S| equations solves
//!
//!   [ I + Σ λ_i ∇²c_i   Jᵀ ] [Δx]     [ x − x₀ + Jᵀλ ]
//!   [ J                 0  ] [Δλ] = − [ c(x)         ],   J = the rows ∇c_iᵀ,
//!
//! from Dykstra's iterate, with λ_i = ‖p_i‖/‖∇c_i‖ from its increments p_i (at the
//! projection each increment is λ_i ∇c_i). The point is kept only when the equations hold
//! to the filter's tolerance, the multipliers are ≥ 0 and every set is met: then it is
//! the projection, whatever the guess was, and a wrong guess is refused.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::Set;
use super::active_set::{ACTIVE, MAX_GUESSED, MULTIPLIER};

/// Newton steps per guess: from Dykstra's iterate a few suffice; more means the guess or
/// the start is wrong.
const STEPS: usize = 12;

/// Below this (relative) a cone's radial part or a ball's offset is taken as zero: the
/// set is not smooth there and the guess is refused.
const SINGULAR: f64 = 1e-9;

/// The projection of `x0` onto the intersection of `sets`, from Dykstra's iterate `x`
/// and `increments` (one per set): the first subset of at most three of the sets the
/// increments mark whose Newton solution meets the conditions of the module doc to
/// `tolerance`; `None` if none does.
pub(super) fn exact_projection(
    sets: &[Set],
    increments: &[Vector3<f64>],
    x0: &Vector3<f64>,
    x: &Vector3<f64>,
    tolerance: f64,
) -> Option<Vector3<f64>> {
    let threshold = ACTIVE * (1.0 + x0.norm());
    let mut marked = [(0, 0.0); MAX_GUESSED];
    let mut count = 0;
    for (i, p) in increments.iter().enumerate() {
        let length = p.norm();
        if length > threshold {
            if count == MAX_GUESSED {
                return None;
            }
            let gradient = local(&sets[i], x)?.1.norm();
            marked[count] = (i, length / gradient);
            count += 1;
        }
    }
    let marked = &marked[..count];
    let floor = -MULTIPLIER * (1.0 + x0.norm());
    let solve = |guess: &[(usize, f64)]| {
        let y = newton(sets, guess, x0, x, tolerance, floor)?;
        sets.iter()
            .all(|s| s.violation(&y) <= tolerance)
            .then_some(y)
    };
    // The whole guess first (the usual answer), then its subsets, smaller first.
    if (1..=3).contains(&count)
        && let Some(y) = solve(marked)
    {
        return Some(y);
    }
    for size in 1..=count.min(3) {
        if size == count {
            break;
        }
        let mut found = None;
        for_each_subset(count, size, &mut |indices| {
            if found.is_none() {
                let mut guess = [(0, 0.0); 3];
                for (g, &i) in guess.iter_mut().zip(indices) {
                    *g = marked[i];
                }
                found = solve(&guess[..size]);
            }
        });
        if found.is_some() {
            return found;
        }
    }
    None
}

/// Calls `f` with every increasing sequence of `size` ≤ 3 indices below `n`.
fn for_each_subset(n: usize, size: usize, f: &mut impl FnMut(&[usize])) {
    let mut indices = [0; 3];
    fn go(
        n: usize,
        size: usize,
        at: usize,
        from: usize,
        idx: &mut [usize; 3],
        f: &mut impl FnMut(&[usize]),
    ) {
        if at == size {
            return f(&idx[..size]);
        }
        for i in from..n {
            idx[at] = i;
            go(n, size, at + 1, i + 1, idx, f);
        }
    }
    go(n, size, 0, 0, &mut indices, f);
}

/// The KKT point with the sets of `guess` (index, starting multiplier) active, by
/// Newton's method from `start`; `None` if it does not converge to `tolerance`, meets a
/// set where it is not smooth, or ends with a negative multiplier.
fn newton(
    sets: &[Set],
    guess: &[(usize, f64)],
    x0: &Vector3<f64>,
    start: &Vector3<f64>,
    tolerance: f64,
    floor: f64,
) -> Option<Vector3<f64>> {
    let k = guess.len();
    let mut x = *start;
    let mut lambda = [0.0; 3];
    for (l, g) in lambda.iter_mut().zip(guess) {
        *l = g.1;
    }
    for _ in 0..=STEPS {
        // The system of the module doc, padded to six unknowns: an unused multiplier's
        // row says Δλ = 0.
        let mut system = SMatrix::<f64, 6, 6>::identity();
        let mut residual = SVector::<f64, 6>::zeros();
        let mut stationarity = x - x0;
        let mut curvature = Matrix3::identity();
        let mut worst = 0.0_f64;
        for (row, &(set, _)) in guess.iter().enumerate() {
            let (c, gradient, hessian) = local(&sets[set], &x)?;
            stationarity += gradient * lambda[row];
            curvature += hessian * lambda[row];
            system
                .fixed_view_mut::<3, 1>(0, 3 + row)
                .copy_from(&gradient);
            system
                .fixed_view_mut::<1, 3>(3 + row, 0)
                .copy_from(&gradient.transpose());
            system[(3 + row, 3 + row)] = 0.0;
            residual[3 + row] = c;
            worst = worst.max(c.abs());
        }
        if stationarity.norm() <= tolerance && worst <= tolerance {
            return lambda[..k].iter().all(|l| *l >= floor).then_some(x);
        }
        system.fixed_view_mut::<3, 3>(0, 0).copy_from(&curvature);
        residual.fixed_rows_mut::<3>(0).copy_from(&stationarity);
        let step = system.lu().solve(&-residual)?;
        x += step.fixed_rows::<3>(0);
        for (row, l) in lambda[..k].iter_mut().enumerate() {
            *l += step[3 + row];
        }
    }
    None
}

/// c(x), ∇c(x) and ∇²c(x) of `set` (module doc); `None` where it is not smooth.
fn local(set: &Set, x: &Vector3<f64>) -> Option<(f64, Vector3<f64>, Matrix3<f64>)> {
    let c = set.violation(x);
    let scale = 1.0 + x.norm();
    match *set {
        Set::HalfSpace(h) => Some((c, h.normal, Matrix3::zeros())),
        Set::Ball { centre, .. } => {
            let offset = x - centre;
            let norm = offset.norm();
            (norm > SINGULAR * scale).then(|| {
                let u = offset / norm;
                (c, u, (Matrix3::identity() - u * u.transpose()) / norm)
            })
        }
        Set::Cone { apex, tan } => {
            let f = apex - x;
            let r = f.xy().norm();
            (r > SINGULAR * scale).then(|| {
                let u = f.xy() / r;
                let mut hessian = Matrix3::zeros();
                hessian
                    .fixed_view_mut::<2, 2>(0, 0)
                    .copy_from(&((nalgebra::Matrix2::identity() - u * u.transpose()) / r));
                (c, Vector3::new(-u.x, -u.y, tan), hessian)
            })
        }
        Set::Cap(cap) => {
            let across = x - cap.axis * cap.axis.dot(x);
            let r = across.norm();
            (r > SINGULAR * scale).then(|| {
                let e = across / r;
                let gradient = -cap.axis * cap.cos + e * cap.sin;
                let hessian =
                    (Matrix3::identity() - cap.axis * cap.axis.transpose() - e * e.transpose())
                        * (cap.sin / r);
                (c, gradient, hessian)
            })
        }
    }
}

#[cfg(test)]
mod tests;
