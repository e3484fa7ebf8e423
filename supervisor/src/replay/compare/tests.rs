use super::*;

fn command(tick: u64, thrust: f64, vector: [f64; 3]) -> Command {
    Command::thrust_torque(2, tick, thrust, vector)
}

#[test]
fn identical_commands_and_absent_ticks() {
    let mut c = CommandComparison::default();
    for tick in 0..5 {
        let replayed = command(tick, 3.4, [0.1, -0.2, 0.0]);
        let recorded = (tick != 2).then_some(replayed);
        c.observe(tick, &replayed, recorded.as_ref());
    }
    assert!(c.identical());
    assert_eq!((c.compared, c.unrecorded, c.ticks), (4, 1, Some((0, 4))));
    assert_eq!(c.largest, [0.0; 9]);
}

#[test]
fn the_first_differing_tick_and_field_and_the_largest_per_field() {
    let mut c = CommandComparison::default();
    let recorded = [
        command(0, 3.0, [0.0; 3]),
        command(1, 3.0, [0.0, 0.5, 0.0]),
        command(2, 2.0, [0.0, 0.0, -1.0]),
    ];
    let replayed = [
        command(0, 3.0, [0.0; 3]),
        command(1, 3.0, [0.0, 0.25, 0.0]),
        command(2, 3.0, [0.0, 0.0, 1.0]),
    ];
    for (r, p) in recorded.iter().zip(&replayed) {
        c.observe(r.tick, p, Some(r));
    }
    let first = c.first.unwrap();
    assert_eq!(first.tick, 1);
    assert_eq!(
        first.mismatch,
        CommandMismatch::Value {
            field: CommandField::Vector(1),
            recorded: 0.5,
            replayed: 0.25
        }
    );
    assert_eq!(c.largest[..4], [1.0, 0.0, 0.25, 2.0]);
    assert_eq!(c.largest[4..], [0.0; 5]);
    assert_eq!(CommandField::Vector(1).to_string(), "vector.y");
}

#[test]
fn a_different_kind_comes_first() {
    let mut c = CommandComparison::default();
    let recorded = command(0, 1.0, [0.0; 3]);
    let replayed = Command {
        kind: CommandKind::FORCE,
        thrust: 0.0,
        ..recorded
    };
    c.observe(0, &replayed, Some(&recorded));
    assert!(matches!(
        c.first.unwrap().mismatch,
        CommandMismatch::Kind { .. }
    ));
    assert_eq!(c.largest[0], 1.0);
}
