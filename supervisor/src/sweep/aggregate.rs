//! What a sweep's runs add up to: per cell of link settings over its seeds (for
//! `sweep.json`), and per latency × loss over seeds and jitter (for the heat maps and the
//! table).

use serde::{Deserialize, Serialize};

use super::grid::{Grid, Point};
use super::results::Row;

/// Some runs, summed up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    pub runs: usize,
    /// Runs whose row says `ok`.
    pub ok: usize,
    /// The smallest closest approach of any run (`None` for a single vehicle).
    pub worst_min_distance_m: Option<f64>,
    /// Mean over the runs of each run's worst final position error.
    pub mean_final_error_max_m: f64,
}

impl Stats {
    /// The stats of `rows`, at least one.
    fn of<'a>(rows: impl Iterator<Item = &'a Row>) -> Stats {
        let mut stats = Stats {
            runs: 0,
            ok: 0,
            worst_min_distance_m: None,
            mean_final_error_max_m: 0.0,
        };
        for row in rows {
            stats.runs += 1;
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

/// One cell of link settings in `sweep.json`: its runs over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    pub latency_s: Option<f64>,
    pub jitter_s: Option<f64>,
    pub loss: Option<f64>,
    pub runs: usize,
    pub ok_share: f64,
    pub worst_min_distance_m: Option<f64>,
    pub mean_final_error_max_m: f64,
}

/// The cells of link settings that have runs, in grid order.
pub fn cells(grid: &Grid, runs: &[(Point, Row)]) -> Vec<Cell> {
    let (nj, nl) = (grid.jitter_s.level_count(), grid.loss.level_count());
    let groups = group(runs, grid.latency_s.level_count() * nj * nl, |p| {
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
                ok_share: stats.ok_share(),
                worst_min_distance_m: stats.worst_min_distance_m,
                mean_final_error_max_m: stats.mean_final_error_max_m,
            })
        })
        .collect()
}

/// Stats per latency × loss, over seeds and jitter: `stats[latency][loss]`, `None`
/// where no run is.
pub fn by_latency_and_loss(grid: &Grid, runs: &[(Point, Row)]) -> Vec<Vec<Option<Stats>>> {
    let nl = grid.loss.level_count();
    let flat = group(runs, grid.latency_s.level_count() * nl, |p| {
        p.latency * nl + p.loss
    });
    flat.chunks(nl).map(<[_]>::to_vec).collect()
}

/// What a latency × loss cell aggregates over: `3 seeds`, `3 seeds × 2 jitters`.
pub fn over(grid: &Grid) -> String {
    let plural = |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
    let seeds = plural(grid.seeds.len(), "seed");
    match grid.jitter_s.level_count() {
        1 => seeds,
        n => format!("{seeds} × {}", plural(n, "jitter")),
    }
}

/// The stats of the runs with each key in 0..keys.
fn group(runs: &[(Point, Row)], keys: usize, key: impl Fn(&Point) -> usize) -> Vec<Option<Stats>> {
    (0..keys)
        .map(|k| {
            let mut rows = runs
                .iter()
                .filter(|(p, _)| key(p) == k)
                .map(|(_, r)| r)
                .peekable();
            rows.peek().is_some().then(|| Stats::of(rows))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::grid::Axis;

    fn row(distance: f64, error: f64, ok: bool) -> Row {
        Row {
            latency_s: None,
            jitter_s: None,
            loss: None,
            seed: 0,
            min_distance_m: Some(distance),
            collisions: 0,
            crashed: 0,
            final_error_max_m: error,
            final_error_mean_m: error,
            ok,
        }
    }

    use crate::overrides::LinkChannel;

    #[test]
    fn cells_take_the_worst_distance_and_the_mean_error_over_seeds() {
        let grid = Grid {
            links: LinkChannel::DEFAULT.to_vec(),
            latency_s: Axis::Swept(vec![0.0, 0.01]),
            jitter_s: Axis::Scenario(Some(0.0)),
            loss: Axis::Swept(vec![0.0, 0.5]),
            seeds: vec![1, 2],
        };
        let rows = [
            row(1.0, 0.01, true),
            row(0.8, 0.03, true),
            row(0.9, 0.02, true),
            row(0.2, 0.2, false),
        ];
        // Latency 0.01 s, loss 0.5 only: the last cell of the grid.
        let runs: Vec<(Point, Row)> = (0..4)
            .map(|i| (grid.point(4 + i), rows[i].clone()))
            .collect();
        let cells = cells(&grid, &runs);
        assert_eq!(cells.len(), 2);
        assert_eq!((cells[0].latency_s, cells[0].loss), (Some(0.01), Some(0.0)));
        assert_eq!(cells[0].worst_min_distance_m, Some(0.8));
        assert!((cells[0].mean_final_error_max_m - 0.02).abs() < 1e-15);
        assert_eq!(
            (cells[1].ok_share, cells[1].worst_min_distance_m),
            (0.5, Some(0.2))
        );
        let map = by_latency_and_loss(&grid, &runs);
        assert_eq!(map[0], vec![None, None]);
        assert_eq!(map[1][1].unwrap().runs, 2);
    }
}
