//! `swarm report`: the figures of one recorded run, as PNG, and `index.html`, which shows
//! them with the run's summary. Everything is read from the recording through
//! [`Recording`] (and `summary.json` beside it, when there is one), so a recording of any
//! encoding the reader decodes can be reported on.
//!
//! Drawn in the thesis's manner: one line per vehicle over simulated time, SI units on
//! every axis, altitude up in the 3D view. A long run's lines are decimated to at most
//! [`decimate::MAX_POINTS`] points each, keeping every bucket's extremes, so c1-goal's
//! 12 × 15 000 samples draw in well under a second.
//!
//! # Files
//! `series` indexes the recording's time series; `decimate` thins a line; `palette`,
//! `legend` and `time_chart` are the parts every figure shares; one file per figure:
//! `trajectories` (top and 3D views), `position_error`, `heading_error`,
//! `min_distance`, `swarm_metrics` (order, connectivity), `estimates` (observers and
//! disturbance estimates against the truth), `adaptive` (1/m, 1/J), `comm_ages` (links
//! per vehicle); `index_html` the page.

mod adaptive;
mod comm_ages;
pub mod decimate;
mod estimates;
mod heading_error;
mod index_html;
mod legend;
mod min_distance;
pub mod palette;
pub mod plotting;
mod position_error;
mod series;
mod swarm_metrics;
mod time_chart;
mod trajectories;

use std::path::{Path, PathBuf};

use swarm_schemas::summary::Summary;

use crate::plotting::{OutputError, PlotError, draw_png};
use series::Run;
use swarm_recorder::{ReadError, Recording};
use time_chart::TimeFigure;

/// The file a run directory holds its recording in, and its summary beside it.
pub const RECORDING: &str = "run.mcap";
pub const SUMMARY: &str = "summary.json";
/// The directory written beside the recording unless told otherwise.
pub const REPORT_DIR: &str = "report";

/// One figure written.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File name in the report directory.
    pub file: String,
    pub title: String,
    /// What it shows and where the numbers come from.
    pub caption: String,
    /// Width and height, px.
    pub size: (u32, u32),
}

/// What [`write()`] wrote.
#[derive(Debug)]
pub struct ReportFiles {
    pub dir: PathBuf,
    pub figures: Vec<Figure>,
    pub index: PathBuf,
    /// The summary shown, if one was found beside the recording.
    pub summary: Option<PathBuf>,
    /// What the user should know but did not stop the report (a summary that does not
    /// parse).
    pub warnings: Vec<String>,
}

/// Why no report could be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The argument names nothing.
    #[error(
        "{} does not exist (hint: give a run's run.mcap, or the directory `swarm run` wrote, e.g. out/c1-goal)",
        path.display()
    )]
    NotFound { path: PathBuf },
    /// A directory without a recording.
    #[error(
        "{} has no {RECORDING} (hint: `swarm run --in-process` records none; run the scenario without it)",
        dir.display()
    )]
    NoRecording { dir: PathBuf },
    /// The recording cannot be read (unfinished, not MCAP, not swarm's).
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The recording holds no frame.
    #[error("{} holds no frame: nothing to draw", path.display())]
    Empty { path: PathBuf },
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl From<PlotError> for ReportError {
    fn from(e: PlotError) -> ReportError {
        ReportError::Output(OutputError::Plot(e))
    }
}

/// Writes the report of `input` (a recording, or a run directory holding `run.mcap`)
/// into `out`, by default `report/` beside the recording.
pub fn write(input: &Path, out: Option<&Path>) -> Result<ReportFiles, ReportError> {
    let file = if input.is_dir() {
        let file = input.join(RECORDING);
        if !file.exists() {
            return Err(ReportError::NoRecording {
                dir: input.to_owned(),
            });
        }
        file
    } else if input.exists() {
        input.to_owned()
    } else {
        return Err(ReportError::NotFound {
            path: input.to_owned(),
        });
    };
    let beside = file.parent().unwrap_or(Path::new(""));
    let dir = out.map_or_else(|| beside.join(REPORT_DIR), Path::to_owned);
    let recording = Recording::open(&file)?;
    if recording.frames.is_empty() {
        return Err(ReportError::Empty { path: file });
    }
    let summary_file = beside.join(SUMMARY);
    let mut warnings = Vec::new();
    let summary = read_summary(&summary_file, &recording, &mut warnings);
    std::fs::create_dir_all(&dir).map_err(|source| OutputError::Write {
        path: dir.clone(),
        source,
    })?;

    let run = Run::new(&recording);
    let figures = draw_all(&run, summary.as_ref(), &dir)?;
    let index = dir.join(index_html::FILE);
    let page = index_html::page(
        &recording.run,
        summary.as_ref(),
        warnings.first().map(String::as_str),
        &file.display().to_string(),
        &summary_file.display().to_string(),
        &figures,
    );
    std::fs::write(&index, page).map_err(|source| OutputError::Write {
        path: index.clone(),
        source,
    })?;
    Ok(ReportFiles {
        dir,
        figures,
        index,
        summary: summary.map(|_| summary_file),
        warnings,
    })
}

/// The summary beside the recording, if there is one and it is this run's; why not in
/// `warnings` when there is one but it cannot be used.
fn read_summary(path: &Path, recording: &Recording, warnings: &mut Vec<String>) -> Option<Summary> {
    let text = std::fs::read_to_string(path).ok()?;
    match serde_json::from_str::<Summary>(&text) {
        Ok(s) if s.scenario == recording.run.scenario.name => Some(s),
        Ok(s) => {
            warnings.push(format!(
                "{} is the summary of {}, not of the recorded {}",
                path.display(),
                s.scenario,
                recording.run.scenario.name
            ));
            None
        }
        Err(e) => {
            warnings.push(format!(
                "{} does not parse as a run summary ({e})",
                path.display()
            ));
            None
        }
    }
}

/// Draws every figure the run has data for into `dir`, in the page's order.
fn draw_all(run: &Run, summary: Option<&Summary>, dir: &Path) -> Result<Vec<Figure>, ReportError> {
    let mut figures = Vec::new();
    let paths = trajectories::Paths::new(run, summary);
    let goal = paths.goal_meaning();
    let crashes = if summary.is_some_and(|s| !s.crashes.is_empty()) {
        " Red triangles: where vehicles crashed."
    } else {
        ""
    };
    let marks = format!(
        "Circles mark the starts, crosses each vehicle's {goal}{}.{crashes}",
        if paths.goal_meaning() == "goal" {
            " (the formation's point plus the vehicle's offset)"
        } else {
            "; dashed: the reference path"
        }
    );
    figures.push(picture(
        dir,
        trajectories::TOP_FILE,
        "Trajectories seen from above",
        format!("North up, east right, metres on both axes alike. {marks}"),
        trajectories::TOP_SIZE,
        |pixels| paths.draw_top(pixels),
    )?);
    figures.push(picture(
        dir,
        trajectories::THREE_D_FILE,
        "Trajectories in 3D",
        format!("Altitude up (−z of the NED frame), as the thesis draws it. {marks}"),
        trajectories::THREE_D_SIZE,
        |pixels| paths.draw_3d(pixels),
    )?);
    figures.push(chart(
        dir,
        position_error::FILE,
        "Position error",
        "Each vehicle's distance from its reference point, ‖p − pd‖, from /telemetry.".to_owned(),
        position_error::figure(run),
    )?);
    figures.push(chart(
        dir,
        heading_error::FILE,
        "Heading error",
        "Each vehicle's heading error ψ − ψd, wrapped to (−π, π], from /telemetry.".to_owned(),
        heading_error::figure(run),
    )?);
    if let Some(figure) = min_distance::figure(run, summary) {
        figures.push(chart(
            dir,
            min_distance::FILE,
            "Minimum inter-agent distance",
            "The distance of the closest pair of vehicles over time, from /safety (50 Hz \
             and every new collision by default); dashed red: the safety radius, which no \
             pair may come inside; the dot: the run's closest approach, as summary.json \
             gives it (measured at every frame) when it is beside the recording."
                .to_owned(),
            figure,
        )?);
    }
    if let Some(figure) = swarm_metrics::figure(run) {
        figures.push(chart(
            dir,
            swarm_metrics::FILE,
            "Swarm metrics",
            "From /metrics, at 50 Hz: the order ‖Σv‖ / Σ‖v‖ (1: every vehicle flies the same \
             way; not taken while the fleet hovers), the algebraic connectivity λ₂ of the \
             sensing graph (0: split; up to 100 vehicles), its connected components and the \
             mean distance to the nearest neighbour."
                .to_owned(),
            figure,
        )?);
    }
    for estimate in estimates::ESTIMATES.iter().filter(|e| e.present(run)) {
        figures.push(chart(
            dir,
            estimate.file,
            &capitalised(estimate.name),
            format!(
                "Per axis, each vehicle's estimate from /telemetry (solid) against the truth \
                 from {} (black, dashed); bottom: the norm of the difference.",
                estimate.truth_from
            ),
            estimate.figure(run),
        )?);
    }
    if let Some(figure) = adaptive::figure(run) {
        figures.push(chart(
            dir,
            adaptive::FILE,
            "Adaptive parameters",
            "The adaptive laws' estimates of 1/m and of the inverse principal moments of \
             inertia (solid) against the truth (black, dashed: from /truth, else the \
             scenario's vehicle model). The thesis claims they stay bounded, not that they \
             converge."
                .to_owned(),
            figure,
        )?);
    }
    if let Some(figure) = comm_ages::figure(run) {
        figures.push(chart(
            dir,
            comm_ages::FILE,
            "Communication",
            "Per channel and vehicle, from /comm: the mean age of the messages that took \
             effect in each 0.1 s, and the share of those sent in it that were dropped \
             (lost, above the rate or in a blackout). Gaps: nothing took effect or was sent."
                .to_owned(),
            figure,
        )?);
    }
    Ok(figures)
}

/// Draws a time chart as `file`.
fn chart(
    dir: &Path,
    file: &str,
    title: &str,
    caption: String,
    figure: TimeFigure,
) -> Result<Figure, ReportError> {
    let size = TimeFigure::size(figure.panels.len());
    picture(dir, file, title, caption, size, |pixels| {
        figure.draw(pixels)
    })
}

/// Draws `file` of `size` with `draw`.
fn picture(
    dir: &Path,
    file: &str,
    title: &str,
    caption: String,
    size: (u32, u32),
    draw: impl FnOnce(&mut [u8]) -> Result<(), String>,
) -> Result<Figure, ReportError> {
    draw_png(&dir.join(file), size, draw)?;
    Ok(Figure {
        file: file.to_owned(),
        title: title.to_owned(),
        caption,
        size,
    })
}

fn capitalised(text: &str) -> String {
    let mut chars = text.chars();
    chars
        .next()
        .map(|c| c.to_uppercase().chain(chars).collect())
        .unwrap_or_default()
}
