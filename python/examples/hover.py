"""Fly one quadrotor of a swarm run with a Python controller, in lockstep.

    python3 python/examples/hover.py scenarios/c1-goal.toml --vehicle 3

starts ``swarm run scenarios/c1-goal.toml --manual-agent 3``, flies vehicle 3 to its
slot of c1-goal's circle and holds it there (a PD position loop and a geometric attitude
loop on SO(3)), while the Rust agents fly the eleven others around it; it prints the
vehicle's final error as ``summary.json`` has it. ``--run RUN`` with the run's
``scenario.toml`` joins a run started by hand instead (``swarm run … --manual-agent 3``
prints both).
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

import swarm
from swarm.agent import Actuation, Perception, Vehicle, fly

GRAVITY_M_S2 = 9.81
E3 = np.array([0.0, 0.0, 1.0])


def c1_goal_slot(vehicle: int, count: int = 12) -> np.ndarray:
    """Vehicle ``vehicle``'s point of c1-goal's formation: the goal [5, 5, -10] (NED)
    plus its place on the 5 m circle, thesis (4.36)."""
    angle = vehicle * 2.0 * math.pi / count
    return np.array([5.0 + 5.0 * math.sin(angle), 5.0 + 5.0 * math.cos(angle), -10.0])


def rotation(q: np.ndarray) -> np.ndarray:
    """Body-to-earth rotation matrix of the unit quaternion [eta, q1, q2, q3]."""
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


class Hover:
    """Holds a quadrotor at ``target`` (NED, m) with heading 0. Thrust acts along -z of
    the body, so the thrust vector m(g e3 - a_d) sets the desired body z axis."""

    def __init__(self, vehicle: Vehicle, target: np.ndarray) -> None:
        if vehicle.model != "quadrotor":
            raise ValueError(f"vehicle {vehicle.id} is a {vehicle.model}, not a quadrotor")
        self.mass = vehicle.mass_kg
        self.inertia = vehicle.inertia_kg_m2
        self.target = target
        # Position: natural frequency 1.4 rad/s, damping 0.9; attitude 15 rad/s, 1.0.
        self.kp, self.kd = 2.0, 2.5
        self.k_attitude = self.inertia * 15.0**2
        self.k_rate = self.inertia * 2.0 * 15.0

    def __call__(self, p: Perception) -> Actuation:
        a_d = -self.kp * (p.position - self.target) - self.kd * p.velocity
        # At most 0.5 g sideways, and between 0.3 g and 2 g of thrust.
        horizontal = np.linalg.norm(a_d[:2])
        if horizontal > 0.5 * GRAVITY_M_S2:
            a_d[:2] *= 0.5 * GRAVITY_M_S2 / horizontal
        a_d[2] = np.clip(a_d[2], -GRAVITY_M_S2, 0.7 * GRAVITY_M_S2)
        f = self.mass * (GRAVITY_M_S2 * E3 - a_d)
        r = rotation(p.attitude)
        thrust = float(f @ r[:, 2])
        b3 = f / np.linalg.norm(f)
        b2 = np.cross(b3, np.array([1.0, 0.0, 0.0]))
        b2 /= np.linalg.norm(b2)
        r_d = np.column_stack([np.cross(b2, b3), b2, b3])
        e = 0.5 * (r_d.T @ r - r.T @ r_d)
        e_r = np.array([e[2, 1], e[0, 2], e[1, 0]])
        w = p.angular_velocity
        torque = -self.k_attitude * e_r - self.k_rate * w + np.cross(w, self.inertia * w)
        return Actuation.thrust_torque(max(thrust, 0.0), torque)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario", help="the scenario to start with --manual-agent; with "
                        "--run, that run's scenario.toml")
    parser.add_argument("--vehicle", type=int, default=3)
    parser.add_argument("--run", help="join this live run instead of starting one")
    parser.add_argument("--at", type=float, nargs=3, metavar=("N", "E", "D"),
                        help="where to hover (NED, m); default: the vehicle's c1-goal slot")
    parser.add_argument("--out", help="output directory of the run started")
    parser.add_argument("--duration", type=float, help="simulated seconds of the run started")
    args = parser.parse_args()
    target = np.array(args.at) if args.at else c1_goal_slot(args.vehicle)
    if args.run is not None:
        vehicle = Vehicle.of(args.scenario, args.vehicle)
        flight = fly(args.run, args.vehicle, Hover(vehicle, target), args.scenario)
        print(f"vehicle {args.vehicle}: {flight.commands} commands, completed: {flight.completed}")
        return 0
    with swarm.start(
        args.scenario, args.out, manual_agents=[args.vehicle], duration=args.duration
    ) as started:
        vehicle = Vehicle.of(started.scenario, args.vehicle)
        flight = fly(started.run_id, args.vehicle, Hover(vehicle, target), started.scenario)
        result = started.wait()
    agent = result.summary["agents"][args.vehicle]
    print(
        f"vehicle {args.vehicle}: {flight.commands} commands, {agent['outcome']}, final "
        f"position error {agent['final_position_error_m']:.3e} m; run exit code "
        f"{result.exit_code}, lockstep broken: "
        f"{result.summary['comm'].get('lockstep_broken', False)}"
    )
    return result.exit_code


if __name__ == "__main__":
    sys.exit(main())
