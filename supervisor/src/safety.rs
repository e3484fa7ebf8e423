//! The safety record of a run: the minimum inter-agent distance (with its pair and time)
//! over every frame, and collisions, counted once each time a pair comes closer than the
//! safety radius.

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
        }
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
        (closest, entered)
    }

    /// The closest approach so far (None with fewer than two vehicles).
    pub fn closest(&self) -> Option<ClosestApproach> {
        self.closest
    }

    /// Collisions so far.
    pub fn collisions(&self) -> u64 {
        self.collisions
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(xs: &[f64]) -> Vec<VehicleState> {
        xs.iter()
            .enumerate()
            .map(|(i, &x)| VehicleState {
                position: [x, 0.0, 0.0],
                id: i as u32,
                ..VehicleState::default()
            })
            .collect()
    }

    #[test]
    fn a_pair_that_stays_close_is_one_collision() {
        let mut monitor = SafetyMonitor::new(0.3, 3);
        monitor.observe(0.0, &frame(&[0.0, 1.0, 5.0]));
        monitor.observe(0.1, &frame(&[0.0, 0.2, 5.0]));
        monitor.observe(0.2, &frame(&[0.0, 0.1, 5.0]));
        monitor.observe(0.3, &frame(&[0.0, 1.0, 5.0]));
        monitor.observe(0.4, &frame(&[0.0, 0.25, 5.0]));
        assert_eq!(monitor.collisions(), 2);
        let c = monitor.closest().unwrap();
        assert_eq!((c.pair, c.time_s), ([0, 1], 0.2));
        assert!((c.distance - 0.1).abs() < 1e-15);
    }
}
