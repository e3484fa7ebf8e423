//! The swarm metrics of a run, as swarm papers report them beside the tracking errors:
//! the fleet's order (velocity alignment), the connectivity of its sensing graph (an edge
//! between two vehicles within the sensing radius of each other: connected components
//! and the algebraic connectivity λ₂ of the graph Laplacian) and the statistics of the
//! safety margin (the closest pair's distance less the safety radius).
//!
//! Sampled at [`RATE_HZ`] of simulated time (the `/metrics` topic): a sample costs an
//! all-pairs pass and, up to [`EIGEN_MAX_VEHICLES`], an eigenvalue decomposition, which
//! every frame of a 500 Hz run would not repay. The margin comes from the safety
//! monitor's closest pair of every frame.

mod eigen;

use swarm_schemas::Scenario;
use swarm_schemas::summary::{GraphStats, MarginStats, OrderStats, SwarmMetrics};
use swarm_schemas::wire::VehicleState;

use eigen::SymmetricEigenvalues;

/// Samples per simulated second, at most (one per frame if frames are rarer).
pub const RATE_HZ: f64 = 50.0;

/// The largest fleet whose λ₂ is computed: the decomposition is O(N³).
pub const EIGEN_MAX_VEHICLES: usize = 100;

/// Below this mean speed the fleet counts as hovering and its order is not taken, m/s.
pub const MOVING_M_S: f64 = 0.05;

/// The metrics of one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricsSample {
    pub tick: u64,
    /// ‖Σ vᵢ‖ / Σ ‖vᵢ‖; `None` while the fleet hovers (mean speed below [`MOVING_M_S`]).
    pub order: Option<f64>,
    pub mean_speed_m_s: f64,
    /// Connected components of the sensing graph, and its edges.
    pub components: u32,
    pub edges: u32,
    /// λ₂ of the sensing graph's Laplacian; `None` for one vehicle or more than
    /// [`EIGEN_MAX_VEHICLES`].
    pub algebraic_connectivity: Option<f64>,
    /// Mean over the vehicles of the distance to the nearest other; `None` for one.
    pub nearest_neighbour_mean_m: Option<f64>,
}

/// Watches a run's frames and keeps its swarm metrics.
#[derive(Debug)]
pub struct MetricsMonitor {
    sensing_m: f64,
    safety_m: f64,
    /// A sample every this many ticks.
    every: u64,
    rate_hz: f64,
    /// Union–find parents of the sensing graph's vertices.
    parent: Vec<u32>,
    nearest: Vec<f64>,
    /// The sensing graph's Laplacian and the work space of its eigenvalues (empty for
    /// one vehicle or more than [`EIGEN_MAX_VEHICLES`]).
    laplacian: SymmetricEigenvalues,
    /// The sensing graph's edges at this sample and at the last λ₂, a bit per pair
    /// (i < j, bit i·n + j): λ₂ depends on the edges alone, and a formation keeps them
    /// for long stretches, so it is computed again only when they change.
    edges_now: Vec<u64>,
    edges_then: Vec<u64>,
    lambda_then: Option<f64>,
    /// The closest pair's distance at every frame so far.
    closest: Vec<f64>,
    samples: u64,
    moving: u64,
    order_sum: f64,
    connected: u64,
    components_max: u32,
    nearest_sum: f64,
    lambda_min: Option<f64>,
    last: Option<MetricsSample>,
}

impl MetricsMonitor {
    /// A monitor for `scenario`'s fleet, sensing and safety radii and control period.
    pub fn for_scenario(scenario: &Scenario) -> Self {
        let period = scenario.timing.control_period_s;
        let every = ((1.0 / (RATE_HZ * period)).round() as u64).max(1);
        let n = scenario.fleet.count;
        let eigen = if (2..=EIGEN_MAX_VEHICLES).contains(&n) {
            n
        } else {
            0
        };
        MetricsMonitor {
            sensing_m: scenario.sensing.radius_m,
            safety_m: scenario.avoidance.safety_radius_m,
            every,
            rate_hz: 1.0 / (every as f64 * period),
            parent: Vec::with_capacity(n),
            nearest: Vec::with_capacity(n),
            laplacian: SymmetricEigenvalues::new(eigen),
            edges_now: vec![0; (eigen * eigen).div_ceil(64)],
            edges_then: vec![0; (eigen * eigen).div_ceil(64)],
            lambda_then: None,
            closest: Vec::with_capacity(scenario.timing.ticks() as usize + 1),
            samples: 0,
            moving: 0,
            order_sum: 0.0,
            connected: 0,
            components_max: 0,
            nearest_sum: 0.0,
            lambda_min: None,
            last: None,
        }
    }

    /// Records the frame of `tick` and its closest pair's distance (`None` for one
    /// vehicle); returns the sample taken at this frame, if one is due.
    pub fn observe(
        &mut self,
        tick: u64,
        frame: &[VehicleState],
        closest_m: Option<f64>,
    ) -> Option<MetricsSample> {
        if let Some(d) = closest_m {
            self.closest.push(d);
        }
        if !tick.is_multiple_of(self.every) || frame.is_empty() {
            return None;
        }
        let sample = self.sample(tick, frame);
        self.samples += 1;
        if let Some(order) = sample.order {
            self.moving += 1;
            self.order_sum += order;
        }
        if sample.components == 1 {
            self.connected += 1;
        }
        self.components_max = self.components_max.max(sample.components);
        self.nearest_sum += sample.nearest_neighbour_mean_m.unwrap_or(0.0);
        if let Some(l) = sample.algebraic_connectivity {
            self.lambda_min = Some(self.lambda_min.map_or(l, |m| m.min(l)));
        }
        self.last = Some(sample);
        Some(sample)
    }

    fn sample(&mut self, tick: u64, frame: &[VehicleState]) -> MetricsSample {
        let n = frame.len();
        let (mut sum, mut speeds) = ([0.0; 3], 0.0);
        for s in frame {
            let v = s.velocity;
            sum = [sum[0] + v[0], sum[1] + v[1], sum[2] + v[2]];
            speeds += norm(v);
        }
        let mean_speed = speeds / n as f64;
        let order = (mean_speed >= MOVING_M_S).then(|| norm(sum) / speeds);

        self.parent.clear();
        self.parent.extend(0..n as u32);
        self.nearest.clear();
        self.nearest.resize(n, f64::INFINITY);
        let eigen = self.laplacian.size() == n;
        if eigen {
            self.edges_now.fill(0);
        }
        let r2 = self.sensing_m * self.sensing_m;
        let mut edges = 0;
        for i in 0..n {
            for j in i + 1..n {
                let d2 = distance_squared(frame[i].position, frame[j].position);
                let d = d2.sqrt();
                self.nearest[i] = self.nearest[i].min(d);
                self.nearest[j] = self.nearest[j].min(d);
                if d2 <= r2 {
                    edges += 1;
                    union(&mut self.parent, i as u32, j as u32);
                    if eigen {
                        let bit = i * n + j;
                        self.edges_now[bit / 64] |= 1 << (bit % 64);
                    }
                }
            }
        }
        let components = (0..n as u32)
            .filter(|&i| find(&mut self.parent, i) == i)
            .count() as u32;
        MetricsSample {
            tick,
            order,
            mean_speed_m_s: mean_speed,
            components,
            edges,
            // A split graph's λ₂ is 0 exactly; rounding would leave ±ε.
            algebraic_connectivity: match (eigen, components) {
                (false, _) => None,
                (true, 1) => self.algebraic_connectivity(n),
                (true, _) => Some(0.0),
            },
            nearest_neighbour_mean_m: (n > 1).then(|| self.nearest.iter().sum::<f64>() / n as f64),
        }
    }

    /// λ₂ of the connected graph `edges_now` of `n` vertices: the last one computed if
    /// the edges are the same.
    fn algebraic_connectivity(&mut self, n: usize) -> Option<f64> {
        if self.lambda_then.is_some() && self.edges_now == self.edges_then {
            return self.lambda_then;
        }
        let l = &mut self.laplacian.matrix;
        l.fill(0.0);
        for i in 0..n {
            for j in i + 1..n {
                let bit = i * n + j;
                if self.edges_now[bit / 64] & (1 << (bit % 64)) != 0 {
                    l[i * n + j] = -1.0;
                    l[j * n + i] = -1.0;
                    l[i * n + i] += 1.0;
                    l[j * n + j] += 1.0;
                }
            }
        }
        self.edges_then.copy_from_slice(&self.edges_now);
        self.lambda_then = fiedler_value(&mut self.laplacian);
        self.lambda_then
    }

    /// The run's metrics; `None` before the first sample.
    pub fn summary(&self) -> Option<SwarmMetrics> {
        let last = self.last?;
        let samples = self.samples as f64;
        Some(SwarmMetrics {
            rate_hz: self.rate_hz,
            samples: self.samples,
            order: OrderStats {
                mean: (self.moving > 0).then(|| self.order_sum / self.moving as f64),
                last: last.order,
                moving_fraction: self.moving as f64 / samples,
            },
            sensing_graph: GraphStats {
                components_max: self.components_max,
                components_final: last.components,
                connected_fraction: self.connected as f64 / samples,
                algebraic_connectivity_min: self.lambda_min,
                algebraic_connectivity_final: last.algebraic_connectivity,
            },
            nearest_neighbour_mean_m: last
                .nearest_neighbour_mean_m
                .map(|_| self.nearest_sum / samples),
            safety_margin_m: margins(&self.closest, self.safety_m),
        })
    }
}

/// The second-smallest eigenvalue of a connected graph's Laplacian (its smallest is 0,
/// for the all-ones vector).
fn fiedler_value(laplacian: &mut SymmetricEigenvalues) -> Option<f64> {
    laplacian.solve().map(|values| values[1])
}

/// Least value, 5th percentile and median of `closest` less `safety_m`.
fn margins(closest: &[f64], safety_m: f64) -> Option<MarginStats> {
    if closest.is_empty() {
        return None;
    }
    let mut sorted = closest.to_vec();
    sorted.sort_unstable_by(f64::total_cmp);
    let at = |q: f64| sorted[((sorted.len() - 1) as f64 * q).round() as usize] - safety_m;
    Some(MarginStats {
        min: at(0.0),
        p5: at(0.05),
        p50: at(0.5),
    })
}

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let up = parent[parent[i as usize] as usize];
        parent[i as usize] = up;
        i = up;
    }
    i
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra.max(rb) as usize] = ra.min(rb);
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn distance_squared(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

#[cfg(test)]
mod tests;
