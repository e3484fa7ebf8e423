"""Damaged and forged recordings into :func:`swarm.read` and :func:`swarm.topic_counts`:
each ends with a result or a :class:`swarm.RecordingError` naming the file, never another
exception, and within seconds."""

from __future__ import annotations

import random
import struct
from pathlib import Path

import pytest

import swarm


def _mutated(original: bytes, rng: random.Random) -> bytes:
    data = bytearray(original)
    kind = rng.randrange(5)
    if kind == 0:  # truncated
        return bytes(data[: rng.randrange(len(data))])
    if kind == 1:  # bits flipped
        for _ in range(rng.randrange(1, 8)):
            at = rng.randrange(len(data))
            data[at] ^= 1 << rng.randrange(8)
    elif kind == 2:  # a huge length anywhere (a record's, a chunk's uncompressed size)
        at = rng.randrange(len(data) - 8)
        huge = (1 << rng.randrange(40, 63)) + rng.randrange(1 << 16)
        data[at : at + 8] = struct.pack("<Q", huge)
    elif kind == 3:  # zeroed bytes
        at = rng.randrange(len(data))
        n = min(rng.randrange(64), len(data) - at)
        data[at : at + n] = bytes(n)
    else:  # random bytes
        return bytes(rng.randrange(256) for _ in range(rng.randrange(4096)))
    return bytes(data)


def test_mutated_recordings_raise_recording_error_or_read(
    recorded: swarm.Result, tmp_path: Path
) -> None:
    original = (recorded.out / "run.mcap").read_bytes()
    rng = random.Random(0x5EED)
    target = tmp_path / "mutated.mcap"
    outcomes = {"read": 0, "refused": 0}
    for i in range(300):
        target.write_bytes(_mutated(original, rng))
        for reader in (swarm.read, swarm.topic_counts):
            try:
                reader(target)
                outcomes["read"] += 1
            except swarm.RecordingError as e:
                assert str(target) in str(e), f"mutation {i}: {e}"
                outcomes["refused"] += 1
    # The negative control: the mutations reach the readers, and some files still read.
    assert outcomes["refused"] > 100, outcomes
    assert outcomes["read"] > 10, outcomes


def test_a_file_that_is_no_recording_is_refused_by_name(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    path.write_bytes(b"not an mcap file at all")
    with pytest.raises(swarm.RecordingError, match="run.mcap: not a readable recording"):
        swarm.read(path)
    with pytest.raises(swarm.RecordingError, match="run.mcap: not a readable recording"):
        swarm.topic_counts(path)
