//! `heading_error.png`: each vehicle's heading error ψ − ψd over time, wrapped to
//! (−π, π], as its telemetry reports it.

use super::legend;
use super::series::Run;
use super::time_chart::{Panel, TimeFigure, vehicle_lines};

pub const FILE: &str = "heading_error.png";

pub fn figure(run: &Run) -> TimeFigure {
    let lines = run.telemetry(|t| t.heading_error);
    TimeFigure {
        title: format!(
            "{}: heading error of each vehicle",
            run.recording.run.scenario.name
        ),
        panels: vec![Panel::new(
            "heading error ψ − ψd (rad)",
            vehicle_lines(lines),
        )],
        legend: legend::vehicles(&run.recording.run.scenario),
        time_s: run.time_range_s(),
    }
}
