use super::*;

/// The probe takes one measurement per due time and counts a wake-up more than a
/// period late also as more than half a period late.
#[test]
fn the_probe_measures_every_wake_up() {
    let p = probe(Duration::from_micros(500), 200, None).unwrap();
    assert_eq!(p.wakes, 200);
    assert!(p.over_period <= p.over_half_period);
    assert!(p.late_p50_us <= p.late_p99_us && p.late_p99_us <= p.late_max_us);
}

#[test]
fn the_table_has_a_row_per_fleet_size() {
    let row = |vehicles| RealtimeRow {
        vehicles,
        period_us: 2000.0,
        probe: Probe {
            wakes: 5000,
            late_p50_us: 60.0,
            late_p99_us: 300.0,
            late_max_us: 4000.0,
            over_half_period: 9,
            over_period: 6,
        },
        agent_ticks: 5000 * vehicles as u64,
        missing: 20,
        missing_late_frame: 12,
        late: 3,
        command_age_p99_us: 900.0,
        frame_late_p50_us: 140.0,
        frame_late_p99_us: 800.0,
        frame_late_max_us: 6000.0,
        overruns: 5,
    };
    let report = RealtimeReport {
        scenario: "c1-goal".into(),
        seconds: 10.0,
        speed: 1.0,
        rt_priority: None,
        wait: "event".into(),
        cores: 2,
        commit: None,
        rows: vec![row(2), row(12)],
    };
    let md = markdown(&report);
    assert_eq!(md.lines().filter(|l| l.starts_with("| 2 |")).count(), 1);
    assert!(md.contains("| 12 | 9 of 5000 | 6 | 300 µs | 20 of 60000 (0.03 %) | 12 |"));
}
