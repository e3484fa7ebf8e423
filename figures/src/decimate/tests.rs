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
