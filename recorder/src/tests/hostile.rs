//! Hostile recordings: thousands of mutated copies of a fresh recording — truncated, bits
//! flipped, a record's or a chunk's length set to 2⁴⁰–2⁶³, zeroed, a wrong magic, random
//! bytes — into every reader of a recording (`inspect`, `recover`, `Recording::open`, on
//! which `verify`, `report` and `replay` stand, and `bounded::messages`, which `replay
//! --live` reads with). Each must end with a result or an error, never a panic, and
//! allocate no more than the file can hold.

use std::panic::{AssertUnwindSafe, catch_unwind};

use super::*;

/// A seeded SplitMix64: the same mutations on every run.
struct Mutations(u64);

impl Mutations {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    /// A huge length: 2⁴⁰ to 2⁶³ and a little.
    fn huge(&mut self) -> u64 {
        (1u64 << (40 + self.below(24))) + self.below(1 << 16) as u64
    }
}

/// The offsets of the records of `bytes` (an MCAP file): opcode byte, then an 8-byte
/// little-endian length, from just after the 8-byte magic.
fn record_offsets(bytes: &[u8]) -> Vec<usize> {
    let mut offsets = Vec::new();
    let mut at = mcap::MAGIC.len();
    while at + 9 <= bytes.len() {
        offsets.push(at);
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap());
        match usize::try_from(len)
            .ok()
            .and_then(|l| (at + 9).checked_add(l))
        {
            Some(next) if next <= bytes.len() => at = next,
            _ => break,
        }
    }
    offsets
}

fn put_u64(bytes: &mut [u8], at: usize, value: u64) {
    if at + 8 <= bytes.len() {
        bytes[at..at + 8].copy_from_slice(&value.to_le_bytes());
    }
}

/// One mutated copy of `original`, and what was done to it.
fn mutate(original: &[u8], records: &[usize], m: &mut Mutations) -> (Vec<u8>, &'static str) {
    let mut bytes = original.to_vec();
    let what = match m.below(9) {
        0 => {
            bytes.truncate(m.below(original.len()));
            "truncated"
        }
        1 => {
            for _ in 0..=m.below(8) {
                let at = m.below(bytes.len());
                bytes[at] ^= 1 << m.below(8);
            }
            "bits flipped"
        }
        2 => {
            let record = records[m.below(records.len())];
            let huge = m.huge();
            put_u64(&mut bytes, record + 1, huge);
            "a record length 2^40-2^63"
        }
        3 => {
            // A chunk's uncompressed size, or its compressed size (the chunk body starts
            // with start time, end time, uncompressed size, CRC, compression, …).
            let chunks: Vec<usize> = records
                .iter()
                .copied()
                .filter(|&r| bytes[r] == mcap::records::op::CHUNK)
                .collect();
            let chunk = chunks[m.below(chunks.len())];
            let huge = m.huge();
            put_u64(&mut bytes, chunk + 9 + 16, huge);
            "a chunk's uncompressed size 2^40-2^63"
        }
        4 => {
            let record = records[m.below(records.len())];
            put_u64(&mut bytes, record + 1, 0);
            "a record length 0"
        }
        5 => {
            bytes[m.below(8)] ^= 0xff;
            "a wrong magic"
        }
        6 => {
            let n = m.below(4096);
            bytes = (0..n).map(|_| m.next() as u8).collect();
            "random bytes"
        }
        7 => {
            let at = m.below(bytes.len());
            let huge = m.huge();
            put_u64(&mut bytes, at, huge);
            "a huge number anywhere"
        }
        _ => {
            let at = m.below(bytes.len());
            let n = m.below(64).min(bytes.len() - at);
            bytes[at..at + n].fill(0);
            "zeroed bytes"
        }
    };
    (bytes, what)
}

/// Every reader of a recording on the file at `path`; `Err` names the one that panicked.
fn read_every_way(path: &Path, out: &Path) -> Result<(), String> {
    let readers: [(&str, &dyn Fn()); 4] = [
        ("inspect", &|| drop(inspect(path))),
        // What `replay --live` reads every message with.
        ("bounded::messages", &|| {
            let bytes = std::fs::read(path).unwrap();
            drop(crate::bounded::messages(&bytes, |_| Ok::<(), ()>(())));
        }),
        ("Recording::open", &|| drop(Recording::open(path))),
        ("recover", &|| {
            let _ = std::fs::remove_file(out);
            drop(recover(path, Some(out)))
        }),
    ];
    for (name, read) in readers {
        catch_unwind(AssertUnwindSafe(read)).map_err(|_| name.to_owned())?;
    }
    Ok(())
}

/// The number of mutated files of the regular suite; `SWARM_MUTATIONS` sets another (the
/// long run docs/recording.md reports).
fn mutated_files() -> u64 {
    std::env::var("SWARM_MUTATIONS")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(10_000)
}

#[test]
fn ten_thousand_mutated_recordings_meet_every_reader_without_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    // A small recording of several chunks: 40 frames of 12 vehicles, flushed every 10.
    let (_, original) = killed_and_finished(&path, 40, 10);
    let records = record_offsets(&original);
    assert!(records.len() > 10, "{} records", records.len());
    let (file, out) = (dir.path().join("mutated.mcap"), dir.path().join("out.mcap"));
    let mut m = Mutations(0x5eed);
    let mut panics = Vec::new();
    // Silence the default hook's message for each caught panic; count them instead.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let files = mutated_files();
    let started = std::time::Instant::now();
    for i in 0..files {
        let (bytes, what) = mutate(&original, &records, &mut m);
        std::fs::write(&file, &bytes).unwrap();
        if let Err(reader) = read_every_way(&file, &out) {
            panics.push(format!("file {i} ({what}): {reader} panicked"));
        }
    }
    std::panic::set_hook(hook);
    eprintln!(
        "{files} mutated files, {} panics, in {:.0} s",
        panics.len(),
        started.elapsed().as_secs_f64()
    );
    assert!(
        panics.is_empty(),
        "{} of {files}:\n{}",
        panics.len(),
        panics.join("\n")
    );
}

#[test]
fn the_mutations_reach_the_readers() {
    // The negative control of the test above: the mutations are not all refused at the
    // door. Some mutated files still open (damage in a message's payload that decodes),
    // some are recovered, and every kind of mutation happens.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let (_, original) = killed_and_finished(&path, 40, 10);
    let records = record_offsets(&original);
    let (file, out) = (dir.path().join("mutated.mcap"), dir.path().join("out.mcap"));
    let mut m = Mutations(0x5eed);
    let (mut opened, mut rebuilt, mut kinds) = (0, 0, BTreeSet::new());
    for _ in 0..500 {
        let (bytes, what) = mutate(&original, &records, &mut m);
        kinds.insert(what);
        std::fs::write(&file, &bytes).unwrap();
        opened += u32::from(Recording::open(&file).is_ok());
        let _ = std::fs::remove_file(&out);
        rebuilt += u32::from(matches!(
            recover(&file, Some(&out)),
            Ok(Recovery::Rebuilt(_))
        ));
    }
    assert_eq!(kinds.len(), 9, "{kinds:?}");
    assert!(opened > 10 && opened < 490, "{opened} of 500 opened");
    assert!(rebuilt > 50, "{rebuilt} of 500 rebuilt");
}
