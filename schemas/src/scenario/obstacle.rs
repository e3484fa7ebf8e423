//! Obstacles of a scenario: vertical cylinders standing on the ground, written one by one
//! or generated as a seeded grid (thesis §4.6.3 case 6), and the distance from a point to
//! their surface that the avoidance term (4.168) and the supervisor measure.

use serde::{Deserialize, Serialize};

/// One `[[obstacles]]` entry of a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A single vertical cylinder.
    Cylinder(Cylinder),
    /// A seeded grid of cylinders.
    Grid(ObstacleGrid),
}

/// `rows × columns` cylinders on a square lattice: cylinder (r, c) stands at
/// `origin_m + [c·spacing_m, r·spacing_m]`, with radius drawn from U(0, max_radius_m) and
/// height from U(0, max_height_m), in row-major order, radius first, from a generator
/// seeded with `seed` (the thesis's `rand(1)`, `rand(6)`). The expansion is part of this
/// crate, so the same file gives the same obstacles on every machine and release.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleGrid {
    /// 1 to 100.
    pub rows: usize,
    /// 1 to 100.
    pub columns: usize,
    /// m: in [0.01, 1000], more than twice `max_radius_m`.
    pub spacing_m: f64,
    /// North and east of cylinder (0, 0), m: each in [-10 000, 10 000].
    pub origin_m: [f64; 2],
    /// m: in [0.01, 1000].
    pub max_radius_m: f64,
    /// m: in [0.01, 1000].
    pub max_height_m: f64,
    /// Any.
    pub seed: u64,
}

/// A vertical cylinder standing on the ground: its axis at `centre_m` (north, east), its
/// solid from z = 0 up to z = −height_m (NED).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    /// m: each in [-10 000, 10 000].
    pub centre_m: [f64; 2],
    /// m: in [0.01, 1000].
    pub radius_m: f64,
    /// m: in [0.01, 1000].
    pub height_m: f64,
}

impl Cylinder {
    /// Signed distance from `p` (NED, m) to the cylinder's surface: positive outside,
    /// negative inside (minus the depth of penetration), zero on the surface.
    pub fn surface_distance(&self, p: [f64; 3]) -> f64 {
        let radial = (p[0] - self.centre_m[0]).hypot(p[1] - self.centre_m[1]) - self.radius_m;
        // Below the bottom (z > 0) or above the top (z < −h) is outside vertically.
        let vertical = (-self.height_m - p[2]).max(p[2]);
        if radial > 0.0 && vertical > 0.0 {
            radial.hypot(vertical)
        } else {
            radial.max(vertical)
        }
    }
}

impl ObstacleSpec {
    /// The cylinders this entry stands for.
    pub fn cylinders(&self) -> Vec<Cylinder> {
        match self {
            ObstacleSpec::Cylinder(c) => vec![*c],
            ObstacleSpec::Grid(g) => g.cylinders(),
        }
    }
}

impl ObstacleGrid {
    /// The grid's cylinders, in row-major order.
    pub fn cylinders(&self) -> Vec<Cylinder> {
        let mut rng = SplitMix64(self.seed);
        (0..self.rows * self.columns)
            .map(|k| {
                let (row, col) = (k / self.columns, k % self.columns);
                let radius_m = self.max_radius_m * rng.unit();
                let height_m = self.max_height_m * rng.unit();
                Cylinder {
                    centre_m: [
                        self.origin_m[0] + col as f64 * self.spacing_m,
                        self.origin_m[1] + row as f64 * self.spacing_m,
                    ],
                    radius_m,
                    height_m,
                }
            })
            .collect()
    }
}

/// SplitMix64 (Steele, Lea, Flood 2014): tiny, fixed forever, good enough for a layout
/// (obstacle grids, random starts and formations).
pub(super) struct SplitMix64(pub(super) u64);

impl SplitMix64 {
    pub(super) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub(super) fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests;
