//! Fewer points for a line than a long run records: c1-goal logs 15 000 ticks per
//! vehicle, a figure is about 1 000 pixels wide. Each bucket of consecutive samples keeps
//! its first, lowest, highest and last point (the "M4" reduction), so the drawn line has
//! the same extremes, ends and envelope as the full one: a closest approach or an error
//! spike one tick long still shows, at its exact value.

/// The largest number of points [`decimate`] keeps of one line by default.
pub const MAX_POINTS: usize = 2000;

/// At most `max_points` (at least 4) of `points`, which are in increasing x: per bucket,
/// its first, lowest, highest and last point, in their order. A line of at most
/// `max_points` is returned as it is.
pub fn decimate(points: &[(f64, f64)], max_points: usize) -> Vec<(f64, f64)> {
    if points.len() <= max_points {
        return points.to_vec();
    }
    let buckets = (max_points / 4).max(1);
    let size = points.len().div_ceil(buckets);
    let mut kept = Vec::with_capacity(max_points);
    for (start, bucket) in points.chunks(size).enumerate().map(|(i, b)| (i * size, b)) {
        let by_y = |a: &(usize, &(f64, f64)), b: &(usize, &(f64, f64))| a.1.1.total_cmp(&b.1.1);
        let low = bucket.iter().enumerate().min_by(by_y).map_or(0, |(i, _)| i);
        let high = bucket.iter().enumerate().max_by(by_y).map_or(0, |(i, _)| i);
        let mut picks = [0, low, high, bucket.len() - 1];
        picks.sort_unstable();
        let mut last = None;
        for i in picks {
            if last != Some(i) {
                kept.push(points[start + i]);
                last = Some(i);
            }
        }
    }
    kept
}

#[cfg(test)]
mod tests;
