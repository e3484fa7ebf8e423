//! What a sweep's runs add up to: per cell of link settings over its seeds (for
//! `sweep.json`), per latency × loss over seeds and jitter (for the heat maps and the
//! table), and over the whole sweep, the share of runs collision-free, crash-free,
//! converged and ok with a binomial confidence interval (a Monte-Carlo's result).

use serde::{Deserialize, Serialize};

use super::grid::{Point, SweepGrid};
use super::results::Row;

/// Some runs, summed up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    pub runs: usize,
    /// Runs with no collision.
    pub collision_free: usize,
    /// Runs in which every agent completed (no crash, no divergence).
    pub crash_free: usize,
    /// Runs whose worst final error is within the limit.
    pub converged: usize,
    /// Runs whose row says `ok`: all three.
    pub ok: usize,
    /// The smallest closest approach of any run (`None` for a single vehicle).
    pub worst_min_distance_m: Option<f64>,
    /// Mean over the runs of each run's worst final position error.
    pub mean_final_error_max_m: f64,
}

impl Stats {
    /// The stats of `rows`, at least one, a run converged when its worst final error is
    /// at most `limit_m` (a NaN error is not).
    fn of<'a>(rows: impl Iterator<Item = &'a Row>, limit_m: f64) -> Stats {
        let mut stats = Stats {
            runs: 0,
            collision_free: 0,
            crash_free: 0,
            converged: 0,
            ok: 0,
            worst_min_distance_m: None,
            mean_final_error_max_m: 0.0,
        };
        for row in rows {
            stats.runs += 1;
            stats.collision_free += usize::from(row.collisions == 0);
            stats.crash_free += usize::from(row.crashed == 0);
            stats.converged += usize::from(row.final_error_max_m <= limit_m);
            stats.ok += usize::from(row.ok);
            stats.mean_final_error_max_m += row.final_error_max_m;
            if let Some(d) = row.min_distance_m {
                stats.worst_min_distance_m =
                    Some(stats.worst_min_distance_m.map_or(d, |w| w.min(d)));
            }
        }
        stats.mean_final_error_max_m /= stats.runs as f64;
        stats
    }

    /// Share of the runs that are ok, in [0, 1].
    pub fn ok_share(&self) -> f64 {
        self.ok as f64 / self.runs as f64
    }
}

/// How many of some runs meet a criterion, as a share with its 95 % Wilson score
/// interval: the range of true probabilities the count is consistent with, which stays
/// inside [0, 1] and is not empty at 0 or all runs (200 of 200: 98.1–100 %).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Share {
    pub count: usize,
    pub runs: usize,
    /// count / runs.
    pub share: f64,
    pub lower_95: f64,
    pub upper_95: f64,
}

/// z of a two-sided 95 % normal interval.
const Z_95: f64 = 1.959_963_984_540_054;

impl Share {
    /// `count` of `runs`, at least one run.
    pub fn new(count: usize, runs: usize) -> Share {
        let (k, n) = (count as f64, runs as f64);
        let p = k / n;
        let z2 = Z_95 * Z_95;
        let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
        let half = Z_95 / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
        Share {
            count,
            runs,
            share: p,
            lower_95: (centre - half).max(0.0),
            upper_95: (centre + half).min(1.0),
        }
    }
}

/// The whole sweep's runs (a shard's, in a shard's directory): what share is
/// collision-free, crash-free, converged (final error within
/// `expect.final_position_error_m`) and ok (all three), and the worst closest approach.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Totals {
    pub runs: usize,
    pub collision_free: Share,
    pub crash_free: Share,
    pub converged: Share,
    pub ok: Share,
    pub worst_min_distance_m: Option<f64>,
    /// Cells of link settings with more than one run (seeds), and how many of them gave
    /// one outcome for every seed ([`same_outcome`]): there the seeds are one sample, not
    /// several, and the shares above count it several times.
    #[serde(default)]
    pub cells_with_seeds: usize,
    #[serde(default)]
    pub cells_of_one_outcome: usize,
}

/// Whether `a` and `b` are the same outcome: bit-equal closest approach and final errors,
/// equal collision and crash counts (a seed that changes nothing in the scenario).
pub fn same_outcome(a: &Row, b: &Row) -> bool {
    a.min_distance_m.map(f64::to_bits) == b.min_distance_m.map(f64::to_bits)
        && a.final_error_max_m.to_bits() == b.final_error_max_m.to_bits()
        && a.final_error_mean_m.to_bits() == b.final_error_mean_m.to_bits()
        && a.collisions == b.collisions
        && a.crashed == b.crashed
}

/// The totals of `runs`, `None` without any; converged within `limit_m`.
pub fn totals(runs: &[(Point, Row)], limit_m: f64) -> Option<Totals> {
    if runs.is_empty() {
        return None;
    }
    let s = Stats::of(runs.iter().map(|(_, row)| row), limit_m);
    let share = |count| Share::new(count, s.runs);
    // The runs of each cell (one latency, jitter and loss) side by side.
    let mut by_cell: Vec<&(Point, Row)> = runs.iter().collect();
    by_cell.sort_by_key(|(p, _)| (p.latency, p.jitter, p.loss));
    let cell_of = |(p, _): &&(Point, Row)| (p.latency, p.jitter, p.loss);
    let seeded = by_cell
        .chunk_by(|a, b| cell_of(a) == cell_of(b))
        .filter(|rows| rows.len() > 1);
    let cells_with_seeds = seeded.clone().count();
    let cells_of_one_outcome = seeded
        .filter(|rows| rows.iter().all(|(_, r)| same_outcome(r, &rows[0].1)))
        .count();
    Some(Totals {
        runs: s.runs,
        collision_free: share(s.collision_free),
        crash_free: share(s.crash_free),
        converged: share(s.converged),
        ok: share(s.ok),
        worst_min_distance_m: s.worst_min_distance_m,
        cells_with_seeds,
        cells_of_one_outcome,
    })
}

/// One cell of link settings in `sweep.json`: its runs over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    pub latency_s: Option<f64>,
    pub jitter_s: Option<f64>,
    pub loss: Option<f64>,
    pub runs: usize,
    /// Runs with no collision, with no vehicle crashed, converged (as [`Totals`]).
    pub collision_free: usize,
    pub crash_free: usize,
    pub converged: usize,
    pub ok_share: f64,
    pub worst_min_distance_m: Option<f64>,
    pub mean_final_error_max_m: f64,
}

/// The cells of link settings that have runs, in grid order; converged within
/// `limit_m`.
pub fn cells(grid: &SweepGrid, runs: &[(Point, Row)], limit_m: f64) -> Vec<Cell> {
    let (nj, nl) = (grid.jitter_s.level_count(), grid.loss.level_count());
    let groups = group(runs, grid.latency_s.level_count() * nj * nl, limit_m, |p| {
        (p.latency * nj + p.jitter) * nl + p.loss
    });
    groups
        .into_iter()
        .enumerate()
        .filter_map(|(key, stats)| {
            let stats = stats?;
            let (latency, jitter, loss) = (key / (nj * nl), key / nl % nj, key % nl);
            Some(Cell {
                latency_s: grid.latency_s.value(latency),
                jitter_s: grid.jitter_s.value(jitter),
                loss: grid.loss.value(loss),
                runs: stats.runs,
                collision_free: stats.collision_free,
                crash_free: stats.crash_free,
                converged: stats.converged,
                ok_share: stats.ok_share(),
                worst_min_distance_m: stats.worst_min_distance_m,
                mean_final_error_max_m: stats.mean_final_error_max_m,
            })
        })
        .collect()
}

/// Stats per latency × loss, over seeds and jitter: `stats[latency][loss]`, `None`
/// where no run is; converged within `limit_m`.
pub fn by_latency_and_loss(
    grid: &SweepGrid,
    runs: &[(Point, Row)],
    limit_m: f64,
) -> Vec<Vec<Option<Stats>>> {
    let nl = grid.loss.level_count();
    let flat = group(runs, grid.latency_s.level_count() * nl, limit_m, |p| {
        p.latency * nl + p.loss
    });
    flat.chunks(nl).map(<[_]>::to_vec).collect()
}

/// What a latency × loss cell aggregates over: `3 seeds`, `3 seeds × 2 jitters`.
pub fn over(grid: &SweepGrid) -> String {
    let plural = |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
    let seeds = plural(grid.seeds.len(), "seed");
    match grid.jitter_s.level_count() {
        1 => seeds,
        n => format!("{seeds} × {}", plural(n, "jitter")),
    }
}

/// The stats of the runs with each key in 0..keys.
fn group(
    runs: &[(Point, Row)],
    keys: usize,
    limit_m: f64,
    key: impl Fn(&Point) -> usize,
) -> Vec<Option<Stats>> {
    (0..keys)
        .map(|k| {
            let mut rows = runs
                .iter()
                .filter(|(p, _)| key(p) == k)
                .map(|(_, r)| r)
                .peekable();
            rows.peek().is_some().then(|| Stats::of(rows, limit_m))
        })
        .collect()
}

#[cfg(test)]
mod tests;
