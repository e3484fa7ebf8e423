"""A live multi-process run with vehicle 3 flown by the Python hover example: the frames
read live against summary.json and the recording, and the Python vehicle's flight."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import swarm
from conftest import SCENARIO, python_example

VEHICLE = 3
#: The hover example's final position error bound after 10 s (measured: 5e-5 m).
HOVER_ERROR_M = 1e-3


def min_distance(positions: np.ndarray) -> float:
    d = positions[:, None, :] - positions[None, :, :]
    squared = (d * d).sum(axis=2)
    return float(np.sqrt(squared[np.triu_indices(len(positions), 1)].min()))


def test_a_python_vehicle_flies_in_lockstep_and_a_live_reader_sees_every_frame(
    swarm_bin: str, tmp_path: Path
) -> None:
    with swarm.start(SCENARIO, tmp_path, manual_agents=[VEHICLE], duration=10) as started:
        # Subscribed before the agent connects, so before frame 0: a reader that gets
        # every frame.
        frames = swarm.live(started.run_id)
        hover = python_example(
            "hover.py", str(started.scenario), "--run", started.run_id, "--vehicle", str(VEHICLE)
        )
        try:
            seen = [(f.tick, f.final, f.positions.copy(), f.states) for f in frames]
            out, err = hover.communicate(timeout=60)
        finally:
            hover.kill()
        assert hover.returncode == 0, err
        result = started.wait(60)
    summary = result.summary

    assert result.exit_code == 0, result.stderr
    assert not summary["comm"].get("lockstep_broken", False)
    assert summary["comm"]["deadline_misses"] == 0
    assert summary["commands_rejected"] == 0
    agent = summary["agents"][VEHICLE]
    assert agent["outcome"] == "completed"
    assert agent["final_position_error_m"] < HOVER_ERROR_M, agent
    assert f"vehicle {VEHICLE}: {summary['ticks']} commands, completed: True" in out

    ticks = [tick for tick, _, _, _ in seen]
    assert ticks == list(range(summary["ticks"] + 1)), "every frame, in order, once"
    assert [final for _, final, _, _ in seen] == [False] * summary["ticks"] + [True]
    last = seen[-1][3]
    for a in summary["agents"]:
        state = last[a["id"]]
        assert list(state["position"]) == a["final_state"]["position"]
        assert list(state["attitude"]) == a["final_state"]["attitude"]
    closest = min(min_distance(p) for _, _, p, _ in seen)
    assert np.isclose(closest, summary["min_inter_agent_distance_m"], rtol=1e-12)

    recorded = swarm.positions(swarm.read(result.out, topics=["/frame"])["/frame"])
    assert np.array_equal(recorded, np.stack([p for _, _, p, _ in seen]))


def test_a_run_with_the_python_vehicle_repeats_bit_for_bit(swarm_bin: str, tmp_path: Path) -> None:
    frames = []
    for name in ("first", "second"):
        out = tmp_path / name
        hover = python_example(
            "hover.py", str(SCENARIO), "--vehicle", str(VEHICLE), "--duration", "2",
            "--out", str(out),
        )
        printed, err = hover.communicate(timeout=60)
        assert hover.returncode == 0, err
        assert "lockstep broken: False" in printed
        frames.append(swarm.read(out, topics=["/frame"])["/frame"])
    assert len(frames[0]) == 1001 * 12
    assert frames[0].equals(frames[1])
