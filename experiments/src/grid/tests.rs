use super::*;

fn c1_goal() -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/c1-goal.toml");
    Scenario::load(std::path::Path::new(path)).unwrap()
}

#[test]
fn points_run_latency_slowest_and_seed_fastest() {
    let grid = SweepGrid::new(
        &c1_goal(),
        &[],
        Some(vec![0.0, 0.005]),
        None,
        Some(vec![0.0, 0.1, 0.3]),
        Some(vec![1, 2]),
    );
    assert_eq!(grid.point_count(), 12);
    let p = grid.point(7);
    assert_eq!((p.latency, p.jitter, p.loss, p.seed), (1, 0, 0, 1));
    let o = grid.overrides(&p, Some(2.0));
    assert_eq!(
        (o.latency, o.jitter, o.loss, o.seed, o.duration),
        (Some(0.005), None, Some(0.0), Some(2), Some(2.0))
    );
    assert_eq!(grid.describe(&p), "latency 5 ms, loss 0, seed 2");
    assert_eq!(grid.dir_name(&p), "07_latency-5ms_loss-0_seed-2");
}

#[test]
fn an_axis_not_swept_reports_the_scenarios_own_setting() {
    let grid = SweepGrid::new(&c1_goal(), &[], None, None, None, None);
    assert_eq!(grid.point_count(), 1);
    assert_eq!(
        grid.latency_s,
        Axis::Scenario(Some(0.0)),
        "no [comm]: perfect"
    );
    assert_eq!(grid.seeds, vec![1]);
    let mut lognormal = c1_goal();
    lognormal.comm = Some(swarm_schemas::scenario::comm::Comm {
        command: Some(Link {
            latency_s: 0.004,
            jitter: Some(Jitter::LogNormal {
                median_s: 0.001,
                sigma: 1.0,
            }),
            ..Link::default()
        }),
        ..Default::default()
    });
    let grid = SweepGrid::new(&lognormal, &[], None, None, None, None);
    assert_eq!(grid.latency_s, Axis::Scenario(Some(0.004)));
    assert_eq!(grid.jitter_s, Axis::Scenario(None), "not one number");
}

#[test]
fn shards_split_the_grid_by_index_modulo_their_count() {
    let shard: Shard = "1/3".parse().unwrap();
    assert_eq!(shard.indices(8).collect::<Vec<_>>(), vec![1, 4, 7]);
    assert_eq!(Shard::ALL.indices(3).collect::<Vec<_>>(), vec![0, 1, 2]);
    // `len` counts what `indices` walks, for every shard of grids up to 12 points.
    for count in 1..6 {
        for index in 0..count {
            let shard = Shard { index, count };
            assert!(shard.is_valid());
            for points in 0..12 {
                assert_eq!(
                    shard.len(points),
                    shard.indices(points).count(),
                    "{shard} of {points}"
                );
            }
        }
    }
    assert!(!Shard { index: 2, count: 2 }.is_valid() && !Shard { index: 0, count: 0 }.is_valid());
    for (bad, why) in [
        ("3/3", "out of range"),
        ("0/0", "at least 1"),
        ("1", "not a shard"),
        ("a/2", "not a shard"),
        ("-1/2", "not a shard"),
    ] {
        let message = bad.parse::<Shard>().unwrap_err();
        assert!(message.contains(why), "{bad}: {message}");
    }
}

#[test]
fn lists_parse_and_bad_ones_say_why() {
    assert_eq!(
        duration_list("0,2ms, 5ms,0.01").unwrap(),
        Levels(vec![0.0, 0.002, 0.005, 0.01])
    );
    assert_eq!(probability_list("0,0.1").unwrap(), Levels(vec![0.0, 0.1]));
    assert_eq!(seed_list("1-3,7").unwrap(), Seeds(vec![1, 2, 3, 7]));
    assert_eq!(seed_list("4").unwrap(), Seeds(vec![4]));
    for (bad, why) in [
        (
            duration_list("0,,5ms").unwrap_err(),
            "item 2 of the list is empty",
        ),
        (
            duration_list("").unwrap_err(),
            "item 1 of the list is empty",
        ),
        (duration_list("5ms,5ms").unwrap_err(), "given twice"),
        (duration_list("5min").unwrap_err(), "unknown unit"),
        (
            probability_list("0.1,1.5").unwrap_err(),
            "not a probability",
        ),
        (probability_list("x").unwrap_err(), "not a probability"),
        (seed_list("5-3").unwrap_err(), "empty"),
        (seed_list("1-3,2").unwrap_err(), "seed 2 is given twice"),
        (seed_list("one").unwrap_err(), "not a seed"),
    ] {
        assert!(bad.contains(why), "{bad}");
    }
}
