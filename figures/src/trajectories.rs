//! `trajectories_top.png` and `trajectories_3d.png`: where each vehicle flew, seen from
//! above (north up, east right) and in 3D with the altitude up (the thesis's plots use
//! z up; here z is NED, so altitude h = −z). Each path starts at a circle; a cross marks
//! the vehicle's reference at the end of the run — its goal p_0d + L_i for a fixed goal —
//! and where the reference moves (a helix, a rotating formation, a follower's leader) the
//! reference path is drawn dashed. Obstacles are drawn as grey discs from above, crashes
//! (from the summary) as red triangles.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use swarm_schemas::summary::Summary;

use super::legend::{self, Entry, Marker, Stroke};
use super::palette::{ALARM, vehicle};
use super::series::Run;
use super::time_chart::segments;
use crate::plotting::{FONT, message};
use swarm_measure::tracking::reference_at;
use swarm_recorder::RecordedFrame;

pub const TOP_FILE: &str = "trajectories_top.png";
pub const THREE_D_FILE: &str = "trajectories_3d.png";
pub const TOP_SIZE: (u32, u32) = (1100, 900);
pub const THREE_D_SIZE: (u32, u32) = (1100, 900);

/// Frames a path is drawn through at most: the paths are smooth at a 2 ms tick, so every
/// n-th frame draws the same line as all of them.
const PATH_POINTS: usize = 2000;

/// A reference that moves less than this over the run is a fixed goal, m.
const STILL_M: f64 = 1e-6;

/// Every vehicle's path and reference (NED, m), sampled at the same frames.
pub struct Paths {
    /// Per vehicle.
    flown: Vec<Vec<[f64; 3]>>,
    reference: Vec<Vec<[f64; 3]>>,
    /// Whether any reference moved.
    moving: bool,
    /// (centre north, centre east, radius), m.
    obstacles: Vec<(f64, f64, f64)>,
    /// Where vehicles crashed (NED, m).
    crashes: Vec<[f64; 3]>,
    count: usize,
    scenario: String,
    /// The vehicles' rows of the legend.
    vehicles: Vec<Entry>,
}

impl Paths {
    pub fn new(run: &Run, summary: Option<&Summary>) -> Paths {
        let recording = run.recording;
        let scenario = &recording.run.scenario;
        let count = run.vehicles();
        let frames = &recording.frames;
        let stride = frames.len().div_ceil(PATH_POINTS).max(1);
        let sampled: Vec<&RecordedFrame> = frames
            .iter()
            .step_by(stride)
            .chain(
                frames
                    .last()
                    .filter(|_| !(frames.len() - 1).is_multiple_of(stride)),
            )
            .collect();
        let mut flown = vec![Vec::with_capacity(sampled.len()); count];
        let mut reference = vec![Vec::with_capacity(sampled.len()); count];
        for frame in &sampled {
            let time = frame.sim_time_ns as f64 * 1e-9;
            for (i, state) in frame.states.iter().enumerate().take(count) {
                if state.position.iter().all(|x| x.is_finite()) {
                    flown[i].push(state.position);
                }
                let r = reference_at(scenario, time, &frame.states, i).position;
                if r.iter().all(|x| x.is_finite()) {
                    reference[i].push([r.x, r.y, r.z]);
                }
            }
        }
        let moving = reference.iter().any(|path| {
            path.first().is_some_and(|first| {
                path.iter()
                    .any(|p| (0..3).any(|k| (p[k] - first[k]).abs() > STILL_M))
            })
        });
        Paths {
            flown,
            reference,
            moving,
            obstacles: scenario
                .cylinders()
                .iter()
                .map(|c| (c.centre_m[0], c.centre_m[1], c.radius_m))
                .collect(),
            crashes: summary.map_or_else(Vec::new, |s| {
                s.crashes.iter().map(|c| c.position_m).collect()
            }),
            count,
            scenario: scenario.name.clone(),
            vehicles: legend::vehicles(scenario),
        }
    }

    /// What the crosses mark, for the caption and the legend.
    pub fn goal_meaning(&self) -> &'static str {
        if self.moving {
            "reference at the end"
        } else {
            "goal"
        }
    }

    fn legend(&self) -> Vec<Entry> {
        let black = RGBColor(0, 0, 0);
        let mut entries = vec![
            Entry::mark("start", black, Marker::Start),
            Entry::mark(self.goal_meaning(), black, Marker::Goal),
        ];
        if self.moving {
            entries.push(Entry::line("reference path", black, Stroke::Dashed));
        }
        if !self.crashes.is_empty() {
            entries.push(Entry::mark("crash", ALARM, Marker::Crash));
        }
        entries.extend(self.vehicles.iter().cloned());
        entries
    }

    /// Every drawn point (north, east, altitude), for the axes' ranges.
    fn extent(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        let shown = |p: &[f64; 3]| [p[0], p[1], -p[2]];
        self.flown
            .iter()
            .flatten()
            .map(shown)
            .chain(self.reference.iter().flatten().map(shown))
    }

    /// Draws the top view into `pixels` of [`TOP_SIZE`].
    pub fn draw_top(&self, pixels: &mut [u8]) -> Result<(), String> {
        let root = BitMapBackend::with_buffer(pixels, TOP_SIZE).into_drawing_area();
        let body = root
            .titled(
                &format!("{}: trajectories seen from above", self.scenario),
                (FONT, 22).into_font().color(&BLACK),
            )
            .map_err(message)?;
        let (width, height) = body.dim_in_pixel();
        let (plot, legend_area) = body.split_horizontally(width - legend::WIDTH);
        let (margin, x_labels, y_labels) = (20, 60, 80);
        // North up, east right, one metre as long on both axes, so circles stay round.
        let pixels_wide = (width - legend::WIDTH) as f64 - 2.0 * margin as f64 - y_labels as f64;
        let pixels_high = height as f64 - 2.0 * margin as f64 - x_labels as f64;
        let (mut east, mut north) = (
            span(self.extent().map(|p| p[1])),
            span(self.extent().map(|p| p[0])),
        );
        for &(n, e, r) in &self.obstacles {
            east = (east.0.min(e - r), east.1.max(e + r));
            north = (north.0.min(n - r), north.1.max(n + r));
        }
        let (east, north) = equal_aspect(pad(east), pad(north), pixels_wide / pixels_high);
        let mut chart = ChartBuilder::on(&plot)
            .margin(margin)
            .x_label_area_size(x_labels)
            .y_label_area_size(y_labels)
            .build_cartesian_2d(east.0..east.1, north.0..north.1)
            .map_err(message)?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(205, 205, 205))
            .x_max_light_lines(2)
            .y_max_light_lines(2)
            .x_desc("east y (m)")
            .y_desc("north x (m)")
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()
            .map_err(message)?;
        let grey = RGBColor(170, 170, 170);
        chart
            .draw_series(self.obstacles.iter().map(|&(n, e, r)| {
                // A disc of radius r in data units: a polygon, since Circle's radius is in
                // pixels.
                Polygon::new(
                    (0..48)
                        .map(|k| {
                            let a = k as f64 / 48.0 * std::f64::consts::TAU;
                            (e + r * a.cos(), n + r * a.sin())
                        })
                        .collect::<Vec<_>>(),
                    grey.filled(),
                )
            }))
            .map_err(message)?;
        let top = |p: &[f64; 3]| (p[1], p[0]);
        for i in 0..self.count {
            let colour = vehicle(i, self.count);
            if self.moving {
                chart
                    .draw_series(DashedLineSeries::new(
                        self.reference[i].iter().map(top),
                        8,
                        5,
                        colour.stroke_width(1),
                    ))
                    .map_err(message)?;
            }
            let flown: Vec<(f64, f64)> = self.flown[i].iter().map(top).collect();
            chart
                .draw_series(segments(&flown, colour.stroke_width(2)))
                .map_err(message)?;
        }
        for i in 0..self.count {
            let colour = vehicle(i, self.count);
            if let Some(start) = self.flown[i].first() {
                let element =
                    EmptyElement::at(top(start)) + Circle::new((0, 0), 6, colour.stroke_width(2));
                chart.draw_series([element]).map_err(message)?;
            }
            if let Some(goal) = self.reference[i].last() {
                let element =
                    EmptyElement::at(top(goal)) + Cross::new((0, 0), 6, colour.stroke_width(3));
                chart.draw_series([element]).map_err(message)?;
            }
        }
        chart
            .draw_series(
                self.crashes
                    .iter()
                    .map(|c| TriangleMarker::new(top(c), 8, ALARM.filled())),
            )
            .map_err(message)?;
        legend::draw(&legend_area.margin(30, 0, 0, 0), &self.legend())?;
        root.present().map_err(message)
    }

    /// Draws the 3D view into `pixels` of [`THREE_D_SIZE`].
    pub fn draw_3d(&self, pixels: &mut [u8]) -> Result<(), String> {
        let root = BitMapBackend::with_buffer(pixels, THREE_D_SIZE).into_drawing_area();
        let body = root
            .titled(
                &format!("{}: trajectories in 3D (altitude up)", self.scenario),
                (FONT, 22).into_font().color(&BLACK),
            )
            .map_err(message)?;
        let (width, _) = body.dim_in_pixel();
        let (plot, legend_area) = body.split_horizontally(width - legend::WIDTH);
        // North and east equally long, so that the formation keeps its shape; the
        // altitude on its own scale from the ground up, as the thesis draws it.
        let (north, east) = (
            pad(span(self.extent().map(|p| p[0]))),
            pad(span(self.extent().map(|p| p[1]))),
        );
        let (low, high) = span(self.extent().map(|p| p[2]).chain([0.0]));
        let up = low..high + ((high - low) * 0.08).max(0.5);
        let side = (north.1 - north.0).max(east.1 - east.0);
        let square = |(low, high): (f64, f64)| {
            let centre = (low + high) / 2.0;
            (centre - side / 2.0)..(centre + side / 2.0)
        };
        let (n, e) = (square(north), square(east));
        let mut chart = ChartBuilder::on(&plot)
            .margin(30)
            .build_cartesian_3d(n.clone(), up.clone(), e.clone())
            .map_err(message)?;
        chart.with_projection(|mut p| {
            p.yaw = 0.7;
            p.pitch = 0.35;
            p.scale = 0.78;
            p.into_matrix()
        });
        chart
            .configure_axes()
            .light_grid_style(RGBColor(230, 230, 230))
            .max_light_lines(4)
            .label_style((FONT, 14))
            .draw()
            .map_err(message)?;
        let font = (FONT, 17)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center));
        // Beside the middle of the edges plotters puts the ticks on (seen from the corner
        // of the largest north and east).
        let (n_mid, e_mid) = ((n.start + n.end) / 2.0, (e.start + e.end) / 2.0);
        let names = [
            ("north x (m)", (n_mid, up.start, e.end + side * 0.22)),
            ("east y (m)", (n.end + side * 0.22, up.start, e_mid)),
            (
                "altitude −z (m)",
                (n.start, up.end + (up.end - up.start) * 0.08, e.end),
            ),
        ];
        chart
            .draw_series(
                names
                    .iter()
                    .map(|&(name, at)| Text::new(name, at, font.clone())),
            )
            .map_err(message)?;
        let shown = |p: &[f64; 3]| (p[0], -p[2], p[1]);
        for i in 0..self.count {
            let colour = vehicle(i, self.count);
            if self.moving {
                chart
                    .draw_series(DashedLineSeries::new(
                        self.reference[i].iter().map(shown),
                        8,
                        5,
                        colour.stroke_width(1),
                    ))
                    .map_err(message)?;
            }
            let flown: Vec<(f64, f64, f64)> = self.flown[i].iter().map(shown).collect();
            chart
                .draw_series(segments(&flown, colour.stroke_width(2)))
                .map_err(message)?;
            if let Some(start) = self.flown[i].first() {
                chart
                    .draw_series([Circle::new(shown(start), 6, colour.stroke_width(2))])
                    .map_err(message)?;
            }
            if let Some(goal) = self.reference[i].last() {
                chart
                    .draw_series([Cross::new(shown(goal), 6, colour.stroke_width(3))])
                    .map_err(message)?;
            }
        }
        chart
            .draw_series(
                self.crashes
                    .iter()
                    .map(|c| TriangleMarker::new(shown(c), 8, ALARM.filled())),
            )
            .map_err(message)?;
        legend::draw(&legend_area.margin(30, 0, 0, 0), &self.legend())?;
        root.present().map_err(message)
    }
}

/// The smallest and largest of `values`, (0, 1) for none.
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (low, high) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if low.is_finite() {
        (low, high)
    } else {
        (0.0, 1.0)
    }
}

/// `range` widened by 8 % of its length (at least 0.5 m) on each side.
fn pad((low, high): (f64, f64)) -> (f64, f64) {
    let margin = ((high - low) * 0.08).max(0.5);
    (low - margin, high + margin)
}

/// The two ranges, the shorter widened about its centre so that their lengths are in
/// the ratio `width_per_height` of the pixels they are drawn on.
fn equal_aspect(x: (f64, f64), y: (f64, f64), width_per_height: f64) -> ((f64, f64), (f64, f64)) {
    let (dx, dy) = (x.1 - x.0, y.1 - y.0);
    let widen = |(low, high): (f64, f64), length: f64| {
        let centre = (low + high) / 2.0;
        (centre - length / 2.0, centre + length / 2.0)
    };
    if dx / dy < width_per_height {
        (widen(x, dy * width_per_height), y)
    } else {
        (x, widen(y, dx / width_per_height))
    }
}
