use super::*;

#[test]
fn messages_name_the_vehicle_and_the_reason() {
    let cases = [
        (
            CommandRejected::UnknownVehicle {
                id: 9,
                vehicle_count: 4,
            },
            "vehicle 9: no such vehicle, the world has 4 (ids 0 to 3)",
        ),
        (
            CommandRejected::WrongKind {
                id: 2,
                kind: CommandKind(7),
                expected: CommandKind::FORCE,
            },
            "vehicle 2: its model takes force commands, not unknown kind 7",
        ),
        (
            CommandRejected::NotFinite {
                id: 1,
                thrust: f64::NAN,
                vector: [0.0, f64::INFINITY, 1.5],
                attitude: [1.0, 0.0, 0.0, 0.0],
                yaw: 0.0,
            },
            "vehicle 1: command has non-finite numbers (thrust NaN, vector [0.0, inf, 1.5])",
        ),
        (
            CommandRejected::NotFinite {
                id: 1,
                thrust: 3.4,
                vector: [0.0; 3],
                attitude: [f64::NAN, 0.0, 0.0, 0.0],
                yaw: 0.0,
            },
            "vehicle 1: command has non-finite numbers (thrust 3.4, vector [0.0, 0.0, 0.0], attitude [NaN, 0.0, 0.0, 0.0])",
        ),
    ];
    for (error, message) in cases {
        assert_eq!(error.to_string(), message);
    }
}
