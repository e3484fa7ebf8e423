//! `results.csv`: one row per run of a sweep, in grid order, and reading it back for
//! `swarm sweep merge`. Numbers are written in Rust's shortest round-trip form, so a row
//! read back and written again is the same text.

use std::fmt::Write as _;
use std::path::Path;

use swarm_schemas::summary::Summary;

use super::grid::{Point, SweepGrid};

/// The header of `results.csv`.
pub const HEADER: &str = "latency_s,jitter_s,loss,seed,min_distance_m,collisions,crashed,final_error_max_m,final_error_mean_m,ok";

/// The result of one run of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The point's link settings; empty in the file when the scenario's own setting is
    /// not one number (see [`super::grid::Axis::Scenario`]).
    pub latency_s: Option<f64>,
    pub jitter_s: Option<f64>,
    pub loss: Option<f64>,
    pub seed: u64,
    /// Closest approach of two vehicles (empty for a single vehicle).
    pub min_distance_m: Option<f64>,
    /// Times a pair came closer than the safety radius.
    pub collisions: u64,
    /// Vehicles whose agent did not complete the run, a crashed vehicle and one whose
    /// state diverged included (`AgentOutcome::outcome` other than `completed`).
    pub crashed: u64,
    /// Final distance from the reference: the worst vehicle's, and the mean over vehicles.
    pub final_error_max_m: f64,
    pub final_error_mean_m: f64,
    /// No collision, nothing crashed, and `final_error_max_m` within the scenario's
    /// `expect.final_position_error_m`.
    pub ok: bool,
}

impl Row {
    /// The row of point `p`'s run, judged against the final error `limit_m`.
    pub fn new(grid: &SweepGrid, p: &Point, summary: &Summary, limit_m: f64) -> Row {
        let crashed = summary
            .agents
            .iter()
            .filter(|a| !a.outcome.is_completed())
            .count() as u64;
        let error = summary.final_position_error_m;
        Row {
            latency_s: grid.latency_s.value(p.latency),
            jitter_s: grid.jitter_s.value(p.jitter),
            loss: grid.loss.value(p.loss),
            seed: summary.seed,
            min_distance_m: summary.min_inter_agent_distance_m,
            collisions: summary.collisions,
            crashed,
            final_error_max_m: error.max,
            final_error_mean_m: error.mean,
            ok: summary.collisions == 0 && crashed == 0 && error.max <= limit_m,
        }
    }

    pub(crate) fn to_line(&self) -> String {
        let cell = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
        format!(
            "{},{},{},{},{},{},{},{},{},{}",
            cell(self.latency_s),
            cell(self.jitter_s),
            cell(self.loss),
            self.seed,
            cell(self.min_distance_m),
            self.collisions,
            self.crashed,
            self.final_error_max_m,
            self.final_error_mean_m,
            self.ok
        )
    }

    pub(crate) fn from_line(line: &str) -> Result<Row, String> {
        let cells: Vec<&str> = line.split(',').collect();
        let [
            latency,
            jitter,
            loss,
            seed,
            distance,
            collisions,
            crashed,
            max,
            mean,
            ok,
        ] = cells[..]
        else {
            return Err(format!("{} cells, not 10", cells.len()));
        };
        let float = |name: &str, text: &str| {
            text.parse::<f64>()
                .map_err(|_| format!("{name} `{text}` is not a number"))
        };
        let optional = |name: &str, text: &str| {
            if text.is_empty() {
                Ok(None)
            } else {
                float(name, text).map(Some)
            }
        };
        let count = |name: &str, text: &str| {
            text.parse::<u64>()
                .map_err(|_| format!("{name} `{text}` is not a count"))
        };
        Ok(Row {
            latency_s: optional("latency_s", latency)?,
            jitter_s: optional("jitter_s", jitter)?,
            loss: optional("loss", loss)?,
            seed: count("seed", seed)?,
            min_distance_m: optional("min_distance_m", distance)?,
            collisions: count("collisions", collisions)?,
            crashed: count("crashed", crashed)?,
            final_error_max_m: float("final_error_max_m", max)?,
            final_error_mean_m: float("final_error_mean_m", mean)?,
            ok: ok
                .parse()
                .map_err(|_| format!("ok `{ok}` is neither true nor false"))?,
        })
    }
}

/// `rows` as the text of `results.csv`.
pub fn to_csv(rows: &[Row]) -> String {
    let mut text = format!("{HEADER}\n");
    for row in rows {
        writeln!(text, "{}", row.to_line()).expect("writing to a String cannot fail");
    }
    text
}

/// The rows of a `results.csv` file; the error names the line.
pub fn read_csv(path: &Path) -> Result<Vec<Row>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let mut lines = text.lines();
    if lines.next() != Some(HEADER) {
        return Err(format!("line 1 is not the header `{HEADER}`"));
    }
    lines
        .enumerate()
        .map(|(n, line)| Row::from_line(line).map_err(|e| format!("line {}: {e}", n + 2)))
        .collect()
}

#[cfg(test)]
mod tests;
