"""Every vehicle of c1-goal flown by a Python program that ``swarm run`` starts
(``--agent-cmd``, as a scenario's ``[external]`` table does): the formation converges
with no pair inside the safety radius, and the run repeats bit for bit."""

from __future__ import annotations

import sys
from pathlib import Path

import swarm
from conftest import EXAMPLES, SCENARIO

AGENT = f"{sys.executable} {EXAMPLES / 'formation.py'}"


def test_twelve_python_vehicles_form_c1_goal_s_circle(swarm_bin: str, tmp_path: Path) -> None:
    result = swarm.run(SCENARIO, tmp_path, duration=12, agent_cmd=AGENT)
    assert result.exit_code == 0, result.stderr
    summary = result.summary
    assert summary["controller"] == "external"
    assert summary["collisions"] == 0
    assert summary["min_inter_agent_distance_m"] > summary["safety_radius_m"]
    assert summary["comm"]["deadline_misses"] == 0
    for agent in summary["agents"]:
        assert agent["outcome"] == "completed", agent
        assert agent["final_position_error_m"] <= 0.05, agent


def test_a_run_of_python_vehicles_repeats_bit_for_bit(swarm_bin: str, tmp_path: Path) -> None:
    frames = []
    for name in ("first", "second"):
        result = swarm.run(SCENARIO, tmp_path / name, duration=1, agent_cmd=AGENT)
        assert result.exit_code == 0, result.stderr
        frames.append(swarm.read(result.out, topics=["/frame"])["/frame"])
    assert len(frames[0]) == 501 * 12
    assert frames[0].equals(frames[1])
