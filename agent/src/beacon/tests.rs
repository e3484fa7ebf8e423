use super::*;

fn beacon(tick: u64) -> Beacon {
    Beacon {
        tick,
        ..Beacon::default()
    }
}

#[test]
fn a_step_uses_the_newest_beacon_from_before_its_tick() {
    let mut inbox = BeaconInbox::default();
    assert_eq!(inbox.before(0), None);
    inbox.offer(beacon(4));
    assert_eq!(inbox.before(4), None, "not its own tick's");
    assert_eq!(inbox.before(5).map(|b| b.tick), Some(4));
    // The leader stepped tick 5 before this follower did.
    inbox.offer(beacon(5));
    assert_eq!(inbox.before(5).map(|b| b.tick), Some(4));
    assert_eq!(inbox.before(6).map(|b| b.tick), Some(5));
}

#[test]
fn arrival_order_does_not_matter() {
    let mut in_order = BeaconInbox::default();
    let mut reversed = BeaconInbox::default();
    for t in [7, 8] {
        in_order.offer(beacon(t));
    }
    for t in [8, 7, 7, 6] {
        reversed.offer(beacon(t));
    }
    assert_eq!(in_order, reversed);
    assert_eq!(reversed.before(8).map(|b| b.tick), Some(7));
}
