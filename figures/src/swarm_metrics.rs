//! `swarm_metrics.png`: the fleet's order (velocity alignment), the algebraic
//! connectivity of its sensing graph and the mean nearest-neighbour distance over time
//! (from `/metrics`).

use super::legend::{Entry, Stroke};
use super::palette::vehicle;
use super::series::{Points, Run};
use super::time_chart::{Line, Panel, TimeFigure};

pub const FILE: &str = "swarm_metrics.png";

/// The figure, or `None` for a recording without `/metrics` or of a single vehicle.
pub fn figure(run: &Run) -> Option<TimeFigure> {
    let metrics = &run.recording.metrics;
    if metrics.is_empty() || run.vehicles() < 2 {
        return None;
    }
    let series = |value: &dyn Fn(&swarm_recorder::RecordedMetrics) -> Option<f64>| -> Points {
        metrics
            .iter()
            // A gap (NaN) where the value is not taken: the order of a hovering fleet.
            .map(|m| (run.time_s(m.tick), value(m).unwrap_or(f64::NAN)))
            .collect()
    };
    let colour = vehicle(0, 1);
    let mut panels = vec![
        Panel::new(
            "order ‖Σv‖ / Σ‖v‖ (while moving)",
            vec![Line::solid(colour, series(&|m| m.order))],
        )
        .starting_at_zero(),
    ];
    if metrics.iter().any(|m| m.algebraic_connectivity.is_some()) {
        panels.push(
            Panel::new(
                "algebraic connectivity λ₂",
                vec![Line::solid(colour, series(&|m| m.algebraic_connectivity))],
            )
            .starting_at_zero(),
        );
    }
    panels.push(
        Panel::new(
            "sensing graph components",
            vec![Line::solid(
                colour,
                series(&|m| Some(f64::from(m.components))),
            )],
        )
        .starting_at_zero(),
    );
    panels.push(
        Panel::new(
            "mean nearest-neighbour distance (m)",
            vec![Line::solid(colour, series(&|m| m.nearest_neighbour_mean_m))],
        )
        .starting_at_zero(),
    );
    Some(TimeFigure {
        title: format!("{}: swarm metrics", run.recording.run.scenario.name),
        panels,
        legend: vec![Entry::line("the fleet", colour, Stroke::Solid)],
        time_s: run.time_range_s(),
    })
}
