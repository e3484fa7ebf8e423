//! Tests of module `journal`.

use super::*;

fn row(seed: u64) -> Row {
    Row {
        latency_s: Some(0.005),
        jitter_s: None,
        loss: Some(0.1),
        seed,
        min_distance_m: Some(0.412_345_678_912_345_6),
        collisions: 0,
        crashed: 0,
        final_error_max_m: 0.01,
        final_error_mean_m: 1e-17,
        ok: true,
    }
}

fn temp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

#[test]
fn rows_appended_read_back_by_index() {
    let dir = temp();
    assert!(
        read(dir.path()).unwrap().is_empty(),
        "no journal: nothing finished"
    );
    let earlier = Finished::from([(4, row(1))]);
    let mut journal = Journal::start(dir.path(), &earlier).unwrap();
    journal.append(0, &row(2)).unwrap();
    journal.append(7, &row(3)).unwrap();
    let finished = read(dir.path()).unwrap();
    assert_eq!(
        finished,
        Finished::from([(0, row(2)), (4, row(1)), (7, row(3))])
    );
}

#[test]
fn a_line_a_kill_cut_short_is_dropped_and_gone_after_a_restart() {
    let dir = temp();
    let mut journal = Journal::start(dir.path(), &Finished::new()).unwrap();
    journal.append(2, &row(1)).unwrap();
    drop(journal);
    let path = dir.path().join(JOURNAL_CSV);
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str("5,0.005,,0.1,2,0.41");
    std::fs::write(&path, &text).unwrap();
    let finished = read(dir.path()).unwrap();
    assert_eq!(finished, Finished::from([(2, row(1))]));
    // Started again from what was read, the journal no longer holds the cut line.
    let mut journal = Journal::start(dir.path(), &finished).unwrap();
    journal.append(5, &row(2)).unwrap();
    assert_eq!(
        read(dir.path()).unwrap(),
        Finished::from([(2, row(1)), (5, row(2))])
    );
    // A header cut short: nothing finished.
    std::fs::write(&path, "index,laten").unwrap();
    assert!(read(dir.path()).unwrap().is_empty());
}

#[test]
fn damage_inside_the_journal_is_refused_with_its_line() {
    let dir = temp();
    let mut journal = Journal::start(dir.path(), &Finished::new()).unwrap();
    journal.append(2, &row(1)).unwrap();
    journal.append(3, &row(2)).unwrap();
    let path = dir.path().join(JOURNAL_CSV);
    let good = std::fs::read_to_string(&path).unwrap();
    for (damaged, expected) in [
        (
            good.replacen("3,0.005", "x,0.005", 1),
            "line 3: index `x` is not a count",
        ),
        (
            good.replacen(",true\n3,", ",maybe\n3,", 1),
            "line 2: ok `maybe`",
        ),
        (
            good.replacen("3,0.005", "2,0.005", 1),
            "line 3: grid point 2 is in the journal twice",
        ),
        (good.replacen("index,", "", 1), "line 1 is not the header"),
    ] {
        std::fs::write(&path, &damaged).unwrap();
        let e = read(dir.path()).unwrap_err();
        assert!(e.starts_with(expected), "{e}");
    }
    // The negative control: the undamaged journal reads.
    std::fs::write(&path, &good).unwrap();
    assert_eq!(read(dir.path()).unwrap().len(), 2);
}
