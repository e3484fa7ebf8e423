"""A vehicle whose software is Python: the agent loop of one vehicle of a live run.

Start the run with ``swarm run SCENARIO --manual-agent ID`` (it prints the run id and
the run's ``scenario.toml``), then :func:`fly` that vehicle with a controller; or let
``swarm run`` start the program for every vehicle a scenario's ``[external]`` table names
(or ``--agent-cmd``), and :func:`fly_external` the vehicle it was started for. Each
round does what the Rust agent process does (``agent/src/agent_loop.rs``): sleep on
``frame-ready``, take the newest frame, perceive it through the sensing rule of the
Rust sensing layer (:func:`perceive`), ask the controller for a command, publish it on
``command`` and notify ``command-ready``; on the final frame, wait for the supervisor's
``shutdown``. The world waits for the command in lockstep as for any agent (it does not
expect a manual agent to count its answer in the shared answer tally, so the Python
agent only notifies), and the run stays reproducible bit for bit as long as the
controller is deterministic.
"""

from __future__ import annotations

import os
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import iceoryx2 as iox2
import numpy as np
import numpy.typing as npt

from .connect import Run, port
from .live import frame_states
from .wire import Command

#: How long one wait sleeps before the loop checks for the supervisor's stop and
#: Ctrl-C, s (the Rust processes' idle check interval).
_IDLE_CHECK_S = 0.1
#: An agent's frame buffer (``ipc/src/qos.rs``, AGENT_FRAME_BUFFER).
_AGENT_FRAME_BUFFER = 8

Vector = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Neighbour:
    """A vehicle inside the sensing radius, seen from the observer."""

    id: int
    #: p_i - p_j, m (NED).
    relative_position: Vector
    #: v_i - v_j, m/s.
    relative_velocity: Vector


@dataclass(frozen=True)
class Perception:
    """What one vehicle knows at one tick: its own measured state and its neighbours."""

    tick: int
    time_s: float
    position: Vector
    velocity: Vector
    #: Body to earth, [eta, q1, q2, q3].
    attitude: Vector
    #: Body frame, rad/s.
    angular_velocity: Vector
    neighbours: list[Neighbour]


def perceive(
    tick: int, sim_time_ns: int, states: npt.NDArray[np.void], vehicle: int, radius_m: float
) -> Perception:
    """Vehicle ``vehicle``'s perception of a frame ``states`` (entry i has id i): the
    sensing rule of ``agent/src/sensing.rs``, neighbours j with |p_i - p_j|^2 <= r^2 in
    id order."""
    if not (0 <= vehicle < len(states) and states["id"][vehicle] == vehicle):
        raise ValueError(f"vehicle {vehicle} is not in the frame ({len(states)} vehicles)")
    own = states[vehicle]
    position = own["position"].copy()
    velocity = own["velocity"].copy()
    relative = position - states["position"]
    dx, dy, dz = relative[:, 0], relative[:, 1], relative[:, 2]
    # Summed in the order nalgebra's norm_squared sums, so the boundary agrees exactly.
    inside = dx * dx + dy * dy + dz * dz <= radius_m * radius_m
    inside[vehicle] = False
    neighbours = [
        Neighbour(int(states["id"][j]), relative[j], velocity - states["velocity"][j])
        for j in np.flatnonzero(inside)
    ]
    return Perception(
        tick=tick,
        time_s=sim_time_ns * 1e-9,
        position=position,
        velocity=velocity,
        attitude=own["attitude"].copy(),
        angular_velocity=own["angular_velocity"].copy(),
        neighbours=neighbours,
    )


def _triple(values: Vector | tuple[float, float, float]) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in values)
    return (x, y, z)


#: The command kinds a quadrotor takes: its actuators' and its onboard loop's setpoints.
QUADROTOR_KINDS = frozenset(
    {
        Command.THRUST_TORQUE,
        Command.THRUST_ATTITUDE,
        Command.THRUST_RATES,
        Command.VELOCITY,
        Command.POSITION,
    }
)


@dataclass(frozen=True)
class Actuation:
    """What a controller asks for: thrust (N) and body torque (N m) for a quadrotor, or
    an earth-frame force (N, ``thrust`` 0) for a point mass; or a setpoint for a
    quadrotor's onboard loop (thrust and attitude, thrust and body rates, velocity or
    position with a heading; docs/external-agents.md)."""

    thrust: float
    vector: tuple[float, float, float]
    kind: int = Command.THRUST_TORQUE
    attitude: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    yaw: float = 0.0

    @staticmethod
    def thrust_torque(thrust: float, torque: Vector | tuple[float, float, float]) -> Actuation:
        return Actuation(float(thrust), _triple(torque), Command.THRUST_TORQUE)

    @staticmethod
    def force(force: Vector | tuple[float, float, float]) -> Actuation:
        return Actuation(0.0, _triple(force), Command.FORCE)

    @staticmethod
    def thrust_attitude(
        thrust: float, attitude: Vector | tuple[float, float, float, float]
    ) -> Actuation:
        """Thrust (N) and the attitude [eta, q1, q2, q3] (body to earth) to hold."""
        w, x, y, z = (float(v) for v in attitude)
        return Actuation(
            float(thrust), (0.0, 0.0, 0.0), Command.THRUST_ATTITUDE, (w, x, y, z)
        )

    @staticmethod
    def thrust_rates(thrust: float, rates: Vector | tuple[float, float, float]) -> Actuation:
        """Thrust (N) and the body rates (rad/s) to hold."""
        return Actuation(float(thrust), _triple(rates), Command.THRUST_RATES)

    @staticmethod
    def velocity(velocity: Vector | tuple[float, float, float], yaw: float) -> Actuation:
        """The earth-frame (NED) velocity (m/s) and heading (rad) to hold."""
        return Actuation(0.0, _triple(velocity), Command.VELOCITY, yaw=float(yaw))

    @staticmethod
    def position(position: Vector | tuple[float, float, float], yaw: float) -> Actuation:
        """The earth-frame (NED) position (m) and heading (rad) to fly to and hold."""
        return Actuation(0.0, _triple(position), Command.POSITION, yaw=float(yaw))


Controller = Callable[[Perception], Actuation]


@dataclass(frozen=True)
class Vehicle:
    """What the agent takes from the run's ``scenario.toml``."""

    id: int
    count: int
    radius_m: float
    #: ``quadrotor`` or ``point_mass``.
    model: str
    mass_kg: float
    #: Principal moments of inertia, kg m^2 (zeros for a point mass).
    inertia_kg_m2: Vector
    control_period_s: float

    @staticmethod
    def of(scenario: str | Path, vehicle: int) -> Vehicle:
        """Vehicle ``vehicle`` of the scenario file ``scenario`` (the run's
        ``scenario.toml``, which ``swarm run`` writes with every value spelled out)."""
        with open(scenario, "rb") as f:
            s = tomllib.load(f)
        try:
            count = int(s["fleet"]["count"])
            model = s["fleet"]["model"]
            v = Vehicle(
                id=vehicle,
                count=count,
                radius_m=float(s["sensing"]["radius_m"]),
                model=str(model["kind"]),
                mass_kg=float(model["mass_kg"]),
                inertia_kg_m2=np.array(model.get("inertia_kg_m2", [0.0, 0.0, 0.0]), float),
                control_period_s=float(s["timing"]["control_period_s"]),
            )
        except KeyError as e:
            raise ValueError(f"{scenario}: no {e.args[0]} (give the run's scenario.toml)") from e
        if not 0 <= vehicle < count:
            raise ValueError(f"vehicle {vehicle}: the scenario has vehicles 0 to {count - 1}")
        for group in s["fleet"].get("groups", []):
            if vehicle == group.get("leader") or vehicle in group.get("followers", []):
                raise ValueError(
                    f"vehicle {vehicle} is in a leader-follower group: the Python agent "
                    "neither sends nor takes beacons"
                )
        channels = {"own_state", "neighbour_state"} & set(s.get("comm", {}))
        if channels:
            raise ValueError(
                f"{scenario}: the Python agent perceives the frame, not the state "
                f"channels of [comm] ({', '.join(sorted(channels))})"
            )
        return v


@dataclass(frozen=True)
class Flight:
    """How :func:`fly` ended."""

    commands: int
    #: Whether the run's final frame came (False: the supervisor stopped the run).
    completed: bool
    last_tick: int | None


def fly(
    run: str,
    vehicle: int,
    controller: Controller,
    scenario: str | Path,
    *,
    swarm: str | None = None,
    startup_timeout_s: float = 60.0,
    idle_timeout_s: float = 10.0,
    shutdown_timeout_s: float = 10.0,
) -> Flight:
    """Flies vehicle ``vehicle`` of the live run ``run`` (started with ``--manual-agent
    vehicle``) with ``controller`` until the run's final frame; ``scenario`` is the run's
    ``scenario.toml``."""
    spec = Vehicle.of(scenario, vehicle)
    kinds = frozenset({Command.FORCE}) if spec.model == "point_mass" else QUADROTOR_KINDS
    name = f"agent-{vehicle}"
    ipc = Run(run, name, swarm)
    shutdown = port(ipc.event("shutdown").listener_builder(), name)
    frame_ready = port(ipc.event("frame-ready").listener_builder(), name)
    command_ready = port(ipc.event("command-ready").notifier_builder(), name)
    commands = port(ipc.topic("command", Command).publisher_builder(), name)
    # Last, as the Rust agent: the world starts once every agent's frame subscriber is
    # there, so every other port exists before frame 0.
    frames = ipc.frame_subscriber(name, _AGENT_FRAME_BUFFER)
    sent = 0
    last_tick: int | None = None
    while True:
        timeout = startup_timeout_s if last_tick is None else idle_timeout_s
        sample = _next_frame(frames, frame_ready, shutdown, timeout, last_tick)
        if sample is None:
            return Flight(sent, completed=False, last_tick=last_tick)
        header = sample.user_header().contents
        tick, time_ns, final = int(header.tick), int(header.sim_time_ns), header.is_final()
        states = frame_states(sample)
        sample.delete()
        if final:
            _wait(shutdown, shutdown_timeout_s)
            return Flight(sent, completed=True, last_tick=last_tick)
        last_tick = tick
        actuation = controller(perceive(tick, time_ns, states, vehicle, spec.radius_m))
        if actuation.kind not in kinds:
            raise ValueError(
                f"vehicle {vehicle} is a {spec.model}: it takes no command of kind {actuation.kind}"
            )
        command = Command(
            tick=tick,
            thrust=actuation.thrust,
            vector=actuation.vector,
            attitude=actuation.attitude,
            yaw=actuation.yaw,
            id=vehicle,
            kind=actuation.kind,
        )
        commands.send_copy(command)
        sent += 1
        command_ready.notify()


class NotStartedBySwarm(RuntimeError):
    """The environment lacks what ``swarm run`` sets for an ``[external]`` program."""


def fly_external(make: Callable[[Vehicle], Controller]) -> Flight:
    """Flies the vehicle ``swarm run`` started this program for (a scenario's
    ``[external]`` table or ``--agent-cmd``): its id, run and scenario come from
    ``SWARM_VEHICLE``, ``SWARM_RUN`` and ``SWARM_SCENARIO`` (docs/external-agents.md),
    the controller from ``make`` given the :class:`Vehicle`."""
    missing = [n for n in ("SWARM_VEHICLE", "SWARM_RUN", "SWARM_SCENARIO") if n not in os.environ]
    if missing:
        raise NotStartedBySwarm(
            f"{', '.join(missing)} not set: this program flies a vehicle of a swarm run, and "
            "`swarm run` starts it with them set (a scenario's [external] table or --agent-cmd)"
        )
    group = os.environ.get("SWARM_VEHICLES", "").split(",")
    if len(group) > 1:
        raise NotStartedBySwarm(
            f"SWARM_VEHICLES is {','.join(group)}: this Python agent flies one vehicle per "
            "process; run without --agents-per-process (the Rust SDK flies groups)"
        )
    vehicle = int(os.environ["SWARM_VEHICLE"])
    scenario = os.environ["SWARM_SCENARIO"]
    return fly(os.environ["SWARM_RUN"], vehicle, make(Vehicle.of(scenario, vehicle)), scenario)


def _next_frame(
    frames: Any, frame_ready: Any, shutdown: Any, timeout_s: float, last: int | None
) -> Any:
    """The newest queued frame, sleeping on ``frame-ready`` for at most ``timeout_s``;
    None if the supervisor said ``shutdown`` first."""
    until = time.monotonic() + timeout_s
    while True:
        newest = None
        while (sample := frames.receive()) is not None:
            if newest is not None:
                newest.delete()
            newest = sample
        if newest is not None:
            return newest
        now = time.monotonic()
        if now >= until:
            since = "since start" if last is None else f"after tick {last}"
            raise TimeoutError(
                f"no frame for {timeout_s} s {since} (the world process died or is stuck)"
            )
        woken = frame_ready.timed_wait(
            _duration(min(until - now, _IDLE_CHECK_S))
        )
        if not woken and shutdown.try_wait():
            return None


def _wait(listener: Any, timeout_s: float) -> bool:
    """Waits for an event on ``listener``; False if ``timeout_s`` passed first."""
    until = time.monotonic() + timeout_s
    while (now := time.monotonic()) < until:
        if listener.timed_wait(_duration(min(until - now, _IDLE_CHECK_S))):
            return True
    return False


def _duration(seconds: float) -> Any:
    return iox2.Duration.from_secs_f64(max(seconds, 0.0))
