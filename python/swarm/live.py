"""Reading the frames of a running swarm as they are published."""

from __future__ import annotations

import ctypes
import itertools
import os
import time
from dataclasses import dataclass
from typing import Any, Iterator

import iceoryx2 as iox2
import numpy as np
import numpy.typing as npt

from .cli import live_runs
from .connect import Run, port
from .wire import VehicleState

#: A frame entry as a NumPy structured type, the layout of :class:`VehicleState`.
STATE_DTYPE = np.dtype(VehicleState)
#: A lossless reader's frame buffer (``ipc/src/qos.rs``, FRAME_BUFFER).
_READER_BUFFER = 64
_IDLE_CHECK_S = 0.1
_readers = itertools.count()


@dataclass(frozen=True)
class Frame:
    """One frame of a live run: every vehicle's state at one tick."""

    tick: int
    time_s: float
    #: The frame after the last control tick; the run ends with it.
    final: bool
    #: One entry per vehicle in vehicle order, fields ``position`` (m, NED),
    #: ``velocity``, ``attitude`` ([eta, q1, q2, q3]), ``angular_velocity``, ``id``.
    states: npt.NDArray[np.void]

    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """Every vehicle's position, shape (vehicles, 3)."""
        positions: npt.NDArray[np.float64] = self.states["position"]
        return positions


def frame_states(sample: Any) -> npt.NDArray[np.void]:
    """A copy of a frame sample's states (the sample can be released after)."""
    # The header counts the entries; the 0.10 binding's `payload().len()` gives bytes
    # for a slice of this type.
    entries = sample.header.number_of_elements
    raw = ctypes.string_at(sample.payload_ptr, entries * STATE_DTYPE.itemsize)
    return np.frombuffer(raw, dtype=STATE_DTYPE)


class Live:
    """An iterator over the frames of a live run, subscribed from its creation on
    (:func:`live`)."""

    def __init__(self, run: str | None, swarm: str | None, timeout_s: float) -> None:
        if run is None:
            runs = live_runs(swarm)
            if len(runs) != 1:
                raise LookupError(
                    f"give the run id: {len(runs)} live runs ({', '.join(runs) or 'none'})"
                )
            run = runs[0]
        self.run = run
        self.timeout_s = timeout_s
        name = f"python-{os.getpid()}-{next(_readers)}"
        self._ipc = Run(run, name, swarm)
        self._frames = self._ipc.frame_subscriber(name, _READER_BUFFER)
        self._ready = port(self._ipc.event("frame-ready").listener_builder(), name)
        self._done = False

    def __iter__(self) -> Iterator[Frame]:
        return self

    def __next__(self) -> Frame:
        if self._done:
            raise StopIteration
        last = time.monotonic()
        while (sample := self._frames.receive()) is None:
            if time.monotonic() - last > self.timeout_s:
                raise TimeoutError(f"run {self.run}: no frame for {self.timeout_s} s")
            self._ready.timed_wait(iox2.Duration.from_secs_f64(_IDLE_CHECK_S))
        header = sample.user_header().contents
        frame = Frame(
            int(header.tick), header.sim_time_ns * 1e-9, header.is_final(), frame_states(sample)
        )
        sample.delete()
        self._done = frame.final
        return frame


def live(run: str | None = None, *, swarm: str | None = None, timeout_s: float = 10.0) -> Live:
    """The frames of the live run ``run`` (default: the only live run) from now until
    its final frame; subscribed when this returns.

    A reader that subscribes before the run's frame 0 (a run waiting for a
    ``--manual-agent``) is one the world never drops a frame for: it gets every frame,
    and the world waits for it while its buffer of 64 frames is full (so keep up, or
    the run fails after 10 s). One that comes later may miss frames when it falls
    behind, and never slows the run. Raises ``TimeoutError`` after ``timeout_s`` without
    a frame."""
    return Live(run, swarm, timeout_s)
