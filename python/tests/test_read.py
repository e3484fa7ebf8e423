"""A recording read into pandas, against the run's summary.json and the Rust agents'
telemetry."""

from __future__ import annotations

import math

import numpy as np

import swarm
from swarm.agent import perceive
from swarm.live import STATE_DTYPE


def test_frames_match_the_summary(recorded: swarm.Result) -> None:
    summary = recorded.summary
    data = swarm.read(recorded.out)
    assert {"/frame", "/command", "/telemetry", "/safety", "/events"} <= set(data)
    assert "/tf" not in data, "the 3D view's topics only when asked for"
    counts = swarm.topic_counts(recorded.recording)
    assert counts["/frame"] == summary["frames_recorded"]
    assert counts["/telemetry"] == len(data["/telemetry"])
    frames = data["/frame"]
    vehicles = summary["vehicles"]
    assert len(frames) == summary["frames_recorded"] * vehicles
    assert frames["tick"].max() == summary["ticks"]
    positions = swarm.positions(frames)
    assert positions.shape == (summary["frames_recorded"], vehicles, 3)
    for agent in summary["agents"]:
        assert list(positions[-1, agent["id"]]) == agent["final_state"]["position"]
    last = frames[frames["tick"] == summary["ticks"]].sort_values("vehicle")
    assert np.isclose(last["time_s"].iloc[0], summary["sim_time_s"])
    assert list(last["attitude_0"]) == [a["final_state"]["attitude"][0] for a in summary["agents"]]
    safety = data["/safety"]["min_distance_m"]
    assert safety.min() == summary["min_inter_agent_distance_m"]
    commands = data["/command"]
    # 10 Hz by default (``--sample-rate``): every 50th tick of the 500 Hz run, each agent's.
    sampled = list(range(0, summary["ticks"], 50))
    assert sorted(set(commands["tick"])) == sampled
    assert len(commands) == vehicles * len(sampled) <= summary["comm"]["commands_applied"]
    assert set(commands["kind"]) == {"thrust_torque"}


def test_the_python_sensing_rule_sees_the_neighbours_the_rust_agents_saw(
    recorded: swarm.Result,
) -> None:
    data = swarm.read(recorded.out, topics=["/frame", "/telemetry"])
    frames, telemetry = data["/frame"], data["/telemetry"]
    radius = 5.0  # c1-goal's sensing radius
    counts = telemetry.set_index(["tick", "vehicle"])["neighbours"]
    seen = set()
    # Every 50th frame that a command answered (the final one has none).
    for tick in range(0, int(frames["tick"].max()), 50):
        frame = frames[frames["tick"] == tick].sort_values("vehicle")
        states = np.zeros(len(frame), dtype=STATE_DTYPE)
        states["id"] = frame["vehicle"]
        states["position"] = frame[["position_x", "position_y", "position_z"]]
        states["velocity"] = frame[["velocity_x", "velocity_y", "velocity_z"]]
        for vehicle in range(len(frame)):
            p = perceive(tick, 0, states, vehicle, radius)
            assert len(p.neighbours) == counts[(tick, vehicle)], (tick, vehicle)
            for n in p.neighbours:
                assert math.dist(states["position"][vehicle], states["position"][n.id]) <= radius
            seen.add(len(p.neighbours))
    assert len(seen) > 2, f"the run should exercise the radius: neighbour counts {seen}"
