//! The legend strip at the right of a figure: one row per vehicle (twelve and more stay
//! readable, which a legend box inside the plot does not) and per kind of line or mark.

use plotters::coord::Shift;
use plotters::prelude::*;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::Role;

use crate::plotting::{FONT, message};

/// Width of the legend strip, px.
pub const WIDTH: u32 = 190;

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    Solid,
    Dashed,
}

/// A mark drawn at one point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A hollow circle: where a vehicle started.
    Start,
    /// A cross: where a vehicle was to go.
    Goal,
    /// A filled circle: a notable point (the closest approach).
    Dot,
    /// A filled triangle: where a vehicle crashed.
    Crash,
}

/// What one row of the legend shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sample {
    Line(Stroke),
    Mark(Marker),
}

/// One row of the legend.
#[derive(Debug, Clone)]
pub struct Entry {
    pub label: String,
    pub colour: RGBColor,
    pub sample: Sample,
}

impl Entry {
    pub fn line(label: impl Into<String>, colour: RGBColor, stroke: Stroke) -> Entry {
        Entry {
            label: label.into(),
            colour,
            sample: Sample::Line(stroke),
        }
    }

    pub fn mark(label: impl Into<String>, colour: RGBColor, marker: Marker) -> Entry {
        Entry {
            label: label.into(),
            colour,
            sample: Sample::Mark(marker),
        }
    }
}

/// One entry per vehicle of `scenario`, `vehicle 0` to `vehicle N-1` in their colours,
/// a group's leader named as such.
pub fn vehicles(scenario: &Scenario) -> Vec<Entry> {
    let count = scenario.fleet.count;
    (0..count)
        .map(|i| {
            let label = match scenario.role(i) {
                Some((_, Role::Leader)) => format!("vehicle {i}, leader"),
                _ => format!("vehicle {i}"),
            };
            Entry::line(label, super::palette::vehicle(i, count), Stroke::Solid)
        })
        .collect()
}

/// Draws `entries` top down in `area`, in as many columns as their number needs.
pub fn draw(area: &DrawingArea<BitMapBackend<'_>, Shift>, entries: &[Entry]) -> Result<(), String> {
    if entries.is_empty() {
        return Ok(());
    }
    let (width, height) = area.dim_in_pixel();
    let (top, usable) = (12, height.saturating_sub(24).max(1) as usize);
    let mut row = 22;
    let mut columns = 1;
    while entries.len().div_ceil(columns) * row > usable {
        if row > 14 {
            row -= 2;
        } else {
            columns += 1;
        }
    }
    let per_column = entries.len().div_ceil(columns);
    let column_width = width as usize / columns;
    let size = (row as f64 * 0.68).clamp(9.0, 15.0);
    let text = (FONT, size).into_font().color(&BLACK);
    for (i, entry) in entries.iter().enumerate() {
        let x = 8 + (i / per_column * column_width) as i32;
        let y = top + ((i % per_column) * row) as i32 + row as i32 / 2;
        match entry.sample {
            Sample::Line(stroke) => {
                let style = entry.colour.stroke_width(3);
                let segments: &[(i32, i32)] = match stroke {
                    Stroke::Solid => &[(0, 28)],
                    Stroke::Dashed => &[(0, 8), (12, 20), (24, 28)],
                };
                for &(from, to) in segments {
                    area.draw(&PathElement::new([(x + from, y), (x + to, y)], style))
                        .map_err(message)?;
                }
            }
            Sample::Mark(marker) => draw_marker(area, marker, (x + 14, y), entry.colour)?,
        }
        area.draw_text(&entry.label, &text, (x + 36, y - (size * 0.55) as i32))
            .map_err(message)?;
    }
    Ok(())
}

/// Draws `marker` centred on the pixel `at` of `area`.
pub fn draw_marker(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    marker: Marker,
    at: (i32, i32),
    colour: RGBColor,
) -> Result<(), String> {
    match marker {
        Marker::Start => area.draw(&Circle::new(at, 6, colour.stroke_width(2))),
        Marker::Goal => area.draw(&Cross::new(at, 6, colour.stroke_width(3))),
        Marker::Dot => area.draw(&Circle::new(at, 5, colour.filled())),
        Marker::Crash => area.draw(&TriangleMarker::new(at, 8, colour.filled())),
    }
    .map_err(message)
}
