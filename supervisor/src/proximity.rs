//! The safety measurement: the closest pair of vehicles in a frame, and the pairs closer
//! than the safety radius, by a sweep along x instead of all N² pairs.
//!
//! Points are sorted by x (the order from the previous frame is nearly sorted, so the sort
//! is close to linear); a pair is examined only while its x-gap is below the cut-off,
//! which is the larger of the best distance so far and the safety radius.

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
        }
        self.order.sort_unstable_by(|&a, &b| {
            positions[a as usize][0].total_cmp(&positions[b as usize][0])
        });
        self.close.clear();
        let mut best: Option<ClosestPair> = None;
        for (k, &i) in self.order.iter().enumerate() {
            let p = &positions[i as usize];
            for &j in &self.order[k + 1..] {
                let q = &positions[j as usize];
                let cutoff = best.map_or(f64::INFINITY, |b| b.distance).max(radius);
                if q[0] - p[0] > cutoff {
                    break;
                }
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
mod tests {
    use super::*;

    /// The all-pairs answer, to check the sweep against.
    fn brute_force(positions: &[[f64; 3]], radius: f64) -> (ClosestPair, Vec<[u32; 2]>) {
        let mut best = ClosestPair {
            distance: f64::INFINITY,
            pair: [0, 0],
        };
        let mut close = Vec::new();
        for i in 0..positions.len() {
            for j in i + 1..positions.len() {
                let d = distance(&positions[i], &positions[j]);
                if d < best.distance {
                    best = ClosestPair {
                        distance: d,
                        pair: [i as u32, j as u32],
                    };
                }
                if d < radius {
                    close.push([i as u32, j as u32]);
                }
            }
        }
        (best, close)
    }

    #[test]
    fn sweep_agrees_with_all_pairs() {
        // A deterministic scatter of 300 points in a 20 m cube, several frames.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut sweep = Sweep::default();
        for _ in 0..5 {
            let positions: Vec<[f64; 3]> = (0..300)
                .map(|_| [20.0 * next(), 20.0 * next(), 20.0 * next()])
                .collect();
            let found = sweep.scan(&positions, 1.0).unwrap();
            let (expected, close) = brute_force(&positions, 1.0);
            assert_eq!(found, expected);
            assert_eq!(sweep.close, close);
        }
    }

    #[test]
    fn fewer_than_two_vehicles_have_no_pair() {
        assert_eq!(Sweep::default().scan(&[[0.0; 3]], 0.3), None);
    }
}
