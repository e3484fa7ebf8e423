use super::*;

#[test]
fn exact_through_is_the_earliest_limit() {
    let miss = |tick| DeadlineMiss { agent: 1, tick };
    let limits = |realtime, deadline_misses| Reproducibility {
        realtime,
        deadline_misses,
        state_channels: false,
    };
    assert_eq!(limits(false, vec![]).exact_through(), None);
    assert_eq!(
        limits(false, vec![miss(40), miss(7)]).exact_through(),
        Some(7)
    );
    assert_eq!(limits(true, vec![miss(40)]).exact_through(), Some(0));
}
