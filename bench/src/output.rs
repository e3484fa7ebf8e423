//! What a bench writes besides `bench.json`: the Markdown table (`bench.md`) and the
//! figure (`bench.png`, ticks/s against fleet size, log-log), and the commit it names.

use crate::error::BenchError;
use crate::{BenchReport, Row};
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use swarm_figures::plotting::{FONT, draw_png, message};

/// The series' name of a row: its transport, mode and strategy. Grouped runs
/// (`--agents-per-process`) of a strategy make one series, the best grouping of each
/// fleet size.
fn series_name(r: &Row) -> String {
    match (r.mode, r.agents_per_process) {
        ("in-process", _) => "in-process".to_owned(),
        ("floor", _) => "floor (futex, no work)".to_owned(),
        ("recorded", _) => format!("{} processes, {}, recorded", r.transport, r.strategy),
        ("full-rate", _) => format!(
            "{} processes, {}, recorded full-rate",
            r.transport, r.strategy
        ),
        ("external", _) => format!("{} external agents, {}", r.transport, r.strategy),
        (_, 1) => format!("{} processes, {}", r.transport, r.strategy),
        (_, _) => format!("{} grouped, {}", r.transport, r.strategy),
    }
}

/// The row of series `name` at `vehicles`: the fastest, for grouped runs.
fn best_row<'a>(rows: &'a [Row], vehicles: usize, name: &str) -> Option<&'a Row> {
    rows.iter()
        .filter(|r| r.vehicles == vehicles && series_name(r) == name)
        .max_by(|a, b| a.ticks_per_s.total_cmp(&b.ticks_per_s))
}

/// `report` as the Markdown table of docs/performance.md: a line per fleet size, a column per
/// series (ticks/s, and the p50 round trip), and the iceoryx2 tick over the best UDP
/// tick.
pub fn markdown(report: &BenchReport) -> String {
    let names: Vec<String> = series(&report.rows).into_iter().map(|(n, _)| n).collect();
    let mut sizes: Vec<usize> = report.rows.iter().map(|r| r.vehicles).collect();
    sizes.dedup();
    let mut text = format!(
        "`swarm bench --transport all` on {} cores{}, c1-goal resized, {} lockstep ticks: \
         ticks/s (p50 round trip µs).\n\n| vehicles |",
        report.cores,
        report
            .commit
            .as_ref()
            .map_or(String::new(), |c| format!(" at {c}")),
        report.ticks
    );
    for name in &names {
        text += &format!(" {name} |");
    }
    text += " iceoryx2 tick / best UDP tick | iceoryx2 processes, event: of the floor incl. work |\n|---:|";
    text += &"---:|".repeat(names.len() + 2);
    text += "\n";
    for n in sizes {
        text += &format!("| {n} |");
        let of = |name: &str| best_row(&report.rows, n, name);
        for name in &names {
            let skipped = report.skipped.iter().any(|k| {
                k.vehicles == n && format!("{} processes, {}", k.transport, k.strategy) == *name
            });
            text += &match of(name) {
                Some(r) if r.agents_per_process > 1 => format!(
                    " {:.0} ({:.1}; {} per process) |",
                    r.ticks_per_s, r.latency_p50_us, r.agents_per_process
                ),
                Some(r) => format!(" {:.0} ({:.1}) |", r.ticks_per_s, r.latency_p50_us),
                None if skipped => " skipped |".to_owned(),
                None => " – |".to_owned(),
            };
        }
        let best = |transport: &str| {
            report
                .rows
                .iter()
                .filter(|r| r.vehicles == n && r.transport == transport)
                .map(|r| r.ticks_per_s)
                .fold(None, |best: Option<f64>, v| {
                    Some(best.map_or(v, |b| b.max(v)))
                })
        };
        text += &match (best("iceoryx2"), best("udp")) {
            (Some(ipc), Some(udp)) => format!(" {:.2} |", udp / ipc),
            _ => " – |".to_owned(),
        };
        text += &match of("iceoryx2 processes, event").and_then(|r| r.of_floor) {
            Some(e) => format!(" {e:.2} |\n"),
            None => " – |\n".to_owned(),
        };
    }
    text
}

/// `git rev-parse --short HEAD`, if git is there and this is a checkout.
pub(crate) fn commit() -> Option<String> {
    let output = Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .stderr(Stdio::null())
        .output()
        .ok()?;
    let hash = String::from_utf8(output.stdout).ok()?.trim().to_owned();
    (output.status.success() && !hash.is_empty()).then_some(hash)
}

/// The series of the figure: one per transport, mode and strategy, in first-seen order.
pub(crate) fn series(rows: &[Row]) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for r in rows {
        let name = series_name(r);
        let point = (r.vehicles as f64, r.ticks_per_s);
        match series.iter_mut().find(|(n, _)| *n == name) {
            // A grouped series keeps the best grouping of each size.
            Some((_, points)) => match points.iter_mut().find(|p| p.0 == point.0) {
                Some(p) => p.1 = p.1.max(point.1),
                None => points.push(point),
            },
            None => series.push((name, vec![point])),
        }
    }
    series
}

/// Ticks/s against fleet size, log-log, one line per series.
/// A log axis's label: 1, 2 and 5 times a power of ten, the others blank (the key points
/// between two decades are too close to be read: 60, 70, 80, 90 ran into 100).
pub(crate) fn one_two_five(v: &f64) -> String {
    let decade = 10f64.powf(v.log10().floor());
    let leading = (v / decade).round();
    if (v / decade - leading).abs() < 1e-6 && matches!(leading as u32, 1 | 2 | 5) {
        format!("{v:.0}")
    } else {
        String::new()
    }
}

pub(crate) fn plot(report: &BenchReport, path: &Path) -> Result<PathBuf, BenchError> {
    let series = series(&report.rows);
    let finite = |v: f64| v.is_finite() && v > 0.0;
    let xs = report
        .rows
        .iter()
        .map(|r| r.vehicles as f64)
        .filter(|&v| finite(v));
    let ys = report
        .rows
        .iter()
        .map(|r| r.ticks_per_s)
        .filter(|&v| finite(v));
    let range = |values: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = values.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if lo > hi {
            (1.0, 10.0)
        } else {
            (lo / 1.5, hi * 1.5)
        }
    };
    let (x0, x1) = range(&mut { xs });
    let (y0, y1) = range(&mut { ys });
    let title = format!(
        "swarm bench: {} lockstep, {} ticks, {} cores{}",
        report.scenario,
        report.ticks,
        report.cores,
        report
            .commit
            .as_ref()
            .map_or(String::new(), |c| format!(", {c}"))
    );
    draw_png(path, (1000, 650), |pixels| {
        let root = BitMapBackend::with_buffer(pixels, (1000, 650)).into_drawing_area();
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FONT, 22))
            .margin(20)
            .x_label_area_size(55)
            .y_label_area_size(90)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(message)?;
        chart
            .configure_mesh()
            .x_desc("vehicles")
            .y_desc("ticks per second")
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .x_label_formatter(&one_two_five)
            .y_label_formatter(&one_two_five)
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(205, 205, 205))
            .draw()
            .map_err(message)?;
        for (i, (name, points)) in series.iter().enumerate() {
            let colour = swarm_figures::palette::series(i);
            let style = colour.stroke_width(3);
            let points: Vec<_> = points.iter().copied().filter(|p| finite(p.1)).collect();
            chart
                .draw_series(LineSeries::new(points.clone(), style))
                .map_err(message)?
                .label(name.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], style));
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 5, colour.filled())))
                .map_err(message)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .label_font((FONT, 16))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(message)?;
        root.present().map_err(message)
    })?;
    Ok(path.to_owned())
}
