"""Fixtures: the swarm binary, an isolated temp dir for every run's iceoryx2 files, and
the runs the tests read.

The binary is ``$SWARM_BIN``, else the repository's release build
(``$CARGO_TARGET_DIR`` or ``target``, ``cargo build --release``). Without one the tests
skip, unless ``CI`` is set: there they fail.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Iterator

import pytest

import swarm

REPO = Path(__file__).resolve().parents[2]
SCENARIO = REPO / "scenarios" / "c1-goal.toml"
EXAMPLES = REPO / "python" / "examples"


def _binary() -> Path | None:
    if "SWARM_BIN" in os.environ:
        return Path(os.environ["SWARM_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    built = target / "release" / "swarm"
    return built if built.exists() else None


@pytest.fixture(scope="session")
def swarm_bin() -> Iterator[str]:
    """The swarm binary, with ``TMPDIR`` pointing every run's iceoryx2 files into a
    directory of this pytest run, which ``swarm clean`` empties at the end. A short
    one in the system temp dir: iceoryx2's sockets live there, and a socket path has at
    most 107 bytes."""
    path = _binary()
    if path is None or not path.exists():
        message = "no swarm binary: set SWARM_BIN or `cargo build --release`"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    os.environ["SWARM_BIN"] = str(path)
    previous = os.environ.get("TMPDIR")
    runs = tempfile.mkdtemp(prefix="swarm-py-")
    os.environ["TMPDIR"] = runs
    yield str(path)
    subprocess.run([str(path), "clean"], check=True, capture_output=True)
    leftovers = os.listdir(runs)
    shutil.rmtree(runs)
    if previous is None:
        del os.environ["TMPDIR"]
    else:
        os.environ["TMPDIR"] = previous
    assert leftovers == [], f"runs left files behind: {leftovers}"


@pytest.fixture(scope="session")
def recorded(swarm_bin: str, tmp_path_factory: pytest.TempPathFactory) -> swarm.Result:
    """A 2 s c1-goal run, all twelve agents Rust processes."""
    out = tmp_path_factory.mktemp("recorded")
    result = swarm.run(SCENARIO, out, duration=2)
    assert result.exit_code == 0, result.stderr
    return result


def python_example(name: str, *args: str) -> subprocess.Popen[str]:
    """Starts ``python/examples/NAME`` with this interpreter."""
    return subprocess.Popen(
        [sys.executable, str(EXAMPLES / name), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
