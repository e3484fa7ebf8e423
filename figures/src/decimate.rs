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
mod tests {
    use super::*;

    /// A noisy decaying line with one spike and one dip, both a single sample wide.
    fn line(n: usize) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let t = i as f64 * 0.002;
                let y = match i {
                    _ if i == n / 3 => 40.0,
                    _ if i == 2 * n / 3 => -3.0,
                    _ => 10.0 * (-t).exp() + 0.1 * (i as f64 * 1.7).sin(),
                };
                (t, y)
            })
            .collect()
    }

    #[test]
    fn short_lines_are_kept_whole() {
        let points = line(MAX_POINTS);
        assert_eq!(decimate(&points, MAX_POINTS), points);
        assert_eq!(decimate(&[], MAX_POINTS), Vec::new());
    }

    #[test]
    fn long_lines_keep_their_extremes_ends_and_order_within_the_limit() {
        for n in [MAX_POINTS + 1, 15_000, 180_001] {
            let points = line(n);
            let kept = decimate(&points, MAX_POINTS);
            assert!(kept.len() <= MAX_POINTS, "{n}: {} points", kept.len());
            assert!(
                kept.len() > MAX_POINTS / 2,
                "{n}: only {} points",
                kept.len()
            );
            assert_eq!(kept.first(), points.first());
            assert_eq!(kept.last(), points.last());
            assert!(kept.contains(&points[n / 3]), "{n}: the spike is lost");
            assert!(kept.contains(&points[2 * n / 3]), "{n}: the dip is lost");
            assert!(
                kept.windows(2).all(|w| w[0].0 < w[1].0),
                "{n}: out of order"
            );
            assert!(
                kept.iter().all(|p| points.contains(p)),
                "{n}: a made-up point"
            );
        }
    }

    #[test]
    fn every_bucket_keeps_its_own_extremes() {
        let points = line(15_000);
        let kept = decimate(&points, 400);
        // 100 buckets of 150 samples: the envelope of each survives.
        for bucket in points.chunks(150) {
            let (low, high) = bucket
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                    (l.min(p.1), h.max(p.1))
                });
            let inside: Vec<f64> = kept
                .iter()
                .filter(|p| p.0 >= bucket[0].0 && p.0 <= bucket[bucket.len() - 1].0)
                .map(|p| p.1)
                .collect();
            assert!(inside.contains(&low) && inside.contains(&high));
        }
    }
}
