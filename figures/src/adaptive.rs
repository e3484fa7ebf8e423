//! `adaptive_parameters.png`: the adaptive laws' estimates of 1/m and of diag(J)⁻¹
//! (Controllers 3 and 4) against the truth, 1 over the world's mass and principal moments
//! (time-varying with a `[truth]` table, else the scenario's vehicle model). The thesis
//! claims these stay bounded, not that they converge.

use swarm_schemas::scenario::VehicleModel;
use swarm_schemas::wire::{Telemetry, VehicleTruth};

use super::legend::{self, Entry, Stroke};
use super::palette::{self, NEUTRAL};
use super::series::Run;
use super::time_chart::{Line, Panel, TimeFigure, vehicle_lines};

pub const FILE: &str = "adaptive_parameters.png";

/// One adaptive parameter: its axis label, estimate and truth.
struct Parameter {
    label: &'static str,
    estimate: fn(&Telemetry) -> f64,
    truth: fn(&VehicleTruth) -> f64,
}

const PARAMETERS: [Parameter; 4] = [
    Parameter {
        label: "1/m (1/kg)",
        estimate: |t| t.inverse_mass_estimate,
        truth: |w| 1.0 / w.mass_kg,
    },
    Parameter {
        label: "1/Jx (1/(kg m²))",
        estimate: |t| t.inverse_inertia_estimate[0],
        truth: |w| 1.0 / w.inertia_kg_m2[0],
    },
    Parameter {
        label: "1/Jy (1/(kg m²))",
        estimate: |t| t.inverse_inertia_estimate[1],
        truth: |w| 1.0 / w.inertia_kg_m2[1],
    },
    Parameter {
        label: "1/Jz (1/(kg m²))",
        estimate: |t| t.inverse_inertia_estimate[2],
        truth: |w| 1.0 / w.inertia_kg_m2[2],
    },
];

/// The figure, or `None` when the controller adapts nothing (every estimate zero).
pub fn figure(run: &Run) -> Option<TimeFigure> {
    let scenario = &run.recording.run.scenario;
    // Without `/truth` the world flies the scenario's model unchanged.
    let model = match scenario.fleet.model {
        VehicleModel::Quadrotor(q) => VehicleTruth {
            mass_kg: q.mass_kg,
            inertia_kg_m2: q.inertia_kg_m2,
            ..VehicleTruth::default()
        },
        VehicleModel::PointMass(p) => VehicleTruth {
            mass_kg: p.mass_kg,
            ..VehicleTruth::default()
        },
    };
    let recorded = !run.recording.truth.is_empty();
    let count = run.vehicles();
    let panels: Vec<Panel> = PARAMETERS
        .iter()
        .filter(|p| run.has(p.estimate))
        .map(|p| {
            let (estimate, truth) = (p.estimate, p.truth);
            let mut lines = vehicle_lines(run.telemetry(estimate));
            let truths = run.telemetry_against(|_, _, w| match w {
                Some(w) => Some(truth(w)),
                None if !recorded => Some(truth(&model)),
                None => None,
            });
            lines.extend(truths.into_iter().enumerate().map(|(i, points)| Line {
                width: 1,
                ..Line::dashed(palette::truth(i, count), points)
            }));
            Panel::new(p.label, lines)
        })
        .collect();
    if panels.is_empty() {
        return None;
    }
    let mut entries = vec![
        Entry::line("estimate (solid)", NEUTRAL, Stroke::Solid),
        Entry::line("truth (dashed)", NEUTRAL, Stroke::Dashed),
    ];
    entries.extend(legend::vehicles(&run.recording.run.scenario));
    Some(TimeFigure {
        title: format!(
            "{}: adaptive estimates of 1/m and 1/J against the truth",
            scenario.name
        ),
        panels,
        legend: entries,
        time_s: run.time_range_s(),
    })
}
