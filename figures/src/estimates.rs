//! `velocity_estimate.png`, `velocity_disturbance.png`, `angular_disturbance.png`: what a
//! controller's observers or adaptive laws estimate (Controllers 2 to 4) against the
//! truth, per axis, and the norm of the estimation error, the quantity the thesis claims
//! converges (C2) or stays bounded (C3, C4).

use nalgebra::Vector3;
use swarm_schemas::wire::{Telemetry, VehicleState, VehicleTruth};

use super::legend::{self, Entry, Stroke};
use super::palette::{self, NEUTRAL};
use super::series::Run;
use super::time_chart::{Line, Panel, TimeFigure, vehicle_lines};

/// A three-axis quantity a controller estimates.
pub struct Estimate {
    pub file: &'static str,
    /// What it is, for the title: `velocity`.
    pub name: &'static str,
    /// Where the truth comes from, for the caption.
    pub truth_from: &'static str,
    unit: &'static str,
    axes: [&'static str; 3],
    estimate: fn(&Telemetry) -> [f64; 3],
    truth: TruthOf,
}

/// The truth at a sample's tick from the vehicle's state and the world's truth there, and
/// whether the run recorded any truth; `None` where it is unknown.
type TruthOf = fn(Option<&VehicleState>, Option<&VehicleTruth>, bool) -> Option<[f64; 3]>;

const EARTH_AXES: [&str; 3] = ["north", "east", "down"];

/// Every estimate a report may show.
pub const ESTIMATES: [Estimate; 3] = [
    Estimate {
        file: "velocity_estimate.png",
        name: "velocity estimate",
        truth_from: "the vehicle's velocity in /frame",
        unit: "m/s",
        axes: EARTH_AXES,
        estimate: |t| t.velocity_estimate,
        truth: |state, _, _| state.map(|s| s.velocity),
    },
    Estimate {
        file: "velocity_disturbance.png",
        name: "estimate of the velocity disturbance dv",
        truth_from: "/truth (zero in a run without a [truth] table)",
        unit: "m/s²",
        axes: EARTH_AXES,
        estimate: |t| t.velocity_disturbance_estimate,
        truth: |_, truth, recorded| disturbance(truth, recorded, |t| t.velocity_disturbance),
    },
    Estimate {
        file: "angular_disturbance.png",
        name: "estimate of the angular disturbance dω",
        truth_from: "/truth (zero in a run without a [truth] table)",
        unit: "rad/s²",
        axes: ["body x", "body y", "body z"],
        estimate: |t| t.angular_disturbance_estimate,
        truth: |_, truth, recorded| disturbance(truth, recorded, |t| t.angular_disturbance),
    },
];

/// A disturbance's truth: the world's, or zero in a run that records none (no `[truth]`
/// table, so no disturbance acts).
fn disturbance(
    truth: Option<&VehicleTruth>,
    recorded: bool,
    field: fn(&VehicleTruth) -> [f64; 3],
) -> Option<[f64; 3]> {
    match truth {
        Some(t) => Some(field(t)),
        None if !recorded => Some([0.0; 3]),
        None => None,
    }
}

impl Estimate {
    /// Whether the run's controller estimates it (its telemetry field is not all zero).
    pub fn present(&self, run: &Run) -> bool {
        let estimate = self.estimate;
        (0..3).any(|k| run.has(|t| estimate(t)[k]))
    }

    pub fn figure(&self, run: &Run) -> TimeFigure {
        let recorded = !run.recording.truth.is_empty();
        let count = run.vehicles();
        let (estimate, truth) = (self.estimate, self.truth);
        let mut panels: Vec<Panel> = (0..3)
            .map(|k| {
                let estimates = run.telemetry(|t| estimate(t)[k]);
                let truths = run.telemetry_against(|_, s, w| Some(truth(s, w, recorded)?[k]));
                let mut lines = vehicle_lines(estimates);
                // The truth over the estimates, thin and darker, so that both stay
                // visible where they agree.
                lines.extend(truths.into_iter().enumerate().map(|(i, points)| Line {
                    width: 1,
                    ..Line::dashed(palette::truth(i, count), points)
                }));
                Panel::new(format!("{} ({})", self.axes[k], self.unit), lines)
            })
            .collect();
        let errors = run.telemetry_against(|t, s, w| {
            let truth = Vector3::from(truth(s, w, recorded)?);
            Some((Vector3::from(estimate(t)) - truth).norm())
        });
        panels.push(
            Panel::new(
                format!("‖estimate − truth‖ ({})", self.unit),
                vehicle_lines(errors),
            )
            .starting_at_zero(),
        );
        let mut entries = vec![
            Entry::line("estimate (solid)", NEUTRAL, Stroke::Solid),
            Entry::line("truth (dashed)", NEUTRAL, Stroke::Dashed),
        ];
        entries.extend(legend::vehicles(&run.recording.run.scenario));
        TimeFigure {
            title: format!(
                "{}: {} against the truth",
                run.recording.run.scenario.name, self.name
            ),
            panels,
            legend: entries,
            time_s: run.time_range_s(),
        }
    }
}
