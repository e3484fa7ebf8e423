"""Plot a recorded run: each vehicle's path seen from above, and the closest pair's
distance over time against the safety radius.

    swarm run scenarios/c1-goal.toml
    python3 python/examples/plot_run.py out/c1-goal            # writes out/c1-goal/run.png

Needs matplotlib (`pip install -e 'python[examples]'`).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import swarm  # noqa: E402


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 1
    run = Path(sys.argv[1])
    data = swarm.read(run, topics=["/frame", "/safety"])
    positions = swarm.positions(data["/frame"])
    safety = data["/safety"]
    summary = json.loads((run / "summary.json").read_text())

    fig, (top, distance) = plt.subplots(1, 2, figsize=(12, 5))
    for v in range(positions.shape[1]):
        # North up, east right.
        top.plot(positions[:, v, 1], positions[:, v, 0], lw=0.8)
        top.plot(positions[0, v, 1], positions[0, v, 0], "o", ms=3, color="grey")
    top.set(xlabel="east (m)", ylabel="north (m)", title=f"{summary['scenario']}: paths")
    top.set_aspect("equal")
    distance.plot(safety["time_s"], safety["min_distance_m"], lw=0.8)
    distance.axhline(summary["safety_radius_m"], color="red", ls="--", label="safety radius")
    distance.set(xlabel="t (s)", ylabel="closest pair (m)", title="minimum inter-agent distance")
    distance.legend()
    fig.tight_layout()
    png = run / "run.png"
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
