use super::*;

fn state(id: u32, x: f64) -> VehicleState {
    VehicleState {
        position: [x, 0.0, -1.0],
        attitude: [1.0, 0.0, 0.0, 0.0],
        id,
        ..VehicleState::default()
    }
}

fn frame(tick: u64, xs: &[f64]) -> RecordedFrame {
    RecordedFrame {
        tick,
        sim_time_ns: tick * 2_000_000,
        states: xs
            .iter()
            .enumerate()
            .map(|(i, &x)| state(i as u32, x))
            .collect(),
    }
}

fn header(tick: u64) -> FrameHeader {
    FrameHeader {
        tick,
        sim_time_ns: tick * 2_000_000,
        flags: 0,
    }
}

/// Feeds re-run frames `rerun` (tick, positions) to a comparison with `recorded`.
fn run(recorded: &[RecordedFrame], exact: Option<u64>, rerun: &[RecordedFrame]) -> Comparison {
    let mut comparison = FrameComparison::new(recorded, exact);
    for f in rerun {
        comparison.observe(&header(f.tick), &f.states);
    }
    comparison.finish()
}

#[test]
fn identical_frames_compare_equal() {
    let frames: Vec<_> = (0..5).map(|t| frame(t, &[t as f64, 1.0])).collect();
    let c = run(&frames, None, &frames);
    assert!(c.identical());
    assert_eq!(
        (c.compared, c.compared_exact, c.ticks),
        (5, 5, Some((0, 4)))
    );
    assert_eq!(c.largest[0].unwrap().difference, 0.0);
}

#[test]
fn one_bit_is_a_divergence_located_by_tick_vehicle_and_field() {
    let rerun: Vec<_> = (0..5).map(|t| frame(t, &[0.5, 1.0])).collect();
    let mut recorded = rerun.clone();
    let z = &mut recorded[3].states[1].position[2];
    *z = f64::from_bits(z.to_bits() + 1);
    recorded[4].states[0].velocity[0] = 2.0;
    let c = run(&recorded, None, &rerun);
    assert!(!c.identical());
    let first = c.first.unwrap();
    assert_eq!(first.tick, 3);
    let Mismatch::Value {
        vehicle,
        field,
        recorded: a,
        rerun: b,
    } = first.mismatch
    else {
        panic!("{:?}", first.mismatch)
    };
    assert_eq!((vehicle, field.to_string()), (1, "position.z".to_owned()));
    assert_eq!((a, b), (recorded[3].states[1].position[2], -1.0));
    let velocity = c.largest[1].unwrap();
    assert_eq!((velocity.difference, velocity.tick), (2.0, 4));
    assert_eq!(velocity.field.to_string(), "velocity.x");
}

#[test]
fn negative_zero_differs_from_zero() {
    let rerun = [frame(0, &[0.0])];
    let recorded = [frame(0, &[-0.0])];
    assert!(!run(&recorded, None, &rerun).identical());
}

#[test]
fn missing_frames_are_counted_not_compared() {
    let rerun: Vec<_> = (0..10).map(|t| frame(t, &[1.0])).collect();
    let recorded: Vec<_> = rerun
        .iter()
        .filter(|f| ![2, 3, 8, 9].contains(&f.tick))
        .cloned()
        .collect();
    let c = run(&recorded, None, &rerun);
    assert!(c.identical());
    assert_eq!((c.compared, c.missing, c.after_end), (6, 2, 2));
}

#[test]
fn past_exact_through_differences_are_measured_not_judged() {
    let rerun: Vec<_> = (0..4).map(|t| frame(t, &[0.0, 5.0])).collect();
    let recorded: Vec<_> = (0..4).map(|t| frame(t, &[0.1 * t as f64, 5.0])).collect();
    let c = run(&recorded, Some(0), &rerun);
    assert!(c.identical(), "{:?}", c.first);
    assert_eq!((c.compared, c.compared_exact), (4, 1));
    let ticks: Vec<u64> = c.deviation.iter().map(|d| d.tick).collect();
    assert_eq!(ticks, [1, 2, 3]);
    for d in &c.deviation {
        assert!((d.distance_m - 0.1 * d.tick as f64).abs() < 1e-15, "{d:?}");
    }
    assert!(c.deviation.iter().all(|d| d.vehicle == 0));
    assert!(!run(&recorded, Some(1), &rerun).identical());
}

#[test]
fn recorded_frames_without_a_counterpart_are_a_difference() {
    let rerun: Vec<_> = (0..3).map(|t| frame(t, &[1.0])).collect();
    let mut recorded = rerun.clone();
    recorded.push(frame(3, &[1.0]));
    let c = run(&recorded, None, &rerun);
    assert_eq!(c.unmatched, 1);
    assert!(!c.identical());
    let c = run(&recorded[..2], None, &rerun[..2]);
    assert!(c.identical());
    let wrong_time = RecordedFrame {
        sim_time_ns: 1,
        ..frame(0, &[1.0])
    };
    let c = run(&[wrong_time], None, &rerun[..1]);
    assert!(matches!(c.first.unwrap().mismatch, Mismatch::Frame(_)));
}
