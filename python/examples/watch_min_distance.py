"""Watch a live run's minimum inter-agent distance as it flies.

    swarm run scenarios/c1-goal.toml --clock realtime &
    python3 python/examples/watch_min_distance.py            # the only live run
    python3 python/examples/watch_min_distance.py RUN         # or name it (swarm services)

Prints, every half second of simulated time, the closest pair now and the closest so
far; at the end, the closest approach (which `summary.json` has too).
"""

from __future__ import annotations

import sys

import numpy as np

import swarm


def closest_pair(positions: np.ndarray) -> tuple[float, int, int]:
    d = positions[:, None, :] - positions[None, :, :]
    squared = (d * d).sum(axis=2)
    i, j = np.triu_indices(len(positions), 1)
    k = int(squared[i, j].argmin())
    return float(np.sqrt(squared[i[k], j[k]])), int(i[k]), int(j[k])


def main() -> int:
    run = sys.argv[1] if len(sys.argv) > 1 else None
    best = (float("inf"), -1, -1, 0.0)
    next_print = 0.0
    frames = 0
    for frame in swarm.live(run):
        frames += 1
        if len(frame.states) < 2:
            continue
        distance, i, j = closest_pair(frame.positions)
        if distance < best[0]:
            best = (distance, i, j, frame.time_s)
        if frame.time_s >= next_print or frame.final:
            print(f"t = {frame.time_s:6.2f} s  now {distance:.3f} m ({i}, {j})  "
                  f"closest so far {best[0]:.3f} m ({best[1]}, {best[2]}) at {best[3]:.2f} s")
            next_print = frame.time_s + 0.5
    print(f"{frames} frames read; closest approach {best[0]:.4f} m, vehicles {best[1]} and "
          f"{best[2]} at t = {best[3]:.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
