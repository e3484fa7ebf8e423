"""swarm from Python: read a run's recording, watch a live run, script runs, and fly a
vehicle whose software is Python. The Rust binary ``swarm`` does the work; this package
only reads what it writes and speaks its shared-memory protocol.

- :func:`read` — ``run.mcap`` as a pandas DataFrame per topic;
- :func:`live` — the frames of a running swarm as they come (iceoryx2);
- :func:`run`, :func:`start` — ``swarm run`` for scripted experiments;
- :func:`swarm.agent.fly` — one vehicle's agent loop, in lockstep with the world.
"""

from .live import Frame, Live, live
from .read import RecordingError, positions, read, topic_counts
from .run import Result, Started, run, start

__all__ = [
    "Frame",
    "Live",
    "RecordingError",
    "Result",
    "Started",
    "live",
    "positions",
    "read",
    "run",
    "start",
    "topic_counts",
]
