"""The shared-memory messages of a run, as ctypes structures.

They mirror the ``repr(C)`` wire types of the Rust crate ``swarm-schemas`` (module
``wire``) under the same pinned iceoryx2 type names, so an iceoryx2 service opened from
Python matches the Rust one. :func:`check_layouts` compares them with what
``swarm wire-layout`` says the Rust build laid out; the tests fail if the two drift.
"""

from __future__ import annotations

import ctypes
import json
import subprocess
from typing import Any

from .cli import binary

F64x3 = ctypes.c_double * 3
F64x4 = ctypes.c_double * 4


class _Wire(ctypes.Structure):
    """A wire type: its iceoryx2 type name is ``swarm.v2.<class name>``."""

    @classmethod
    def type_name(cls) -> str:
        return f"swarm.v2.{cls.__name__}"


class FrameHeader(_Wire):
    """User header of a frame: which tick it is and when."""

    _fields_ = [
        ("tick", ctypes.c_uint64),
        ("sim_time_ns", ctypes.c_uint64),
        ("flags", ctypes.c_uint64),
    ]

    #: Set on the frame after the last control tick, which no agent answers.
    FINAL = 1

    def is_final(self) -> bool:
        return bool(self.flags & self.FINAL)


class VehicleState(_Wire):
    """One vehicle's measured state; a frame is a slice of these in vehicle order."""

    _fields_ = [
        ("position", F64x3),  # m, NED
        ("velocity", F64x3),  # m/s, earth frame
        ("attitude", F64x4),  # body to earth, [eta, q1, q2, q3]
        ("angular_velocity", F64x3),  # rad/s, body frame
        ("id", ctypes.c_uint32),
        ("_reserved", ctypes.c_uint32),
    ]


class Command(_Wire):
    """One agent's actuator command for one tick."""

    _fields_ = [
        ("tick", ctypes.c_uint64),
        ("thrust", ctypes.c_double),  # N, for the thrust_* kinds
        ("vector", F64x3),  # torque, force, rates, velocity or position, by kind
        ("attitude", F64x4),  # [eta, q1, q2, q3], THRUST_ATTITUDE; [1, 0, 0, 0] otherwise
        ("yaw", ctypes.c_double),  # rad, VELOCITY and POSITION
        ("id", ctypes.c_uint32),
        ("kind", ctypes.c_uint32),
    ]

    #: Total thrust (N) along -z of the body and body torque (N m): quadrotors.
    THRUST_TORQUE = 0
    #: Earth-frame force (N): point-mass vehicles.
    FORCE = 1
    #: Thrust (N) and an attitude setpoint for the onboard loop: quadrotors.
    THRUST_ATTITUDE = 2
    #: Thrust (N) and body-rate setpoint (rad/s) for the onboard loop: quadrotors.
    THRUST_RATES = 3
    #: Earth-frame velocity (m/s) and heading (rad) setpoint: quadrotors.
    VELOCITY = 4
    #: Earth-frame position (m) and heading (rad) setpoint: quadrotors.
    POSITION = 5


#: Every structure this package defines, by Rust name.
STRUCTURES: dict[str, type[_Wire]] = {
    t.__name__: t for t in (FrameHeader, VehicleState, Command)
}

_SCALARS: dict[Any, str] = {
    ctypes.c_double: "f64",
    ctypes.c_uint64: "u64",
    ctypes.c_uint32: "u32",
}


def rust_layouts(swarm: str | None = None) -> list[dict[str, Any]]:
    """The layouts of the Rust build's wire types, from ``swarm wire-layout``."""
    out = subprocess.run(
        [binary(swarm), "wire-layout"], check=True, capture_output=True, text=True
    ).stdout
    layouts: list[dict[str, Any]] = json.loads(out)
    return layouts


def _element(ctype: Any) -> tuple[str, int]:
    """A field's element name and count, as ``swarm wire-layout`` writes them."""
    if isinstance(ctype, type) and issubclass(ctype, ctypes.Array):
        name, count = _element(ctype._type_)
        length: int = getattr(ctype, "_length_")
        return name, count * length
    if isinstance(ctype, type) and issubclass(ctype, _Wire):
        return ctype.type_name(), 1
    return _SCALARS[ctype], 1


def layout_of(structure: type[_Wire]) -> dict[str, Any]:
    """``structure``'s layout in the form of ``swarm wire-layout``, from ctypes."""
    fields = []
    for name, ctype, *_ in structure._fields_:
        element, count = _element(ctype)
        descriptor = getattr(structure, name)
        fields.append(
            {
                "name": name,
                "offset": descriptor.offset,
                "size": descriptor.size,
                "element": element,
                "count": count,
            }
        )
    return {
        "type_name": structure.type_name(),
        "name": structure.__name__,
        "size": ctypes.sizeof(structure),
        "alignment": ctypes.alignment(structure),
        "fields": fields,
    }


def check_layouts(rust: list[dict[str, Any]]) -> None:
    """Raises ``ValueError`` naming every difference between this module's structures
    and the Rust layouts ``rust`` (the newtypes of Rust, such as ``CommandKind``, are
    plain ``u32`` fields here)."""
    by_name = {layout["name"]: layout for layout in rust}
    newtypes = {
        layout["type_name"]: layout["fields"][0]["element"]
        for layout in rust
        if [f["name"] for f in layout["fields"]] == ["0"]
    }
    problems = []
    for name, structure in STRUCTURES.items():
        expected = by_name.get(name)
        if expected is None:
            problems.append(f"{name}: no such wire type in the Rust build")
            continue
        expected = dict(expected)
        expected["fields"] = [
            {**f, "element": newtypes.get(f["element"], f["element"])}
            for f in expected["fields"]
        ]
        mine = layout_of(structure)
        for key in ("type_name", "size", "alignment"):
            if mine[key] != expected[key]:
                problems.append(f"{name}.{key}: Python {mine[key]}, Rust {expected[key]}")
        if mine["fields"] != expected["fields"]:
            problems.append(
                f"{name} fields: Python {mine['fields']}, Rust {expected['fields']}"
            )
    if problems:
        raise ValueError("wire layouts differ:\n  " + "\n  ".join(problems))
