//! The safety record of a run: the minimum inter-agent distance (with its pair and time)
//! over every frame, the minimum distance of any vehicle to an obstacle's surface, and
//! collisions, counted once each time a pair comes closer than the safety radius or a
//! vehicle enters an obstacle (surface distance ≤ 0); in leader–follower scenarios, how
//! far and for how long each follower strayed beyond the sensing radius of its leader.

use swarm_schemas::Scenario;
use swarm_schemas::scenario::Cylinder;
use swarm_schemas::summary::LeaderRange;
use swarm_schemas::wire::VehicleState;

use crate::proximity::{ClosestPair, Sweep};

/// The closest approach of a whole run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestApproach {
    pub distance: f64,
    pub pair: [u32; 2],
    pub time_s: f64,
}

/// Watches frames and keeps the safety record; no allocation once warmed up.
#[derive(Debug)]
pub struct SafetyMonitor {
    radius: f64,
    sweep: Sweep,
    positions: Vec<[f64; 3]>,
    violating: Vec<[u32; 2]>,
    closest: Option<ClosestApproach>,
    collisions: u64,
    obstacles: Vec<Cylinder>,
    /// Per vehicle: inside an obstacle at the last frame.
    inside: Vec<bool>,
    min_obstacle_distance: Option<f64>,
    links: Option<LeaderLinks>,
}

/// The leader–follower links a monitor watches.
#[derive(Debug)]
struct LeaderLinks {
    /// (follower, leader) pairs.
    pairs: Vec<(usize, usize)>,
    sensing_m: f64,
    /// Per pair, seconds spent out of range so far.
    out_of_range_s: Vec<f64>,
    widest: (f64, u32),
    last_time_s: Option<f64>,
}

impl SafetyMonitor {
    /// A monitor for a fleet of `vehicles` with safety radius `radius` metres.
    pub fn new(radius: f64, vehicles: usize) -> Self {
        SafetyMonitor {
            radius,
            sweep: Sweep::default(),
            positions: Vec::with_capacity(vehicles),
            violating: Vec::with_capacity(vehicles),
            closest: None,
            collisions: 0,
            obstacles: Vec::new(),
            inside: vec![false; vehicles],
            min_obstacle_distance: None,
            links: None,
        }
    }

    /// The monitor a run of `scenario` needs: its safety radius, obstacles and groups.
    pub fn for_scenario(scenario: &Scenario) -> Self {
        let monitor = SafetyMonitor::new(scenario.avoidance.safety_radius_m, scenario.fleet.count)
            .with_obstacles(scenario.cylinders());
        let pairs: Vec<(usize, usize)> = scenario
            .fleet
            .groups
            .iter()
            .flat_map(|g| g.followers.iter().map(move |&f| (f, g.leader)))
            .collect();
        if pairs.is_empty() {
            monitor
        } else {
            monitor.with_leader_links(pairs, scenario.sensing.radius_m)
        }
    }

    /// Also measures each (follower, leader) distance of `pairs` against `sensing_m`.
    pub fn with_leader_links(mut self, pairs: Vec<(usize, usize)>, sensing_m: f64) -> Self {
        self.links = Some(LeaderLinks {
            out_of_range_s: vec![0.0; pairs.len()],
            pairs,
            sensing_m,
            widest: (0.0, 0),
            last_time_s: None,
        });
        self
    }

    /// Also measures every vehicle's distance to the surfaces of `obstacles`.
    pub fn with_obstacles(mut self, obstacles: Vec<Cylinder>) -> Self {
        self.obstacles = obstacles;
        self
    }

    /// Records one frame; returns its closest pair and how many pairs newly came inside
    /// the safety radius.
    pub fn observe(&mut self, time_s: f64, frame: &[VehicleState]) -> (Option<ClosestPair>, u64) {
        self.positions.clear();
        self.positions.extend(frame.iter().map(|s| s.position));
        let closest = self.sweep.scan(&self.positions, self.radius);
        if let Some(c) = closest
            && self.closest.is_none_or(|best| c.distance < best.distance)
        {
            self.closest = Some(ClosestApproach {
                distance: c.distance,
                pair: c.pair,
                time_s,
            });
        }
        // Both lists are sorted: a pair is new if the previous frame did not hold it.
        let entered = self
            .sweep
            .close
            .iter()
            .filter(|pair| self.violating.binary_search(pair).is_err())
            .count() as u64;
        self.collisions += entered;
        std::mem::swap(&mut self.violating, &mut self.sweep.close);
        if let Some(links) = &mut self.links {
            links.observe(time_s, frame);
        }
        (closest, entered + self.observe_obstacles(frame))
    }

    /// Updates the obstacle record; returns how many vehicles newly entered an obstacle.
    fn observe_obstacles(&mut self, frame: &[VehicleState]) -> u64 {
        if self.obstacles.is_empty() {
            return 0;
        }
        if self.inside.len() < frame.len() {
            self.inside.resize(frame.len(), false);
        }
        let mut entered = 0;
        for (i, s) in frame.iter().enumerate() {
            let d = self
                .obstacles
                .iter()
                .map(|c| c.surface_distance(s.position))
                .fold(f64::INFINITY, f64::min);
            self.min_obstacle_distance = Some(self.min_obstacle_distance.map_or(d, |m| m.min(d)));
            let inside = d <= 0.0;
            if inside && !self.inside[i] {
                entered += 1;
            }
            self.inside[i] = inside;
        }
        self.collisions += entered;
        entered
    }

    /// The smallest vehicle–obstacle surface distance so far; `None` without obstacles.
    pub fn min_obstacle_distance(&self) -> Option<f64> {
        self.min_obstacle_distance
    }

    /// The closest approach so far (None with fewer than two vehicles).
    pub fn closest(&self) -> Option<ClosestApproach> {
        self.closest
    }

    /// Collisions so far.
    pub fn collisions(&self) -> u64 {
        self.collisions
    }

    /// The followers' range record so far; `None` without leader–follower links.
    pub fn leader_range(&self) -> Option<LeaderRange> {
        let links = self.links.as_ref()?;
        let (longest, follower) = links
            .out_of_range_s
            .iter()
            .zip(&links.pairs)
            .filter(|(t, _)| **t > 0.0)
            .fold((0.0, None), |(best, who), (&t, &(f, _))| {
                if t > best {
                    (t, Some(f as u32))
                } else {
                    (best, who)
                }
            });
        Some(LeaderRange {
            widest_m: links.widest.0,
            widest_follower: links.widest.1,
            out_of_range_s: longest,
            out_of_range_follower: follower,
        })
    }
}

impl LeaderLinks {
    /// A frame at `time_s`: each follower out of range counts the time since the last
    /// frame (the interval up to this one is charged to the state seen at its end).
    fn observe(&mut self, time_s: f64, frame: &[VehicleState]) {
        let dt = self
            .last_time_s
            .map_or(0.0, |last| (time_s - last).max(0.0));
        self.last_time_s = Some(time_s);
        for (k, &(f, l)) in self.pairs.iter().enumerate() {
            let (p, q) = (frame[f].position, frame[l].position);
            let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
            if d > self.widest.0 {
                self.widest = (d, f as u32);
            }
            if d > self.sensing_m {
                self.out_of_range_s[k] += dt;
            }
        }
    }
}

#[cfg(test)]
mod tests;
