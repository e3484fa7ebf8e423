use std::time::{Duration, Instant};

use super::*;

#[test]
fn only_the_answer_that_completes_the_round_notifies() {
    let run = RunId::generate();
    let world = Rendezvous::host(&run, true).unwrap();
    let agent = Rendezvous::join(&run).unwrap();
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
    let world = Rendezvous::host(&run, true).unwrap();
    let agent = Rendezvous::join(&run).unwrap();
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
    let world = Rendezvous::host(&run, true).unwrap();
    let agent = Rendezvous::join(&run).unwrap();
    assert!(
        agent.answer(0),
        "hosted, no round opened yet (the realtime clock)"
    );
    world.open_round(0, 5);
    assert!(
        !agent.answer(0),
        "the control: an open round short of its count"
    );
}

#[test]
fn the_world_removes_the_page_and_a_page_made_first_by_an_agent_is_the_worlds() {
    let run = RunId::generate();
    let path = format!("/dev/shm{}", shm_name(&run));
    let agent = Rendezvous::join(&run).unwrap();
    let world = Rendezvous::host(&run, true).unwrap();
    world.open_round(3, 2);
    assert!(
        !agent.answer(3),
        "one page: the world's round is the agent's"
    );
    assert!(agent.world_waits_on_bell());
    drop(agent);
    assert!(std::path::Path::new(&path).exists(), "an agent leaves it");
    drop(world);
    assert!(
        !std::path::Path::new(&path).exists(),
        "the world removes it"
    );
}

#[test]
fn a_page_of_another_size_is_refused() {
    let run = RunId::generate();
    let name = shm_name(&run);
    let flags = OFlag::O_CREAT | OFlag::O_RDWR;
    let fd = shm_open(name.as_str(), flags, Mode::S_IRUSR | Mode::S_IWUSR).unwrap();
    nix::unistd::ftruncate(&fd, 4096).unwrap();
    let joined = Rendezvous::join(&run);
    shm_unlink(name.as_str()).unwrap();
    assert!(matches!(joined, Err(ServiceError::Rendezvous { .. })));
}

#[test]
fn round_words_are_never_the_closed_round_and_repeat_after_two_to_the_32_minus_one() {
    for tick in [0, 1, u64::from(u32::MAX) - 1, u64::from(u32::MAX), u64::MAX] {
        assert_ne!(round_of(tick), NO_ROUND, "tick {tick}");
        assert_eq!(round_of(tick) & u64::from(u32::MAX), 0, "tick {tick}");
    }
    assert_eq!(round_of(u64::from(u32::MAX)), round_of(0));
    assert_ne!(round_of(u64::from(u32::MAX) - 1), round_of(0));
}

#[test]
fn a_page_nobody_wrote_has_no_round_open_and_the_world_on_the_event() {
    let run = RunId::generate();
    let agent = Rendezvous::join(&run).unwrap();
    assert!(agent.answer(0), "no round: wake the world");
    assert!(!agent.world_waits_on_bell());
    drop(agent);
    shm_unlink(shm_name(&run).as_str()).unwrap();
    let world = Rendezvous::host(&run, false).unwrap();
    assert!(!world.world_waits_on_bell(), "a fleet with a manual agent");
}

#[test]
fn the_observed_bell_rings_every_sixteenth_frame_and_the_final_one() {
    let run = RunId::generate();
    let world = Rendezvous::host(&run, true).unwrap();
    let frames = world.frames();
    let observed = world.observed();
    let frames_at_start = frames.ticket();
    let header = |tick, flags| FrameHeader {
        tick,
        flags,
        ..FrameHeader::default()
    };
    let mut observed_rings = Vec::new();
    for tick in 0..40 {
        let before = observed.ticket();
        world.ring_frame(&header(tick, 0));
        if observed.ticket() != before {
            observed_rings.push(tick);
        }
    }
    assert_eq!(observed_rings, [0, 16, 32]);
    let before = observed.ticket();
    world.ring_frame(&header(41, FrameHeader::FINAL));
    assert_ne!(observed.ticket(), before, "the final frame rings it");
    assert_eq!(frames.ticket(), Ticket(frames_at_start.0 + 41));
}

#[test]
fn a_sleeper_past_its_ticket_is_woken_by_the_next_ring() {
    let run = RunId::generate();
    let world = Rendezvous::host(&run, true).unwrap();
    std::thread::scope(|scope| {
        let agent = scope.spawn(|| {
            let sleeper = Rendezvous::join(&run).unwrap();
            let bell = sleeper.frames();
            let ticket = bell.ticket();
            let started = Instant::now();
            let rung = bell.sleep_past(ticket, Duration::from_secs(10)).unwrap();
            (rung, started.elapsed())
        });
        std::thread::sleep(Duration::from_millis(100));
        world.ring_frame(&FrameHeader::default());
        let (rung, slept) = agent.join().unwrap();
        assert!(rung);
        assert!(
            slept < Duration::from_secs(5),
            "woken, not timed out: {slept:?}"
        );
    });
    let bell = world.frames();
    let stale = bell.ticket();
    world.ring_frame(&FrameHeader::default());
    assert!(
        bell.sleep_past(stale, Duration::from_secs(10)).unwrap(),
        "a ring after the ticket ends the sleep at once"
    );
    assert!(
        !bell
            .sleep_past(bell.ticket(), Duration::from_millis(10))
            .unwrap()
    );
}

#[test]
fn an_answer_rings_the_bell_the_world_sleeps_on() {
    let run = RunId::generate();
    let world = Rendezvous::host(&run, true).unwrap();
    let agent = Rendezvous::join(&run).unwrap();
    let bell = world.answered();
    assert!(
        !bell
            .sleep(Duration::from_millis(10), &mut || false)
            .unwrap(),
        "nothing rang: the timeout"
    );
    assert!(
        bell.sleep(Duration::from_secs(10), &mut || true).unwrap(),
        "what it announces is there: no sleep"
    );
    std::thread::scope(|scope| {
        let sleeping = scope.spawn(|| bell.sleep(Duration::from_secs(10), &mut || false));
        std::thread::sleep(Duration::from_millis(50));
        ring(&agent.shared().answered);
        assert!(sleeping.join().unwrap().unwrap());
    });
}

#[test]
fn answers_from_many_threads_notify_once_the_count_is_reached() {
    let run = RunId::generate();
    let world = Rendezvous::host(&run, true).unwrap();
    world.open_round(1, 64);
    let notified: usize = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..4)
            .map(|_| {
                scope.spawn(|| {
                    let agent = Rendezvous::join(&run).unwrap();
                    (0..16).filter(|_| agent.answer(1)).count()
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().unwrap()).sum()
    });
    assert_eq!(notified, 1, "exactly the 64th answer");
}

#[test]
fn a_paced_world_waits_for_the_log_and_an_unpaced_one_never_does() {
    let run = RunId::generate();
    let world = Rendezvous::host(&run, true).unwrap();
    let short = Duration::from_millis(10);
    assert!(
        world.wait_for_log(10_000, short).unwrap(),
        "nobody paces it (a replay, a test)"
    );
    let log = Rendezvous::join(&run).unwrap();
    log.pace_world();
    assert!(world.wait_for_log(LOG_AHEAD - 1, short).unwrap());
    assert!(
        !world.wait_for_log(LOG_AHEAD, short).unwrap(),
        "the control: as far ahead as the log allows, it waits"
    );
    log.logged(1);
    assert!(world.wait_for_log(LOG_AHEAD, short).unwrap());
    // Across the wrap of the 32-bit word.
    let far = u64::from(u32::MAX) + 5;
    log.logged(far);
    assert!(world.wait_for_log(far + LOG_AHEAD - 1, short).unwrap());
    assert!(!world.wait_for_log(far + LOG_AHEAD, short).unwrap());
    // A world asleep on the log wakes when the log takes frames in.
    std::thread::scope(|scope| {
        let waiting = scope.spawn(|| {
            // The world's page, mapped again in this thread.
            let world = Rendezvous::join(&run).unwrap();
            let started = Instant::now();
            let woken = world.wait_for_log(far + LOG_AHEAD, Duration::from_secs(10));
            (woken, started.elapsed())
        });
        std::thread::sleep(Duration::from_millis(50));
        log.logged(far + 1);
        let (woken, slept) = waiting.join().unwrap();
        assert!(woken.is_ok());
        assert!(
            slept < Duration::from_secs(5),
            "woken, not timed out: {slept:?}"
        );
    });
    assert!(world.wait_for_log(far + LOG_AHEAD, short).unwrap());
}

#[test]
fn hosting_keeps_a_pace_the_supervisor_set_first() {
    let run = RunId::generate();
    let log = Rendezvous::join(&run).unwrap();
    log.pace_world();
    let world = Rendezvous::host(&run, true).unwrap();
    assert!(
        !world
            .wait_for_log(LOG_AHEAD, Duration::from_millis(1))
            .unwrap()
    );
}
