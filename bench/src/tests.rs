use super::*;
use crate::output::series;
use swarm_schemas::wire::VehicleState;

/// Every fleet size the bench offers is a valid scenario (a lone vehicle's circle
/// radius used to come out at 1e16 m).
#[test]
fn scaled_fleets_are_valid_scenarios() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/c1-goal.toml");
    let base = Scenario::load(Path::new(path)).unwrap();
    for n in [1, 2, 12, 100, 256] {
        let s = scaled(&base, n, 100);
        let text = toml::to_string(&s).unwrap();
        if let Err(e) = Scenario::parse(&text, &s.name) {
            panic!("{n} vehicles: {e}");
        }
    }
}

#[test]
fn states_differing_in_one_bit_differ() {
    let a = vec![VehicleState::default(); 3];
    let mut b = a.clone();
    assert_eq!(first_difference(&a, &b), None);
    b[1].velocity[2] = -0.0;
    assert!(first_difference(&a, &b).unwrap().starts_with("vehicle 1:"));
}

#[test]
fn the_figure_has_one_line_per_transport_mode_and_strategy() {
    let stats = WorldStats {
        ticks: 100,
        wall_time_ns: 1_000_000,
        ..WorldStats::default()
    };
    let rates = Rates {
        in_process: 1.0,
        floor_with_work: 200_000.0,
    };
    let mut rows = Vec::new();
    for n in [1, 12] {
        rows.push(row(
            n,
            "loopback",
            "in-process",
            Strategy::None,
            &stats,
            rates,
        ));
        rows.push(row(
            n,
            "iceoryx2",
            "processes",
            Strategy::Ipc(WaitStrategy::Event),
            &stats,
            rates,
        ));
        for wait in UdpWait::ALL {
            rows.push(row(
                n,
                "udp",
                "processes",
                Strategy::Udp(wait),
                &stats,
                rates,
            ));
        }
    }
    let names: Vec<_> = series(&rows)
        .into_iter()
        .map(|(n, p)| (n, p.len()))
        .collect();
    assert_eq!(
        names,
        [
            ("in-process".to_owned(), 2),
            ("iceoryx2 processes, event".to_owned(), 2),
            ("udp processes, blocking".to_owned(), 2),
            ("udp processes, busy-poll".to_owned(), 2),
            ("udp processes, yield".to_owned(), 2),
        ]
    );
    let dir = tempfile::tempdir().unwrap();
    let report = BenchReport {
        scenario: "test".to_owned(),
        ticks: 100,
        cores: 2,
        commit: None,
        recording: "none",
        floor: "futex",
        rows,
        skipped: Vec::new(),
    };
    let table = markdown(&report);
    assert!(table.contains("| 12 | 100000 (0.0) |"), "{table}");
    assert!(table.contains(" 1.00 |"), "{table}");
    // 100 000 ticks/s over a floor including the work of 200 000.
    assert!(table.contains(" 0.50 |\n"), "{table}");
    let png = plot(&report, &dir.path().join(BENCH_PNG)).unwrap();
    assert!(std::fs::metadata(png).unwrap().len() > 1000);
}

#[test]
fn log_axes_label_one_two_and_five_of_each_decade_only() {
    let labels: Vec<String> = [10.0, 20.0, 50.0, 60.0, 90.0, 100.0, 300.0, 5000.0, 7000.0]
        .iter()
        .map(super::output::one_two_five)
        .collect();
    assert_eq!(labels, ["10", "20", "50", "", "", "100", "", "5000", ""]);
}
