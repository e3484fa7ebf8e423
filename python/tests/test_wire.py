"""The ctypes structures against the Rust build's layouts (``swarm wire-layout``)."""

from __future__ import annotations

import ctypes

import pytest

from swarm import wire


def test_the_python_structures_have_the_rust_layouts(swarm_bin: str) -> None:
    layouts = wire.rust_layouts()
    wire.check_layouts(layouts)
    names = {layout["type_name"] for layout in layouts}
    assert {s.type_name() for s in wire.STRUCTURES.values()} <= names


def test_a_drifted_structure_is_named(
    swarm_bin: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    class VehicleState(wire._Wire):
        # `id` and `_reserved` swapped, and one field too narrow.
        _fields_ = [
            ("position", wire.F64x3),
            ("velocity", wire.F64x3),
            ("attitude", ctypes.c_double * 3),
            ("angular_velocity", wire.F64x3),
            ("_reserved", ctypes.c_uint32),
            ("id", ctypes.c_uint32),
        ]

    monkeypatch.setitem(wire.STRUCTURES, "VehicleState", VehicleState)
    with pytest.raises(ValueError) as error:
        wire.check_layouts(wire.rust_layouts())
    message = str(error.value)
    assert "VehicleState.size: Python 104, Rust 112" in message
    assert "VehicleState fields" in message
    assert "FrameHeader" not in message and "Command" not in message
