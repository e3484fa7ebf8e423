"""Joining a live run's iceoryx2 instance: a node in the run's own configuration and
the run's services, opened with the types of module ``wire``. The services' QoS is the
Rust side's (``ipc/src/catalogue.rs``); opening asks for none of it, so it cannot
disagree."""

from __future__ import annotations

import time
from typing import Any, Callable

import iceoryx2 as iox2

from .cli import iceoryx2_config
from .wire import FrameHeader, VehicleState


class Run:
    """A node of this process in the live run ``run``, named ``node``."""

    def __init__(self, run: str, node: str, swarm: str | None = None) -> None:
        self.run = run
        config = iox2.config.from_file(iox2.FilePath.new(iceoryx2_config(run, swarm)))
        self.node = (
            iox2.NodeBuilder.new()
            .name(iox2.NodeName.new(node))
            .config(config)
            # Python handles Ctrl-C itself (KeyboardInterrupt between waits).
            .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
            .create(iox2.ServiceType.Ipc)
        )

    def service_name(self, what: str) -> Any:
        return iox2.ServiceName.new(f"swarm/{self.run}/{what}")

    def frame_service(self) -> Any:
        """``frame``: slices of :class:`VehicleState` with a :class:`FrameHeader`."""
        return _when_there(
            lambda: self.node.service_builder(self.service_name("frame"))
            .publish_subscribe(iox2.Slice[VehicleState])
            .user_header(FrameHeader)
            .open()
        )

    def topic(self, what: str, payload: type) -> Any:
        """A publish-subscribe service without user header, e.g. ``command``."""
        return _when_there(
            lambda: self.node.service_builder(self.service_name(what))
            .publish_subscribe(payload)
            .open()
        )

    def event(self, what: str) -> Any:
        """An event service: ``frame-ready``, ``command-ready`` or ``shutdown``."""
        return _when_there(
            lambda: self.node.service_builder(self.service_name(what)).event().open()
        )

    def frame_subscriber(self, port: str, buffer: int) -> Any:
        """A frame subscriber named ``port``: ``agent-<id>`` for an agent (the world drops
        frames for it when its buffer is full), anything else for a reader."""
        return (
            self.frame_service()
            .subscriber_builder()
            .name(iox2.PortName.new(port))
            .buffer_size(buffer)
            .create()
        )


#: How long a service of a run that is starting may take to appear, s: the world creates
#: some of them after the supervisor has started the agents (an ``[external]`` program
#: may look first). The Rust agents' startup timeout.
OPEN_TIMEOUT_S = 60.0


def _when_there(open_service: Callable[[], Any], timeout_s: float = OPEN_TIMEOUT_S) -> Any:
    """``open_service()``, again every 10 ms while the service does not exist yet, for at
    most ``timeout_s``."""
    until = time.monotonic() + timeout_s
    while True:
        try:
            return open_service()
        except Exception as e:  # the bindings' error types share no base but Exception
            if "DoesNotExist" not in repr(e) or time.monotonic() >= until:
                raise
            time.sleep(0.01)


def port(factory: Any, name: str) -> Any:
    """``factory``'s port (a listener, notifier, publisher) named ``name``."""
    return factory.name(iox2.PortName.new(name)).create()
