use super::*;

#[test]
fn histogram_buckets_are_contiguous_and_tight() {
    let mut previous = None;
    for value in (0..5_000u64).chain([u64::MAX / 3, u64::MAX - 1, u64::MAX]) {
        let index = Histogram::index(value);
        assert!(index < Histogram::LEN, "{value} → {index}");
        assert!(Histogram::upper(index) >= value, "{value}");
        if let Some((v, i)) = previous
            && value == v + 1
        {
            assert!(index == i || index == i + 1, "{value}: {i} → {index}");
        }
        previous = Some((value, index));
        if value >= 64 {
            let width = Histogram::upper(index) - (Histogram::upper(index - 1));
            assert!(width as f64 <= value as f64 / 32.0 + 1.0, "{value}");
        }
    }
}

#[test]
fn histogram_percentiles_of_a_uniform_ramp() {
    let mut histogram = Histogram::new();
    for value in 1..=1_000u64 {
        histogram.record(value * 1_000);
    }
    let stats = histogram.stats();
    assert_eq!((stats.count, stats.max_ns), (1_000, 1_000_000));
    let close = |got: u64, want: f64| (got as f64 - want).abs() <= want / 32.0;
    assert!(close(stats.p50_ns, 500_000.0), "p50 {}", stats.p50_ns);
    assert!(close(stats.p99_ns, 990_000.0), "p99 {}", stats.p99_ns);
    assert_eq!(Histogram::new().stats(), LatencyStats::default());
}
