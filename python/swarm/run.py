"""``swarm run`` from Python, for scripted experiments: a thin wrapper over the command
line, which does all the work."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import threading
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from .cli import binary, live_runs

#: `swarm run` exit codes that mean the run completed and wrote its outputs.
COMPLETED = {0: "ok", 2: "safety violation, collision or crash", 3: "not lockstep"}
_MANUAL = re.compile(r"start agent (\d+) yourself: .* --run (\S+) .*--scenario (.+)$")


@dataclass(frozen=True)
class Result:
    """A finished run."""

    exit_code: int
    out: Path
    #: ``summary.json``.
    summary: dict[str, Any]
    stderr: str

    @property
    def recording(self) -> Path:
        return self.out / "run.mcap"


def _arguments(
    scenario: str | Path,
    out: str | Path | None,
    manual_agents: Sequence[int],
    options: dict[str, Any],
    extra: Sequence[str],
) -> list[str]:
    args = ["run", str(scenario)]
    if out is not None:
        args += ["--out", str(out)]
    for agent in manual_agents:
        args += ["--manual-agent", str(agent)]
    for key, value in options.items():
        if value is None or value is False:
            continue
        args.append("--" + key.replace("_", "-"))
        if value is not True:
            args.append(str(value))
    return args + list(extra)


def _out_dir(scenario: str | Path, out: str | Path | None) -> Path:
    if out is not None:
        return Path(out)
    with open(scenario, "rb") as f:
        return Path("out") / str(tomllib.load(f)["name"])


def _result(code: int, out: Path, stderr: str) -> Result:
    if code not in COMPLETED:
        raise RuntimeError(f"swarm run failed (exit code {code}):\n{stderr.strip()}")
    with open(out / "summary.json") as f:
        return Result(code, out, json.load(f), stderr)


def run(
    scenario: str | Path,
    out: str | Path | None = None,
    *,
    extra: Sequence[str] = (),
    swarm: str | None = None,
    **options: Any,
) -> Result:
    """Runs ``swarm run SCENARIO`` to the end and returns its summary. ``options`` are
    ``swarm run``'s, underscores for dashes (``duration=5``, ``clock="realtime"``,
    ``seed=3``, ``in_process=True``); ``extra`` goes on the command line as it is. Raises
    ``RuntimeError`` with the run's error output if it did not complete (exit code 1)."""
    args = [binary(swarm), *_arguments(scenario, out, (), options, extra)]
    done = subprocess.run(args, capture_output=True, text=True)
    return _result(done.returncode, _out_dir(scenario, out), done.stderr)


@dataclass
class Started:
    """A ``swarm run`` in progress (:func:`start`). Use it as a context manager: leaving
    the block stops a run still going (SIGINT, as Ctrl-C: outputs are still written)."""

    process: subprocess.Popen[str]
    out: Path
    #: The run id, for :func:`swarm.live` and :func:`swarm.agent.fly`.
    run_id: str
    #: The run's scenario file (``scenario.toml`` in ``out``), for a manual agent.
    scenario: Path
    _stderr: list[str] = field(default_factory=list)

    def wait(self, timeout_s: float | None = None) -> Result:
        """Waits for the run to end; its :class:`Result`."""
        code = self.process.wait(timeout_s)
        return _result(code, self.out, "".join(self._stderr))

    def stop(self) -> None:
        """Stops the run as Ctrl-C does, and kills the supervisor if it is still there
        10 s later (its children go with it)."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()

    def __enter__(self) -> Started:
        return self

    def __exit__(self, *_: object) -> None:
        self.stop()


def start(
    scenario: str | Path,
    out: str | Path | None = None,
    *,
    manual_agents: Sequence[int] = (),
    extra: Sequence[str] = (),
    swarm: str | None = None,
    timeout_s: float = 30.0,
    **options: Any,
) -> Started:
    """Starts ``swarm run SCENARIO`` and returns once its run id is known, with the run
    going on. With ``manual_agents`` the run waits (up to the world's 30 s startup
    wait) for those vehicles' agents, e.g. :func:`swarm.agent.fly`, and the run id is
    the one ``swarm run`` prints for them; without, it is the live run that appears."""
    exe = binary(swarm)
    before = set(live_runs(exe)) if not manual_agents else set()
    args = [exe, *_arguments(scenario, out, manual_agents, options, extra)]
    process = subprocess.Popen(
        args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    out_dir = _out_dir(scenario, out)
    lines: list[str] = []
    found: dict[str, str] = {}
    announced = threading.Event()

    def drain() -> None:
        assert process.stderr is not None
        for line in process.stderr:
            lines.append(line)
            if match := _MANUAL.search(line.rstrip("\n")):
                found.setdefault("run", match.group(2))
                found.setdefault("scenario", match.group(3))
                announced.set()
        announced.set()

    threading.Thread(target=drain, daemon=True).start()
    until = time.monotonic() + timeout_s
    if manual_agents:
        announced.wait(timeout_s)
    else:
        while time.monotonic() < until and process.poll() is None:
            new = set(live_runs(exe)) - before
            if len(new) == 1:
                found["run"] = new.pop()
                break
            if len(new) > 1:
                process.kill()
                process.wait()
                raise RuntimeError(
                    f"runs {', '.join(sorted(new))} started at once: cannot tell which is "
                    "this one (name a manual agent, whose run id swarm run prints)"
                )
            time.sleep(0.05)
    if "run" not in found:
        process.kill()
        process.wait()
        raise RuntimeError(
            f"swarm run did not start a run within {timeout_s} s:\n{''.join(lines).strip()}"
        )
    scenario_file = Path(found.get("scenario", out_dir / "scenario.toml"))
    return Started(process, out_dir, found["run"], scenario_file, lines)
