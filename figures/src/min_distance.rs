//! `min_distance.png`: the distance of the closest pair of vehicles over time (from
//! `/safety`: at 50 Hz and every frame with a new collision by default, at every tick
//! with `--full-rate`), against the safety radius, with the run's closest approach
//! marked (the summary's, measured at every frame, when there is one).

use swarm_schemas::summary::Summary;

use super::legend::{Entry, Marker, Stroke};
use super::palette::{ALARM, vehicle};
use super::series::{Points, Run};
use super::time_chart::{Limit, Line, Mark, Panel, TimeFigure};

pub const FILE: &str = "min_distance.png";

/// Collisions marked at most; the summary counts them all.
const MARKED_COLLISIONS: usize = 5;

/// The figure, or `None` for a single vehicle (no pair to measure).
pub fn figure(run: &Run, summary: Option<&Summary>) -> Option<TimeFigure> {
    let safety = &run.recording.safety;
    let points: Points = safety
        .iter()
        .filter_map(|s| Some((run.time_s(s.tick), s.min_distance_m?)))
        .collect();
    if points.is_empty() {
        return None;
    }
    // The closest approach as the summary states it (the page shows the same numbers),
    // else as the measurements give it.
    let stated = summary.and_then(|s| {
        Some((
            s.min_distance_time_s?,
            s.min_inter_agent_distance_m?,
            s.min_distance_pair?,
        ))
    });
    let measured = || {
        safety
            .iter()
            .filter_map(|s| Some((run.time_s(s.tick), s.min_distance_m?, s.pair?)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    };
    let closest = stated.or_else(measured);
    let mut marks: Vec<Mark> = closest
        .map(|(t, d, [i, j])| Mark {
            at: (t, d),
            label: format!("closest: {d:.3} m, vehicles {i} and {j}, t = {t:.2} s"),
            colour: vehicle(0, 1),
        })
        .into_iter()
        .collect();
    marks.extend(
        safety
            .iter()
            .filter(|s| s.new_collisions > 0)
            .take(MARKED_COLLISIONS)
            .filter_map(|s| {
                Some(Mark {
                    at: (run.time_s(s.tick), s.min_distance_m?),
                    label: "collision".to_owned(),
                    colour: ALARM,
                })
            }),
    );
    let radius = run.recording.run.scenario.avoidance.safety_radius_m;
    let colour = vehicle(0, 1);
    let panel = Panel {
        limit: Some(Limit {
            value: radius,
            label: format!("safety radius {radius} m"),
        }),
        marks,
        ..Panel::new(
            "distance of the closest pair (m)",
            vec![Line::solid(colour, points)],
        )
        .starting_at_zero()
    };
    Some(TimeFigure {
        title: format!(
            "{}: minimum inter-agent distance",
            run.recording.run.scenario.name
        ),
        panels: vec![panel],
        legend: vec![
            Entry::line("closest pair", colour, Stroke::Solid),
            Entry::line("safety radius", ALARM, Stroke::Dashed),
            Entry::mark("closest approach", colour, Marker::Dot),
        ],
        time_s: run.time_range_s(),
    })
}
