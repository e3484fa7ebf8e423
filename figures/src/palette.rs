//! One colour per vehicle, the same in every figure of a report, and the marks' colours.

use plotters::style::{HSLColor, RGBColor};

/// Twelve colours told apart at a glance (matplotlib's tab10, with a dark blue and a
/// gold), for the fleets of up to twelve most scenarios fly.
const DISTINCT: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(57, 59, 121),
    RGBColor(231, 186, 82),
];

/// The colour of series `index` of a figure with several lines (a bench's transports, a
/// sweep's channels): the vehicles' colours, in turn.
pub fn series(index: usize) -> RGBColor {
    DISTINCT[index % DISTINCT.len()]
}

/// The limits a figure is judged by (the safety radius), and collisions.
pub const ALARM: RGBColor = RGBColor(220, 0, 0);
/// The legend's sample of the lines drawn in each vehicle's colour.
pub const NEUTRAL: RGBColor = RGBColor(90, 90, 90);

/// The colour of vehicle `index`'s truth, drawn against its estimate: its colour, darker,
/// so that each truth is told from the others and from its estimate where they agree.
pub fn truth(index: usize, count: usize) -> RGBColor {
    let RGBColor(r, g, b) = vehicle(index, count);
    let dark = |c: u8| (f64::from(c) * 0.5) as u8;
    RGBColor(dark(r), dark(g), dark(b))
}

/// The colour of vehicle `index` in a fleet of `count`: [`DISTINCT`] for up to twelve,
/// else hues around the circle by the golden ratio, so neighbours in index differ most.
pub fn vehicle(index: usize, count: usize) -> RGBColor {
    if count <= DISTINCT.len() {
        return DISTINCT[index];
    }
    let hue = (index as f64 * 0.618_033_988_75).fract();
    let lightness = [0.42, 0.55, 0.32][index % 3];
    let (r, g, b) = plotters::style::Color::rgb(&HSLColor(hue, 0.75, lightness));
    RGBColor(r, g, b)
}
