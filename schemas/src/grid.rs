//! A uniform grid over the positions of a frame, for finding who is near whom without
//! looking at all N² pairs: the box around the points is cut into cubes of edge a little
//! over the search radius, each point is filed under its cube, and a point's candidates
//! are the points of the 27 cubes around it, every point within the radius among them.
//!
//! The grid only narrows the search: callers apply their own distance test to the
//! candidates and sort what passes by index, so a caller that went through the whole
//! frame in index order finds the same points in the same order, bit for bit. A point
//! with a non-finite coordinate is filed nowhere: it is no one's candidate and has none,
//! as no finite distance test can pass with it.
//!
//! Cubes are numbered x fastest, so the three cubes of a row of the 27 are one run of
//! the points filed by a counting sort: a query is at most nine slices. A box too large
//! for the fleet (a vehicle far from the others) takes wider cubes, which only adds
//! candidates. After the first frame of a fleet, building and querying allocate nothing.

/// How much wider than the radius a cube is: a pair within the radius (as any caller's
/// rounding computes it) then never lies two cubes apart.
const MARGIN: f64 = 1.0 + 1e-6;

/// A grid of points filed by cube; reused frame after frame.
#[derive(Debug, Clone, Default)]
pub struct Grid {
    /// Every point is a candidate of every other (no usable radius).
    everyone: bool,
    /// The corner of the box, m.
    origin: [f64; 3],
    /// 1 / cube edge.
    inverse_edge: f64,
    /// Cubes along x, y, z.
    dims: [usize; 3],
    /// Per cube, where its points start in `entries`; one more entry than cubes.
    starts: Vec<u32>,
    /// The point indices by cube, ascending within a cube.
    entries: Vec<u32>,
    /// Per point, its cube; `u32::MAX` for a point filed nowhere.
    cubes: Vec<u32>,
}

/// Cubes a grid may have per point filed (and 64 more): the memory of `starts`.
const CUBES_PER_POINT: usize = 16;

impl Grid {
    /// An empty grid; [`Grid::build`] fills it.
    pub fn new() -> Self {
        Grid::default()
    }

    /// Files `positions` (point `i` is the `i`-th) in cubes for a search radius of
    /// `radius` m. A radius that is not a positive finite number makes every point a
    /// candidate of every other.
    pub fn build(
        &mut self,
        radius: f64,
        positions: impl ExactSizeIterator<Item = [f64; 3]> + Clone,
    ) {
        let n = positions.len();
        let mut edge = radius * MARGIN;
        self.everyone = !(edge.is_finite() && edge > 0.0 && (1.0 / edge).is_finite());
        self.cubes.clear();
        self.entries.clear();
        self.starts.clear();
        if self.everyone {
            self.cubes.resize(n, 0);
            return;
        }
        let (mut low, mut high) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in positions
            .clone()
            .filter(|p| p.iter().all(|x| x.is_finite()))
        {
            for k in 0..3 {
                low[k] = low[k].min(p[k]);
                high[k] = high[k].max(p[k]);
            }
        }
        if low[0] > high[0] {
            // No finite point: none is filed.
            low = [0.0; 3];
            high = [0.0; 3];
        }
        let limit = (CUBES_PER_POINT * n + 64) as f64;
        let extent = [high[0] - low[0], high[1] - low[1], high[2] - low[2]];
        let count = |edge: f64| extent.map(|e| (e / edge).floor() + 1.0);
        while edge.is_finite() && count(edge).iter().product::<f64>() > limit {
            edge *= 2.0;
        }
        if !(edge.is_finite() && extent.iter().all(|e| e.is_finite())) {
            // Points spread over more than f64 spans: no cubes.
            self.everyone = true;
            self.cubes.resize(n, 0);
            return;
        }
        self.origin = low;
        self.inverse_edge = 1.0 / edge;
        self.dims = count(edge).map(|d| d as usize);
        let cubes = self.dims.iter().product::<usize>();
        self.starts.resize(cubes + 1, 0);
        for p in positions {
            let cube = self.cube_of(&p).map_or(u32::MAX, |c| self.index(c) as u32);
            self.cubes.push(cube);
            if cube != u32::MAX {
                self.starts[cube as usize + 1] += 1;
            }
        }
        for c in 0..cubes {
            self.starts[c + 1] += self.starts[c];
        }
        self.entries.resize(self.starts[cubes] as usize, 0);
        // Filed in index order, `starts[c]` serving as cube c's cursor, then restored.
        for (i, &c) in self.cubes.iter().enumerate() {
            if c != u32::MAX {
                let slot = &mut self.starts[c as usize];
                self.entries[*slot as usize] = i as u32;
                *slot += 1;
            }
        }
        for c in (0..cubes).rev() {
            self.starts[c + 1] = self.starts[c];
        }
        self.starts[0] = 0;
    }

    /// The cube coordinates of `p` (possibly outside the box); `None` if a coordinate
    /// is not finite.
    fn cube_of(&self, p: &[f64; 3]) -> Option<[i64; 3]> {
        if !p.iter().all(|x| x.is_finite()) {
            return None;
        }
        Some([0, 1, 2].map(|k| ((p[k] - self.origin[k]) * self.inverse_edge).floor() as i64))
    }

    /// The number of cube `c` (inside the box).
    fn index(&self, c: [i64; 3]) -> usize {
        let [x, y, z] = c.map(|v| v.max(0) as usize);
        let [nx, ny, nz] = self.dims;
        (z.min(nz - 1) * ny + y.min(ny - 1)) * nx + x.min(nx - 1)
    }

    /// Points filed.
    pub fn len(&self) -> usize {
        self.cubes.len()
    }

    /// Whether no point is filed.
    pub fn is_empty(&self) -> bool {
        self.cubes.is_empty()
    }

    /// Into `out` (cleared first), each once, in no particular order: the indices of
    /// the points filed in the 27 cubes around `p`, a superset of the points within the
    /// radius of `p` (`p`'s own point among them if `p` is a filed position). Allocates
    /// only while `out` grows.
    pub fn candidates(&self, p: &[f64; 3], out: &mut Vec<u32>) {
        out.clear();
        if self.everyone {
            out.extend(0..self.len() as u32);
            return;
        }
        let Some(c) = self.cube_of(p) else {
            return;
        };
        // The cubes around c that lie in the box, per axis.
        let span = |k: usize| {
            let (from, to) = (c[k] - 1, c[k] + 1);
            (from.max(0), to.min(self.dims[k] as i64 - 1))
        };
        let ((x0, x1), (y0, y1), (z0, z1)) = (span(0), span(1), span(2));
        if x0 > x1 {
            return;
        }
        for z in z0..=z1 {
            for y in y0..=y1 {
                let first = self.index([x0, y, z]);
                let last = self.index([x1, y, z]);
                let (from, to) = (self.starts[first], self.starts[last + 1]);
                out.extend_from_slice(&self.entries[from as usize..to as usize]);
            }
        }
    }

    /// Into `out` (cleared first), ascending: the points of `positions` (as filed) other
    /// than `index` within `radius` of point `index`, `radius` at most the grid's;
    /// `scratch` holds the candidates. The squared distance is compared with the squared
    /// radius, as the sensing layer does.
    pub fn within(
        &self,
        positions: &[[f64; 3]],
        index: usize,
        radius: f64,
        scratch: &mut Vec<u32>,
        out: &mut Vec<u32>,
    ) {
        self.candidates(&positions[index], scratch);
        out.clear();
        let p = &positions[index];
        out.extend(scratch.iter().copied().filter(|&j| {
            j as usize != index && distance_squared(p, &positions[j as usize]) <= radius * radius
        }));
        out.sort_unstable();
    }
}

/// ‖a − b‖².
pub fn distance_squared(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

/// The all-pairs answer [`Grid::within`] must give: every point other than `index`
/// within `radius`, ascending.
pub fn within_brute_force(positions: &[[f64; 3]], index: usize, radius: f64, out: &mut Vec<u32>) {
    out.clear();
    let p = &positions[index];
    out.extend((0..positions.len() as u32).filter(|&j| {
        j as usize != index && distance_squared(p, &positions[j as usize]) <= radius * radius
    }));
}

#[cfg(test)]
mod tests;
