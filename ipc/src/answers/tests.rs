use super::*;

#[test]
fn only_the_answer_that_completes_the_round_notifies() {
    let run = RunId::generate();
    let world = AnswerTally::create(&run).unwrap();
    let agent = AnswerTally::open(&run).unwrap();
    world.open_round(7, 3);
    assert!(!agent.answer(7));
    assert!(!agent.answer(7));
    assert!(agent.answer(7), "the third of three");
    assert!(agent.answer(7), "past the count");
    world.open_round(8, 2);
    assert!(
        agent.answer(6),
        "a late answer is not counted, and notifies"
    );
    assert!(!agent.answer(8), "the late one did not count in round 8");
}

#[test]
fn a_round_awaiting_fewer_than_answer_still_wakes_the_world_on_the_last() {
    // The world awaits no count from a manual agent, which may only notify: here 2
    // of 3 agents count; whether the third counts too or not, the last counted
    // answer notifies.
    let run = RunId::generate();
    let world = AnswerTally::create(&run).unwrap();
    let agent = AnswerTally::open(&run).unwrap();
    world.open_round(4, 2);
    assert!(!agent.answer(4));
    assert!(agent.answer(4), "the second of two counted");
    assert!(agent.answer(4), "a manual agent that counts after them");
    world.open_round(5, 2);
    assert!(!agent.answer(5), "a manual agent that counts first");
    assert!(agent.answer(5), "one wake-up early: the world waits on");
    assert!(agent.answer(5), "the last");
}

#[test]
fn with_no_round_open_every_answer_notifies() {
    let run = RunId::generate();
    let world = AnswerTally::create(&run).unwrap();
    let agent = AnswerTally::open(&run).unwrap();
    assert!(agent.answer(0));
    world.open_round(0, 5);
    world.close();
    assert!(agent.answer(0));
}

#[test]
fn the_world_removes_the_tally_and_an_agent_then_cannot_open_it() {
    let run = RunId::generate();
    drop(AnswerTally::create(&run).unwrap());
    assert!(AnswerTally::open(&run).is_err());
}

#[test]
fn answers_from_many_threads_notify_once_the_count_is_reached() {
    let run = RunId::generate();
    let world = AnswerTally::create(&run).unwrap();
    world.open_round(1, 64);
    let notified: usize = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..4)
            .map(|_| {
                scope.spawn(|| {
                    let agent = AnswerTally::open(&run).unwrap();
                    (0..16).filter(|_| agent.answer(1)).count()
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().unwrap()).sum()
    });
    assert_eq!(notified, 1, "exactly the 64th answer");
}
