//! The heat maps of a sweep, as PNG: the worst closest approach and the mean final
//! position error over latency × loss, each over the seeds and jitters of its cell, with
//! a colour scale and the limit they are judged by (drawn and written with
//! [`swarm_figures::plotting`]).

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::aggregate::{self, Stats};
use super::grid::{Axis, Point, SweepGrid, in_ms};
use super::record::Plan;
use super::results::Row;
use swarm_figures::plotting::{FONT, PlotError, draw_png, message};
use swarm_schemas::channel::Channel;

/// Files the heat maps are written to, in a sweep's directory.
pub const MIN_DISTANCE_PNG: &str = "min_distance.png";
pub const FINAL_ERROR_PNG: &str = "final_error.png";

const WIDTH: u32 = 1000;
const HEIGHT: u32 = 640;
const SCALE_WIDTH: u32 = 190;

/// Draws both heat maps of `runs` (a complete grid) into `dir`; the paths written.
pub fn heat_maps(
    dir: &Path,
    plan: &Plan,
    runs: &[(Point, Row)],
) -> Result<Vec<PathBuf>, PlotError> {
    let grid = &plan.grid;
    let stats = aggregate::by_latency_and_loss(grid, runs, plan.final_position_error_limit_m);
    let over = aggregate::over(grid);
    let distance = HeatMap {
        title: format!(
            "{}: closest approach of two vehicles, worst of {over}; red: below the safety radius {} m",
            plan.scenario, plan.safety_radius_m
        ),
        scale: "closest approach (m)".to_owned(),
        value: |s| s.worst_min_distance_m,
        limit: plan.safety_radius_m,
        limit_name: "safety radius",
        bad: |value, limit| value < limit,
    };
    let error = HeatMap {
        title: format!(
            "{}: final position error of the worst vehicle, mean of {over}; red: above {} m",
            plan.scenario, plan.final_position_error_limit_m
        ),
        scale: "final position error (m)".to_owned(),
        value: |s| Some(s.mean_final_error_max_m),
        limit: plan.final_position_error_limit_m,
        limit_name: "expected at most",
        bad: |value, limit| value > limit,
    };
    let mut written = Vec::new();
    for (map, name) in [(distance, MIN_DISTANCE_PNG), (error, FINAL_ERROR_PNG)] {
        let path = dir.join(name);
        draw_png(&path, (WIDTH, HEIGHT), |pixels| {
            map.draw(pixels, grid, &stats)
        })?;
        written.push(path);
    }
    Ok(written)
}

/// One heat map: which statistic it shows and the limit it is judged by.
struct HeatMap {
    title: String,
    /// The colour scale's label, with its unit.
    scale: String,
    value: fn(&Stats) -> Option<f64>,
    /// Marked on the colour scale; cells on its wrong side are outlined in red.
    limit: f64,
    limit_name: &'static str,
    bad: fn(f64, f64) -> bool,
}

impl HeatMap {
    /// Draws the map of `stats[latency][loss]` into the RGB `pixels`.
    fn draw(
        &self,
        pixels: &mut [u8],
        grid: &SweepGrid,
        stats: &[Vec<Option<Stats>>],
    ) -> Result<(), String> {
        // Per cell: its value, `None` where there is none or it is not finite (a run
        // diverged).
        let cells: Vec<(usize, usize, Stats, Option<f64>, bool)> = stats
            .iter()
            .enumerate()
            .flat_map(|(y, row)| {
                row.iter().enumerate().filter_map(move |(x, s)| {
                    s.map(|s| {
                        let raw = (self.value)(&s);
                        let diverged = raw.is_some_and(|v| !v.is_finite());
                        (x, y, s, raw.filter(|v| v.is_finite()), diverged)
                    })
                })
            })
            .collect();
        let finite = cells.iter().filter_map(|c| c.3);
        let (low, high) = range(finite.chain([self.limit]));
        {
            let root = BitMapBackend::with_buffer(pixels, (WIDTH, HEIGHT)).into_drawing_area();
            root.fill(&WHITE).map_err(message)?;
            let (area, scale_area) = root.split_horizontally(WIDTH - SCALE_WIDTH);
            let (nx, ny) = (grid.loss.level_count(), grid.latency_s.level_count());
            let x_ticks = ticks(&grid.loss, |v| v.to_string());
            let y_ticks = ticks(&grid.latency_s, |v| in_ms(v).to_string());
            let channels = channels(&grid.links);
            let mut chart = ChartBuilder::on(&area)
                .caption(&self.title, (FONT, caption_size(&self.title)))
                .margin(16)
                .x_label_area_size(60)
                .y_label_area_size(80)
                .build_cartesian_2d(Cells(nx), Cells(ny))
                .map_err(message)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(nx)
                .y_labels(ny)
                .x_label_formatter(&|v| tick(&x_ticks, v))
                .y_label_formatter(&|v| tick(&y_ticks, v))
                .x_desc(format!("loss probability of every {channels} message"))
                .y_desc(format!("latency of the {channels} links (ms)"))
                .label_style((FONT, 16))
                .axis_desc_style((FONT, 17))
                .draw()
                .map_err(message)?;
            for &(x, y, stats, value, diverged) in &cells {
                let (x, y) = (x as f64, y as f64);
                let fill = value.map_or(RGBColor(200, 200, 200), |v| colour(v, low, high));
                let box_corners = [(x, y), (x + 1.0, y + 1.0)];
                chart
                    .draw_series([Rectangle::new(box_corners, fill.filled())])
                    .map_err(message)?;
                if diverged || value.is_some_and(|v| (self.bad)(v, self.limit)) {
                    chart
                        .draw_series([Rectangle::new(box_corners, RED.stroke_width(3))])
                        .map_err(message)?;
                }
                let ink = if luminance(fill) > 140.0 {
                    BLACK
                } else {
                    WHITE
                };
                let centre = Pos::new(HPos::Center, VPos::Center);
                let text = match value {
                    Some(v) => format!("{v:.3}"),
                    None if diverged => "diverged".to_owned(),
                    None => "n/a".to_owned(),
                };
                let label = EmptyElement::at((x + 0.5, y + 0.5))
                    + Text::new(
                        text,
                        (0, -10),
                        (FONT, 18).into_font().color(&ink).pos(centre),
                    )
                    + Text::new(
                        format!("ok {}/{}", stats.ok, stats.runs),
                        (0, 12),
                        (FONT, 14).into_font().color(&ink).pos(centre),
                    );
                chart.draw_series([label]).map_err(message)?;
            }
            self.draw_scale(&scale_area, low, high)?;
            root.present().map_err(message)?;
        }
        Ok(())
    }

    /// The colour scale from `low` to `high`, labelled on its right, with the limit
    /// marked in red and named under it.
    fn draw_scale(
        &self,
        area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
        low: f64,
        high: f64,
    ) -> Result<(), String> {
        let mut chart = ChartBuilder::on(area)
            .margin_top(60)
            .margin_bottom(76)
            .margin_left(10)
            .margin_right(10)
            .set_label_area_size(LabelAreaPosition::Right, 110)
            .build_cartesian_2d(0.0..1.0, low..high)
            .map_err(message)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(8)
            .y_label_formatter(&|v| format!("{v:.2}"))
            .y_desc(&self.scale)
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 16))
            .draw()
            .map_err(message)?;
        let steps = 200;
        let step = (high - low) / steps as f64;
        chart
            .draw_series((0..steps).map(|i| {
                let v = low + i as f64 * step;
                Rectangle::new([(0.0, v), (1.0, v + step)], colour(v, low, high).filled())
            }))
            .map_err(message)?;
        chart
            .draw_series([PathElement::new(
                [(-0.2, self.limit), (1.2, self.limit)],
                RED.stroke_width(3),
            )])
            .map_err(message)?;
        let (_, height) = area.dim_in_pixel();
        let note = (FONT, 14).into_font().color(&RED);
        for (line, text) in [
            self.limit_name.to_owned(),
            format!("{} m (red)", self.limit),
        ]
        .into_iter()
        .enumerate()
        {
            area.draw_text(&text, &note, (10, height as i32 - 60 + 18 * line as i32))
                .map_err(message)?;
        }
        Ok(())
    }
}

/// The swept channels in words: `command and beacon`, `own state and neighbour state`
/// (spaces, not the TOML names' underscores, which the bundled font sets apart).
fn channels(links: &[Channel]) -> String {
    let names: Vec<String> = links.iter().map(|c| c.name().replace('_', " ")).collect();
    match names.as_slice() {
        [init @ .., last] if !init.is_empty() => format!("{} and {last}", init.join(", ")),
        _ => names.concat(),
    }
}

/// The labels of an axis's levels (`scenario's` for a setting that is not one number).
fn ticks(axis: &Axis, format: impl Fn(f64) -> String) -> Vec<String> {
    (0..axis.level_count())
        .map(|i| axis.value(i).map_or("scenario's".to_owned(), &format))
        .collect()
}

/// An axis of `n` cells, cell i spanning [i, i + 1], ticked at the cells' centres (a
/// one-cell axis too, which plotters' discrete axes cannot map).
struct Cells(usize);

impl Ranged for Cells {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let share = value / self.0 as f64;
        limit.0 + (share * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, _hint: Hint) -> Vec<f64> {
        (0..self.0).map(|i| i as f64 + 0.5).collect()
    }

    fn range(&self) -> Range<f64> {
        0.0..self.0 as f64
    }
}

/// The label of the cell whose centre is at `value`.
fn tick(labels: &[String], value: &f64) -> String {
    labels
        .get(value.floor() as usize)
        .cloned()
        .unwrap_or_default()
}

/// The colour scale's range: the values' (and the limit's), never empty.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let pad = (high - low).max(high.abs() * 0.1).max(1e-3) * 0.05;
    (low - pad, high + pad)
}

fn colour(value: f64, low: f64, high: f64) -> RGBColor {
    ViridisRGB::get_color_normalized(value, low, high)
}

fn luminance(c: RGBColor) -> f64 {
    0.299 * f64::from(c.0) + 0.587 * f64::from(c.1) + 0.114 * f64::from(c.2)
}

/// The caption's font size: 17 px, smaller for a title that would not fit the chart's
/// width otherwise (a long scenario name), at least 11 px.
fn caption_size(title: &str) -> f64 {
    // A glyph of this sans-serif font is about 0.42 of its size wide on average.
    let fits = f64::from(WIDTH - SCALE_WIDTH - 40) / (0.42 * title.chars().count() as f64);
    fits.clamp(11.0, 17.0)
}
