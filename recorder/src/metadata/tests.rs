use std::time::Duration;

use super::*;

const C1_GOAL: &str = include_str!("../../../scenarios/c1-goal.toml");

#[test]
fn start_time_is_rfc3339_utc_with_milliseconds() {
    let scenario = Scenario::parse(C1_GOAL, "c1-goal.toml").expect("c1-goal parses");
    let start_time = |start_time: SystemTime| {
        let run = RunMetadata {
            start_time,
            ..RunMetadata::new("test-run", "lockstep", &scenario)
        };
        let sampling = Sampling {
            sample_every: 1,
            safety_every: 1,
            tf_rate_hz: 50.0,
        };
        let record = run_metadata(&scenario, &run, sampling).unwrap();
        record.metadata["start_time"].clone()
    };
    let at = |secs, millis| UNIX_EPOCH + Duration::from_secs(secs) + Duration::from_millis(millis);
    assert_eq!(start_time(at(0, 0)), "1970-01-01T00:00:00.000Z");
    assert_eq!(start_time(at(951_782_400, 5)), "2000-02-29T00:00:00.005Z");
    assert_eq!(
        start_time(at(1_700_000_000, 250)),
        "2023-11-14T22:13:20.250Z"
    );
    assert_eq!(
        start_time(at(4_107_542_399, 999)),
        "2100-02-28T23:59:59.999Z"
    );
    let before_1970 = UNIX_EPOCH - Duration::from_secs(1);
    assert_eq!(start_time(before_1970), "1970-01-01T00:00:00.000Z");
}
