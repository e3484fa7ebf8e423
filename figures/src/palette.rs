//! One colour per vehicle, the same in every figure of a report, and the marks' colours.

use plotters::style::{HSLColor, RGBColor};

/// Twelve colours told apart at a glance (matplotlib's tab10, with a dark blue and a
/// gold), for the fleets of up to twelve most scenarios fly; as `0xRRGGBB`.
const DISTINCT_HEX: [u32; 12] = [
    0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd, 0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22,
    0x17becf, 0x393b79, 0xe7ba52,
];

/// [`DISTINCT_HEX`] as colours.
const DISTINCT: [RGBColor; 12] = {
    let mut colours = [RGBColor(0, 0, 0); 12];
    let mut i = 0;
    while i < colours.len() {
        let [_, r, g, b] = DISTINCT_HEX[i].to_be_bytes();
        colours[i] = RGBColor(r, g, b);
        i += 1;
    }
    colours
};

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
