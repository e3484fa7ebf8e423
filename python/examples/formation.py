"""Fly a vehicle of c1-goal's formation with a Python controller, started by ``swarm run``
for every vehicle of the fleet:

    swarm run scenarios/c1-goal.toml --agent-cmd 'python3 python/examples/formation.py'

The law is the Rust SDK example's (``sdk/examples/formation.rs``), ported: a PD position
loop that approaches its slot of c1-goal's circle at a bounded speed, repulsion from
neighbours closer than 1.4 m (harder the faster they close in), thrust along the demanded
specific force, and the geometric attitude loop on SO(3). NED, z down; thrust acts along
the body's -z.
"""

from __future__ import annotations

import sys

import numpy as np

# The hover example's helpers: c1-goal's slots, and the quaternion's rotation matrix.
from hover import c1_goal_slot, rotation
from swarm.agent import Actuation, Perception, Vehicle, fly_external

GRAVITY_M_S2 = 9.81
#: Position loop: about 1.2 rad/s, damping 0.9; at most 2 m/s towards the slot.
K_P, K_D, MAX_SPEED_M_S = 1.5, 2.2, 2.0
#: Attitude loop: 12 rad/s, damping 0.9.
K_R, K_OMEGA = 144.0, 21.6
REPULSION_M, K_REPULSION, K_CLOSING = 1.4, 6.0, 3.0
MAX_HORIZONTAL_M_S2 = 4.0
MIN_UP_M_S2 = 0.3 * GRAVITY_M_S2


class Formation:
    """The controller of one vehicle: its slot, mass and inertia."""

    def __init__(self, vehicle: Vehicle) -> None:
        if vehicle.model != "quadrotor":
            raise ValueError(f"vehicle {vehicle.id} is a {vehicle.model}, not a quadrotor")
        self.slot = c1_goal_slot(vehicle.id, vehicle.count)
        self.mass = vehicle.mass_kg
        self.inertia = vehicle.inertia_kg_m2

    def __call__(self, p: Perception) -> Actuation:
        towards = -(K_P / K_D) * (p.position - self.slot)
        speed = float(np.linalg.norm(towards))
        if speed > MAX_SPEED_M_S:
            towards *= MAX_SPEED_M_S / speed
        a = -K_D * (p.velocity - towards)
        horizontal = float(np.linalg.norm(a[:2]))
        if horizontal > MAX_HORIZONTAL_M_S2:
            a[:2] *= MAX_HORIZONTAL_M_S2 / horizontal
        for n in p.neighbours:
            d = float(np.linalg.norm(n.relative_position))
            if 1e-6 < d < REPULSION_M:
                away = n.relative_position / d
                closing = max(0.0, -float(n.relative_velocity @ away))
                a = a + (K_REPULSION * (1.0 / d - 1.0 / REPULSION_M) + K_CLOSING * closing) * away
        force = np.array([0.0, 0.0, GRAVITY_M_S2]) - a
        force[2] = max(force[2], MIN_UP_M_S2)
        thrust = self.mass * float(np.linalg.norm(force))
        z = force / np.linalg.norm(force)
        y = np.cross(z, np.array([1.0, 0.0, 0.0]))
        y /= np.linalg.norm(y)
        r_d = np.column_stack([np.cross(y, z), y, z])
        r = rotation(p.attitude)
        e = 0.5 * (r_d.T @ r - r.T @ r_d)
        e_r = np.array([e[2, 1], e[0, 2], e[1, 0]])
        w = p.angular_velocity
        torque = self.inertia * (-K_R * e_r - K_OMEGA * w) + np.cross(w, self.inertia * w)
        return Actuation.thrust_torque(thrust, torque)


def main() -> int:
    flight = fly_external(Formation)
    return 0 if flight.completed else 1


if __name__ == "__main__":
    sys.exit(main())
