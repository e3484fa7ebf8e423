"""Where the ``swarm`` binary is, and the few things this package asks it."""

from __future__ import annotations

import os
import shutil
import subprocess


class SwarmNotFound(FileNotFoundError):
    """No ``swarm`` binary was given, in ``SWARM_BIN`` or on the PATH."""


def binary(swarm: str | None = None) -> str:
    """The ``swarm`` binary: ``swarm`` if given, else ``$SWARM_BIN``, else the one on the
    PATH (``cargo install --path cli`` puts it there)."""
    path = swarm or os.environ.get("SWARM_BIN") or shutil.which("swarm")
    if path is None:
        raise SwarmNotFound(
            "no swarm binary: set SWARM_BIN to it (e.g. target/release/swarm after "
            "`cargo build --release`) or put it on the PATH (`cargo install --path cli`)"
        )
    if not os.access(path, os.X_OK):
        raise SwarmNotFound(f"swarm binary {path} does not exist or is not executable")
    return path


def live_runs(swarm: str | None = None) -> list[str]:
    """The ids of this user's live runs (``swarm services``)."""
    out = subprocess.run(
        [binary(swarm), "services"], check=True, capture_output=True, text=True
    ).stdout
    return [line for line in out.splitlines() if line and " " not in line]


def iceoryx2_config(run: str, swarm: str | None = None) -> str:
    """Writes the live run ``run``'s iceoryx2 configuration and returns its path
    (``swarm services RUN --config-path``): every run has an iceoryx2 instance of its own."""
    done = subprocess.run(
        [binary(swarm), "services", run, "--config-path"], capture_output=True, text=True
    )
    if done.returncode != 0:
        raise LookupError(done.stderr.strip() or f"no live run {run}")
    return done.stdout.strip()
