//! `position_error.png`: each vehicle's distance from its reference point over time, the
//! norm of the telemetry's p_e = p − p_d (what the thesis's error plots show per axis).

use nalgebra::Vector3;

use super::legend;
use super::series::Run;
use super::time_chart::{Panel, TimeFigure, vehicle_lines};

pub const FILE: &str = "position_error.png";

pub fn figure(run: &Run) -> TimeFigure {
    let lines = run.telemetry(|t| Vector3::from(t.position_error).norm());
    TimeFigure {
        title: format!(
            "{}: position error of each vehicle",
            run.recording.run.scenario.name
        ),
        panels: vec![
            Panel::new("position error ‖p − pd‖ (m)", vehicle_lines(lines)).starting_at_zero(),
        ],
        legend: legend::vehicles(&run.recording.run.scenario),
        time_s: run.time_range_s(),
    }
}
