//! A figure of quantities over simulated time: one or more panels stacked on a common
//! time axis, lines per vehicle, an optional limit (the safety radius) and marked points,
//! a title over all and the legend at the right.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::decimate::{MAX_POINTS, decimate};
use super::legend::{self, Entry, Stroke};
use super::palette::ALARM;
use super::series::Points;
use crate::plotting::{FONT, message};

/// One line of a panel.
pub struct Line {
    pub colour: RGBColor,
    pub points: Points,
    pub stroke: Stroke,
    /// px.
    pub width: u32,
}

impl Line {
    pub fn solid(colour: RGBColor, points: Points) -> Line {
        Line {
            colour,
            points,
            stroke: Stroke::Solid,
            width: 2,
        }
    }

    pub fn dashed(colour: RGBColor, points: Points) -> Line {
        Line {
            colour,
            points,
            stroke: Stroke::Dashed,
            width: 2,
        }
    }
}

/// A horizontal line a quantity is judged by, named on the plot.
pub struct Limit {
    pub value: f64,
    pub label: String,
}

/// A point marked and labelled on a panel.
pub struct Mark {
    pub at: (f64, f64),
    pub label: String,
    pub colour: RGBColor,
}

/// One panel: its y axis and what it shows.
pub struct Panel {
    /// The y axis's label, with its unit.
    pub y_label: String,
    pub lines: Vec<Line>,
    pub limit: Option<Limit>,
    pub marks: Vec<Mark>,
    /// Start the y axis at 0 (a norm, a distance, an age).
    pub from_zero: bool,
}

impl Panel {
    pub fn new(y_label: impl Into<String>, lines: Vec<Line>) -> Panel {
        Panel {
            y_label: y_label.into(),
            lines,
            limit: None,
            marks: Vec::new(),
            from_zero: false,
        }
    }

    pub fn starting_at_zero(self) -> Panel {
        Panel {
            from_zero: true,
            ..self
        }
    }
}

/// One line per vehicle, in the vehicles' colours.
pub fn vehicle_lines(lines: Vec<Points>) -> Vec<Line> {
    let count = lines.len();
    lines
        .into_iter()
        .enumerate()
        .map(|(i, points)| Line::solid(super::palette::vehicle(i, count), points))
        .collect()
}

/// A figure of `panels` over `time_s`.
pub struct TimeFigure {
    pub title: String,
    pub panels: Vec<Panel>,
    pub legend: Vec<Entry>,
    pub time_s: (f64, f64),
}

impl TimeFigure {
    /// Pixel size of a figure of `panels` panels.
    pub fn size(panels: usize) -> (u32, u32) {
        (1200, 110 + 300 * panels.max(2) as u32)
    }

    /// Draws the figure into `pixels` of [`TimeFigure::size`].
    pub fn draw(&self, pixels: &mut [u8]) -> Result<(), String> {
        let size = TimeFigure::size(self.panels.len());
        let root = BitMapBackend::with_buffer(pixels, size).into_drawing_area();
        let body = root
            .titled(&self.title, (FONT, 22).into_font().color(&BLACK))
            .map_err(message)?;
        let (plots, legend_area) = body.split_horizontally(size.0 - legend::WIDTH);
        let areas = plots.split_evenly((self.panels.len().max(1), 1));
        for (i, (panel, area)) in self.panels.iter().zip(&areas).enumerate() {
            let last = i + 1 == self.panels.len();
            self.draw_panel(area, panel, last)?;
        }
        legend::draw(&legend_area.margin(30, 0, 0, 0), &self.legend)?;
        root.present().map_err(message)
    }

    fn draw_panel(
        &self,
        area: &DrawingArea<BitMapBackend<'_>, Shift>,
        panel: &Panel,
        with_time_label: bool,
    ) -> Result<(), String> {
        let (t0, t1) = self.time_s;
        let y = y_range(panel);
        let span = y.end - y.start;
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .margin_right(20)
            .x_label_area_size(if with_time_label { 55 } else { 30 })
            .y_label_area_size(95)
            .build_cartesian_2d(t0..t1, y)
            .map_err(message)?;
        let ticks = |v: &f64| tick_label(*v, span);
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(205, 205, 205))
            .x_max_light_lines(2)
            .y_max_light_lines(2)
            .y_desc(&panel.y_label)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 16))
            .y_label_formatter(&ticks);
        if with_time_label {
            mesh.x_desc("time t (s)");
        }
        mesh.draw().map_err(message)?;
        for line in &panel.lines {
            draw_line(&mut chart, line)?;
        }
        if let Some(limit) = &panel.limit {
            let style = ALARM.stroke_width(2);
            chart
                .draw_series(DashedLineSeries::new(
                    [(t0, limit.value), (t1, limit.value)],
                    10,
                    6,
                    style,
                ))
                .map_err(message)?;
            let font = (FONT, 16)
                .into_font()
                .color(&ALARM)
                .pos(Pos::new(HPos::Right, VPos::Bottom));
            chart
                .draw_series([Text::new(
                    limit.label.clone(),
                    (t1 - (t1 - t0) * 0.01, limit.value),
                    font,
                )])
                .map_err(message)?;
        }
        for mark in &panel.marks {
            let font = (FONT, 16).into_font().color(&BLACK);
            let (x, _) = mark.at;
            // Labels of marks in the right half extend to the left, so they stay inside.
            let (dx, anchor) = if x > (t0 + t1) / 2.0 {
                (-10, HPos::Right)
            } else {
                (10, HPos::Left)
            };
            let element = EmptyElement::at(mark.at)
                + Circle::new((0, 0), 5, mark.colour.filled())
                + Text::new(
                    mark.label.clone(),
                    (dx, -24),
                    font.pos(Pos::new(anchor, VPos::Center)),
                );
            chart.draw_series([element]).map_err(message)?;
        }
        Ok(())
    }
}

/// Draws `line`, decimated, in pieces between its non-finite values.
fn draw_line(
    chart: &mut ChartContext<'_, BitMapBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    line: &Line,
) -> Result<(), String> {
    let style = line.colour.stroke_width(line.width);
    for piece in line.points.split(|p| !p.1.is_finite()) {
        let points = decimate(piece, MAX_POINTS);
        match line.stroke {
            Stroke::Solid => chart.draw_series(segments(&points, style)),
            Stroke::Dashed => chart.draw_series(DashedLineSeries::new(points, 8, 5, style)),
        }
        .map_err(message)?;
    }
    Ok(())
}

/// A wide line as separate two-point segments. plotters joins the segments of one wide
/// path with miters, which at a sharp reversal (an estimate bouncing between its bounds)
/// shoot far out of the plot; a segment alone has no join.
pub fn segments<C: Clone>(
    points: &[C],
    style: ShapeStyle,
) -> impl Iterator<Item = PathElement<C>> + '_ {
    points
        .windows(2)
        .map(move |pair| PathElement::new(pair.to_vec(), style))
}

/// The y range of `panel`: its finite values and limit, padded by 5 %, never empty.
fn y_range(panel: &Panel) -> Range<f64> {
    let values = panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1))
        .chain(panel.limit.as_ref().map(|l| l.value))
        .chain(panel.marks.iter().map(|m| m.at.1))
        .filter(|v| v.is_finite());
    let (mut low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    if !low.is_finite() {
        return 0.0..1.0;
    }
    if panel.from_zero {
        low = low.min(0.0);
    }
    let span = (high - low).max(high.abs().max(low.abs()) * 0.1).max(1e-9);
    let pad = span * 0.05;
    let low = if panel.from_zero && low >= 0.0 {
        0.0
    } else {
        low - pad
    };
    low..high + pad
}

/// A tick value with as many decimals as its size needs, without trailing zeros; on an
/// axis `span` long, a value a millionth of it from zero is zero (plotters' ticks carry
/// rounding errors like −2.8e−17).
fn tick_label(v: f64, span: f64) -> String {
    if v.abs() <= span * 1e-6 {
        return "0".to_owned();
    }
    let text = if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 0.01 {
        format!("{v:.3}")
    } else {
        return format!("{v:.1e}");
    };
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}
