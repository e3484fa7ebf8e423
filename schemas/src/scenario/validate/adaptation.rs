//! `[controller.adaptation]`: rates and bounds in range, and projection bounds (2.19) on the right
//! side of the nominal and the true parameters at every instant.

use super::{Checker, Range};
use crate::scenario::{C3Adaptation, Ch3Adaptation, Scenario, Variation, VehicleModel};

/// Every adaptation rate but the inertia ones; 0 freezes the estimate.
const RATE: Range = Range::new(0.0, 1e3, "");
/// Controller 3's `inverse_inertia_rate` (1/J is of order 50).
const INVERSE_INERTIA_RATE: Range = Range::new(0.0, 1e8, "");
/// The §3.2 tracker's `inertia_rate`.
const INERTIA_RATE: Range = Range::new(0.0, 1.0, "");
/// Projection bounds on the mass: room above the fleet's heaviest under a varying truth.
const BOUND_MASS_KG: Range = Range::new(1e-3, 1e4, "kg");
/// Projection bounds on each principal moment.
const BOUND_INERTIA_KG_M2: Range = Range::new(1e-7, 1e4, "kg m²");
/// `max_velocity_disturbance_m_s2`.
const BOUND_VELOCITY_DISTURBANCE_M_S2: Range = Range::new(1e-3, 1e3, "m/s²");
/// `max_angular_disturbance_rad_s2`.
const BOUND_ANGULAR_DISTURBANCE_RAD_S2: Range = Range::new(1e-3, 1e4, "rad/s²");

/// Controller 3's adaptation (also Controller 4's).
pub(super) fn check_c3_adaptation(c: &mut Checker, s: &Scenario, a: &C3Adaptation) {
    check_adaptation_rates(
        c,
        [
            ("inverse_mass_rate", a.inverse_mass_rate, RATE),
            (
                "velocity_disturbance_rate",
                a.velocity_disturbance_rate,
                RATE,
            ),
            (
                "inverse_inertia_rate",
                a.inverse_inertia_rate,
                INVERSE_INERTIA_RATE,
            ),
            ("gyroscopic_rate", a.gyroscopic_rate, RATE),
            ("angular_disturbance_rate", a.angular_disturbance_rate, RATE),
        ],
    );
    check_projection_bounds(c, s, Bound::Upper, a.max_mass_kg, &a.max_inertia_kg_m2);
    match (a.min_mass_kg, &a.min_inertia_kg_m2) {
        (Some(mass), Some(inertia)) => {
            check_projection_bounds(c, s, Bound::Lower, mass, inertia);
        }
        (None, None) => {}
        _ => c.fail(
            "controller.adaptation",
            "min_mass_kg and min_inertia_kg_m2 come together (the two-sided projection of 1/m̂ and 1/Ĵ)",
        ),
    }
    let truth = s.truth.clone().unwrap_or_default();
    for (name, bound, range, signals, noise) in [
        (
            "max_velocity_disturbance_m_s2",
            a.max_velocity_disturbance_m_s2,
            BOUND_VELOCITY_DISTURBANCE_M_S2,
            &truth.velocity_disturbance,
            truth.noise.as_ref().map(|n| n.velocity),
        ),
        (
            "max_angular_disturbance_rad_s2",
            a.max_angular_disturbance_rad_s2,
            BOUND_ANGULAR_DISTURBANCE_RAD_S2,
            &truth.angular_disturbance,
            truth.noise.as_ref().map(|n| n.angular),
        ),
    ] {
        let Some(bound) = bound else { continue };
        let key = format!("controller.adaptation.{name}");
        if !c.range(&key, bound, range) {
            continue;
        }
        let peak = (0..3)
            .map(|k| {
                let sg = &signals[k];
                let drift = (sg.rate * s.timing.duration_s).abs();
                let ripple: f64 = sg.sines.iter().map(|w| w.amplitude.abs()).sum();
                sg.offset.abs() + drift + ripple + noise.map_or(0.0, |n| n[k].abs())
            })
            .fold(0.0, f64::max);
        if bound < peak {
            c.fail(
                key,
                format!("must be at least the largest true disturbance ({peak:.6}), got {bound}: the projection would cut off the truth"),
            );
        }
    }
}

/// The §3.2 tracker's adaptation: bounds below the smallest mass and moments.
pub(super) fn check_ch3_adaptation(c: &mut Checker, s: &Scenario, a: &Ch3Adaptation) {
    check_adaptation_rates(
        c,
        [
            ("mass_rate", a.mass_rate, RATE),
            (
                "velocity_disturbance_rate",
                a.velocity_disturbance_rate,
                RATE,
            ),
            ("inertia_rate", a.inertia_rate, INERTIA_RATE),
            ("gyroscopic_rate", a.gyroscopic_rate, RATE),
            ("angular_disturbance_rate", a.angular_disturbance_rate, RATE),
        ],
    );
    check_projection_bounds(c, s, Bound::Lower, a.min_mass_kg, &a.min_inertia_kg_m2);
}

/// Adaptation rates, each in its range (0 freezes the estimate).
fn check_adaptation_rates<const N: usize>(c: &mut Checker, rates: [(&str, f64, Range); N]) {
    for (name, rate, range) in rates {
        c.range(&format!("controller.adaptation.{name}"), rate, range);
    }
}

/// Which side of the true parameter a projection bound lies on.
#[derive(Clone, Copy, PartialEq)]
enum Bound {
    /// Largest mass and moments (the estimate is of 1/m and 1/J).
    Upper,
    /// Smallest mass and moments (the estimate is of m and J).
    Lower,
}

/// The projection bounds of an adaptive law: in range, on the right side of the nominal
/// values (the initial estimates) and of the true ones at every instant (`[truth]`), for
/// the projection (2.19) never to cut off the truth.
fn check_projection_bounds(
    c: &mut Checker,
    s: &Scenario,
    bound: Bound,
    mass: f64,
    inertia: &[f64; 3],
) {
    let VehicleModel::Quadrotor(q) = &s.fleet.model else {
        return;
    };
    let (prefix, side) = match bound {
        Bound::Upper => ("max", "at least the largest"),
        Bound::Lower => ("min", "at most the smallest"),
    };
    let (mass_range, inertia_range) = match &s.truth {
        Some(t) => (scale_range(&t.mass), scale_range(&t.inertia)),
        None => ((1.0, 1.0), (1.0, 1.0)),
    };
    let mass_entry = (
        format!("{prefix}_mass_kg"),
        mass,
        BOUND_MASS_KG,
        q.mass_kg,
        mass_range,
    );
    let inertia_entries = (0..3).map(|k| {
        (
            format!("{prefix}_inertia_kg_m2.{k}"),
            inertia[k],
            BOUND_INERTIA_KG_M2,
            q.inertia_kg_m2[k],
            inertia_range,
        )
    });
    for (name, value, range, nominal, (low, high)) in
        std::iter::once(mass_entry).chain(inertia_entries)
    {
        let key = format!("controller.adaptation.{name}");
        if !c.range(&key, value, range) {
            continue;
        }
        let (extreme, ok) = match bound {
            Bound::Upper => (nominal * high.max(1.0), value >= nominal * high.max(1.0)),
            Bound::Lower => (nominal * low.min(1.0), value <= nominal * low.min(1.0)),
        };
        if !ok {
            c.fail(
                key,
                format!("must be {side} value of the parameter, nominal or true ({extreme:.6}), got {value}: the projection (2.19) would cut off the truth"),
            );
        }
    }
}

/// Smallest and largest value a [`Variation`]'s scale takes over all t.
fn scale_range(v: &Variation) -> (f64, f64) {
    let a = v.relative_amplitude.abs();
    let (wave_low, wave_high) = if v.frequency_rad_s == 0.0 {
        let at = 1.0 + v.relative_amplitude * v.phase_rad.sin();
        (at, at)
    } else {
        (1.0 - a, 1.0 + a)
    };
    match v.step_at_s {
        Some(_) => {
            let f = v.step_factor;
            (wave_low * f.min(1.0), wave_high * f.max(1.0))
        }
        None => (wave_low, wave_high),
    }
}

#[cfg(test)]
mod tests;
