//! Tests of module `floor`.

use super::*;

#[test]
fn a_floor_ticks_as_asked_with_ordered_round_trips() {
    for agents in [1, 3] {
        let run = measure(agents, 300).unwrap();
        assert_eq!(run.ticks, 300);
        assert!(
            run.ticks_per_s.is_finite() && run.ticks_per_s > 0.0,
            "{run:?}"
        );
        assert!(
            0.0 < run.p50_us && run.p50_us <= run.p99_us && run.p99_us <= run.max_us,
            "{run:?}"
        );
        // The round trips fit in the wall time they were measured in.
        assert!(
            run.p50_us * 1e-6 * 300.0 <= run.wall_time_s * 1.0001,
            "{run:?}"
        );
    }
}

#[test]
fn the_floor_including_the_work_adds_the_two_periods() {
    assert_eq!(including_work(1000.0, 1000.0), 500.0);
    assert_eq!(including_work(2000.0, f64::INFINITY), 2000.0);
    // Never above either rate.
    let r = including_work(3659.0, 5867.0);
    assert!(r < 3659.0 && (r - 2253.6).abs() < 1.0, "{r}");
}
