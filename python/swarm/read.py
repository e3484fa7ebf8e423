"""Reading a run's ``run.mcap`` into pandas: one DataFrame per topic.

The recording is protobuf with its schemas inside, so this decodes it with the generic
``mcap-protobuf-support`` decoder and flattens each message by its descriptor: a column
per scalar field, ``_x``/``_y``/``_z`` columns for a 3-vector (``_0``… for other repeated
numbers, e.g. ``attitude_0`` = eta), a row per vehicle for messages that hold one entry
per vehicle (``/frame``, ``/truth``, ``/comm``), and ``time_s``, the message's log time.
Vehicle ids are in a column ``vehicle``. Field names and units are those of the Rust
wire types (``position`` in m, NED).
"""

from __future__ import annotations

from collections import defaultdict
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any, Iterable, Iterator

import numpy as np
import numpy.typing as npt
import pandas as pd
from google.protobuf.descriptor import FieldDescriptor
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

#: The topics that exist for the Foxglove 3D view and duplicate the others; read them by
#: naming them.
VIEW_TOPICS = ("/tf", "/scene", "/log")
#: Repeated message fields whose entries become rows (one per vehicle or link).
_ROWS = ("vehicles", "links")
_AXES = "xyz"


class RecordingError(ValueError):
    """A file that is not a readable recording (truncated, damaged, forged, or no MCAP at
    all): the message names the file and the byte the reader had reached."""


@contextmanager
def _reading(path: str | Path) -> Iterator[IO[bytes]]:
    """``path``'s recording opened for reading; whatever the MCAP and protobuf readers
    raise on a damaged file (``struct.error``, a decompression error, ``MemoryError`` for
    a forged length, ...) becomes a :class:`RecordingError`."""
    file = recording(path)
    with open(file, "rb") as f:
        try:
            yield f
        except RecordingError:
            raise
        except (Exception, MemoryError) as e:
            at = f.tell() if not f.closed else "?"
            raise RecordingError(
                f"{file}: not a readable recording (at byte {at}: {type(e).__name__}: {e})"
            ) from e


def recording(path: str | Path) -> Path:
    """``path`` itself, or the ``run.mcap`` in the run directory ``path``."""
    p = Path(path)
    return p / "run.mcap" if p.is_dir() else p


def topic_counts(path: str | Path) -> dict[str, int]:
    """The topics of a recording with their message counts; :class:`RecordingError` for a
    damaged file or one without a summary."""
    with _reading(path) as f:
        summary = make_reader(f).get_summary()
    if summary is None:
        raise RecordingError(
            f"{path}: no summary (an unfinished recording: swarm recover it)"
        )
    counts = summary.statistics.channel_message_counts if summary.statistics else {}
    return {c.topic: counts.get(c.id, 0) for c in summary.channels.values()}


def read(
    path: str | Path, topics: Iterable[str] | None = None
) -> dict[str, pd.DataFrame]:
    """The recording at ``path`` (a ``run.mcap`` or its run directory) as a DataFrame per
    topic; by default every topic but the Foxglove view's (:data:`VIEW_TOPICS`).
    :class:`RecordingError` for a damaged file, naming it and the byte reached."""
    wanted = None if topics is None else set(topics)
    rows: dict[str, list[dict[str, Any]]] = defaultdict(list)
    with _reading(path) as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        decoded = reader.iter_decoded_messages(
            topics=None if wanted is None else sorted(wanted)
        )
        for _, channel, message, proto in decoded:
            topic = channel.topic
            if wanted is None and topic in VIEW_TOPICS:
                continue
            _flatten(proto, message.log_time * 1e-9, rows[topic])
    return {topic: pd.DataFrame(r) for topic, r in rows.items()}


def positions(frames: pd.DataFrame) -> npt.NDArray[np.float64]:
    """Every vehicle's position at every frame of a ``/frame`` DataFrame, shape
    (frames, vehicles, 3), in tick and vehicle order."""
    ordered = frames.sort_values(["tick", "vehicle"])
    vehicles = ordered["vehicle"].nunique()
    xyz = ordered[["position_x", "position_y", "position_z"]].to_numpy()
    return xyz.reshape(-1, vehicles, 3)


def _flatten(message: Any, time_s: float, out: list[dict[str, Any]]) -> None:
    """Appends ``message``'s rows to ``out``."""
    row: dict[str, Any] = {"time_s": time_s}
    entries = None
    for field in message.DESCRIPTOR.fields:
        if field.name in _ROWS and field.type == FieldDescriptor.TYPE_MESSAGE:
            entries = getattr(message, field.name)
        else:
            _columns(message, field, "", row)
    if entries is None:
        out.append(row)
        return
    for entry in entries:
        full = dict(row)
        for field in entry.DESCRIPTOR.fields:
            _columns(entry, field, "", full)
        out.append(full)


def _columns(message: Any, field: FieldDescriptor, prefix: str, row: dict[str, Any]) -> None:
    name = prefix + ("vehicle" if field.name == "id" and not prefix else field.name)
    value = getattr(message, field.name)
    repeated = field.is_repeated
    if field.type == FieldDescriptor.TYPE_MESSAGE:
        if repeated:
            row[name] = [str(v) for v in value]
        elif message.HasField(field.name):
            for sub in field.message_type.fields:
                _columns(value, sub, name + "_", row)
        return
    if field.enum_type is not None:
        to_name = field.enum_type.values_by_number
        if repeated:
            row[name] = [to_name[v].name for v in value]
        else:
            row[name] = to_name[value].name if value in to_name else value
        return
    if repeated:
        suffixes = _AXES if len(value) == 3 else [str(i) for i in range(len(value))]
        for suffix, v in zip(suffixes, value):
            row[f"{name}_{suffix}"] = v
        return
    if field.has_presence and not message.HasField(field.name):
        row[name] = None
        return
    row[name] = value
