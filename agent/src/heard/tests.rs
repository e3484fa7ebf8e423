use super::*;

fn delivery(id: u32, sent_ns: u64, x: f64) -> StateDelivery {
    StateDelivery {
        sent_ns,
        state: VehicleState {
            position: [x, 0.0, 0.0],
            id,
            ..VehicleState::default()
        },
    }
}

#[test]
fn keeps_the_newest_state_per_sender_whatever_the_arrival_order() {
    let mut heard = Heard::new(0, 3, 1.0);
    heard.offer(delivery(1, 20, 2.0));
    heard.offer(delivery(1, 10, 1.0));
    heard.offer(delivery(0, 30, 3.0));
    heard.offer(delivery(0, 30, 9.0));
    heard.offer(delivery(7, 40, 4.0));
    assert_eq!(heard.own().unwrap().state.position[0], 3.0);
    let others: Vec<_> = heard
        .neighbours(40)
        .map(|d| (d.state.id, d.sent_ns))
        .collect();
    assert_eq!(others, [(1, 20)]);
}

#[test]
fn forgets_a_neighbour_after_the_timeout_but_never_its_own_state() {
    let mut heard = Heard::new(2, 3, 0.1);
    heard.know_start(&delivery(2, 0, 5.0).state, 0);
    heard.offer(delivery(0, 0, 1.0));
    heard.offer(delivery(1, 50_000_000, 1.0));
    let ids = |now| {
        heard
            .neighbours(now)
            .map(|d| d.state.id)
            .collect::<Vec<_>>()
    };
    assert_eq!(ids(100_000_000), [0, 1]);
    assert_eq!(ids(100_000_001), [1]);
    assert_eq!(ids(200_000_000), Vec::<u32>::new());
    assert_eq!(heard.own().unwrap().state.position[0], 5.0);
    heard.know_start(&delivery(2, 0, 6.0).state, 0);
    assert_eq!(
        heard.own().unwrap().state.position[0],
        5.0,
        "only the first"
    );
}
