//! `[[obstacles]]`: cylinders of a size and at a place in range, grids whose cylinders do
//! not touch, and no vehicle starting inside an obstacle's safety distance.

use super::{Checker, POSITION_M, Range};
use crate::scenario::{ObstacleSpec, Scenario};

/// `radius_m`, `max_radius_m` of a cylinder or grid.
const RADIUS_M: Range = Range::new(0.01, 1e3, "m");
/// `height_m`, `max_height_m`.
const HEIGHT_M: Range = Range::new(0.01, 1e3, "m");
/// `spacing_m` of a grid.
const SPACING_M: Range = Range::new(0.01, 1e3, "m");
/// Most rows, and most columns, of a grid.
const MAX_GRID_SIDE: usize = 100;

pub(super) fn check_obstacles(c: &mut Checker, s: &Scenario) {
    let before = c.problems.len();
    for (i, o) in s.obstacles.iter().enumerate() {
        let key = format!("obstacles.{i}");
        match o {
            ObstacleSpec::Cylinder(cyl) => {
                c.components(&format!("{key}.centre_m"), &cyl.centre_m, POSITION_M);
                c.range(&format!("{key}.radius_m"), cyl.radius_m, RADIUS_M);
                c.range(&format!("{key}.height_m"), cyl.height_m, HEIGHT_M);
            }
            ObstacleSpec::Grid(g) => {
                for (name, n) in [("rows", g.rows), ("columns", g.columns)] {
                    c.count(&format!("{key}.{name}"), n, MAX_GRID_SIDE);
                }
                let (spacing_m, max_radius_m) = (g.spacing_m, g.max_radius_m);
                let spacing_ok = c.range(&format!("{key}.spacing_m"), spacing_m, SPACING_M);
                c.components(&format!("{key}.origin_m"), &g.origin_m, POSITION_M);
                let radius_ok = c.range(&format!("{key}.max_radius_m"), max_radius_m, RADIUS_M);
                c.range(&format!("{key}.max_height_m"), g.max_height_m, HEIGHT_M);
                if spacing_ok && radius_ok && 2.0 * max_radius_m >= spacing_m {
                    c.fail(
                        format!("{key}.max_radius_m"),
                        format!("lets neighbouring cylinders touch: 2 × {max_radius_m} m >= spacing_m {spacing_m} m"),
                    );
                }
            }
        }
    }
    if c.problems.len() > before {
        return;
    }
    let Some(starts) = s.fleet.start.positions(s.fleet.count, s.seed) else {
        return;
    };
    // A vehicle must start outside every obstacle's safety distance, as it must from
    // every other vehicle: inside, the push of (4.169) grows without bound as the
    // surface nears (a start 0.11 m from a cylinder threw the vehicle off by 10⁶ m).
    let cylinders = s.cylinders();
    let safety = s.avoidance.safety_radius_m;
    for (i, &p) in starts.iter().enumerate() {
        if let Some((k, d)) = cylinders
            .iter()
            .map(|cyl| cyl.surface_distance(p))
            .enumerate()
            .find(|(_, d)| *d <= safety)
        {
            let place = if d <= 0.0 {
                format!("inside cylinder {k} ({:.3} m deep)", -d)
            } else {
                format!("{d:.3} m from cylinder {k}, inside the safety radius {safety} m")
            };
            c.fail("obstacles", format!("vehicle {i} starts {place}"));
            return;
        }
    }
}

#[cfg(test)]
mod tests;
