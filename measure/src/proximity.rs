//! The safety measurement: the closest pair of vehicles in a frame, and the pairs closer
//! than the safety radius, without looking at all N² pairs.
//!
//! Two ways, with the same answer bit for bit. The sweep along x: points are sorted by x
//! (the order from the previous frame is nearly sorted, so the sort is close to linear); a
//! pair is examined only while its x-gap is below the cut-off, which is the larger of the
//! best distance so far and the safety radius. The grid: the points filed in cubes a
//! little wider than the last frame's closest distance (at least the safety radius), and
//! only pairs in neighbouring cubes examined; if no pair comes within the cube edge, the
//! frame falls back on the sweep. Among pairs at exactly the closest distance the sweep
//! reports the first it examines, so the grid keeps the sweep's order (sorted every frame
//! as the sweep would) and picks the same one.
//!
//! The sweep is the faster on spread fleets, a thousand vehicles on a plane included
//! (measured: `cargo bench -p swarm-supervisor --bench in_process -- proximity`), but
//! examines nearly all pairs when many vehicles share an x (a column along y, a stack):
//! a large fleet whose last sweep examined more than [`GRID_WHEN_PAIRS_PER_VEHICLE`]
//! pairs per vehicle is measured by the grid instead.

use swarm_schemas::grid::Grid;

/// Fleets at least this large may use the grid (after their first frame).
pub const GRID_FROM_VEHICLES: usize = 64;

/// Pairs per vehicle the last sweep examined beyond which the grid measures the next
/// frame (the grid examines about 27 cubes' worth).
pub const GRID_WHEN_PAIRS_PER_VEHICLE: u64 = 32;

/// How much wider than the last frame's closest distance the grid's cubes are: vehicles
/// rarely close in faster than this from one frame to the next.
const GROWTH: f64 = 1.01;

/// Closest pair in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestPair {
    pub distance: f64,
    pub pair: [u32; 2],
}

/// Reusable sweep over the positions of a frame; allocates only while it grows.
#[derive(Debug, Default)]
pub struct Sweep {
    order: Vec<u32>,
    /// Pairs closer than the radius given to [`Sweep::scan`], lower id first, sorted.
    pub close: Vec<[u32; 2]>,
    /// The last frame's closest distance, which sizes the grid's cubes.
    last: Option<f64>,
    grid: Grid,
    /// Per point, its place in `order`.
    rank: Vec<u32>,
    candidates: Vec<u32>,
    /// Fleets from this size use the grid ([`GRID_FROM_VEHICLES`] unless set).
    grid_from: Option<usize>,
    /// Pairs the last sweep examined.
    examined: u64,
    /// Use the grid however spread the fleet ([`Sweep::with_grid_from`]).
    always_grid: bool,
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

impl Sweep {
    /// The closest pair among `positions` (None for fewer than two), and in `self.close`
    /// every pair closer than `radius`.
    pub fn scan(&mut self, positions: &[[f64; 3]], radius: f64) -> Option<ClosestPair> {
        if self.order.len() != positions.len() {
            self.order.clear();
            self.order.extend(0..positions.len() as u32);
            self.last = None;
        }
        self.order.sort_unstable_by(|&a, &b| {
            positions[a as usize][0].total_cmp(&positions[b as usize][0])
        });
        let grid_from = self.grid_from.unwrap_or(GRID_FROM_VEHICLES);
        let crowded = self.always_grid
            || self.examined > GRID_WHEN_PAIRS_PER_VEHICLE * positions.len() as u64;
        let best = match self.last {
            Some(last) if positions.len() >= grid_from && crowded => self
                .scan_grid(positions, radius, last)
                .or_else(|| self.sweep(positions, radius)),
            _ => self.sweep(positions, radius),
        };
        self.last = best
            .map(|b| b.distance)
            .filter(|d| d.is_finite() && *d > 0.0);
        best
    }

    /// A sweep that uses the grid from fleets of `vehicles`, however spread (to compare
    /// the two).
    pub fn with_grid_from(vehicles: usize) -> Self {
        Sweep {
            grid_from: Some(vehicles),
            always_grid: true,
            ..Sweep::default()
        }
    }

    /// The grid's answer with cubes sized from `last`, or `None` when no pair comes
    /// within the cube edge (or a position is not finite, where the sweep's answer
    /// depends on the order it meets the NaNs).
    fn scan_grid(&mut self, positions: &[[f64; 3]], radius: f64, last: f64) -> Option<ClosestPair> {
        if !positions.iter().flatten().all(|x| x.is_finite()) {
            return None;
        }
        let edge = (last * GROWTH).max(radius);
        self.grid.build(edge, positions.iter().copied());
        self.rank.clear();
        self.rank.resize(positions.len(), 0);
        for (k, &i) in self.order.iter().enumerate() {
            self.rank[i as usize] = k as u32;
        }
        self.close.clear();
        let mut best: Option<(f64, [u32; 2], [u32; 2])> = None;
        for (i, p) in positions.iter().enumerate() {
            self.grid.candidates(p, &mut self.candidates);
            for &j in &self.candidates {
                if j as usize <= i {
                    continue;
                }
                let d = distance(p, &positions[j as usize]);
                let pair = [i as u32, j];
                if d < radius {
                    self.close.push(pair);
                }
                // The sweep's order of examination: by the place of the pair's first
                // point in `order`, then of its second.
                let (a, b) = (self.rank[i], self.rank[j as usize]);
                let seen = [a.min(b), a.max(b)];
                if best.is_none_or(|(bd, _, bs)| d < bd || (d == bd && seen < bs)) {
                    best = Some((d, pair, seen));
                }
            }
        }
        let (distance, pair, _) = best.filter(|(d, _, _)| *d <= edge)?;
        self.close.sort_unstable();
        Some(ClosestPair { distance, pair })
    }

    /// The sweep's answer.
    fn sweep(&mut self, positions: &[[f64; 3]], radius: f64) -> Option<ClosestPair> {
        self.close.clear();
        self.examined = 0;
        let mut best: Option<ClosestPair> = None;
        for (k, &i) in self.order.iter().enumerate() {
            let p = &positions[i as usize];
            for &j in &self.order[k + 1..] {
                let q = &positions[j as usize];
                let cutoff = best.map_or(f64::INFINITY, |b| b.distance).max(radius);
                if q[0] - p[0] > cutoff {
                    break;
                }
                self.examined += 1;
                let d = distance(p, q);
                let pair = [i.min(j), i.max(j)];
                if d < radius {
                    self.close.push(pair);
                }
                if best.is_none_or(|b| d < b.distance) {
                    best = Some(ClosestPair { distance: d, pair });
                }
            }
        }
        self.close.sort_unstable();
        best
    }
}

#[cfg(test)]
mod tests;
