"""The unit of work of a sweep: a `Task` (a point's resolved scenario table, its key and, for a robot given as a
file, that file's text) → `run_task` → a result dict. Every backend runs `run_task` (or a callable like it) and
nothing else; what travels to a worker is the task, never the checkout (the toolkit is installed where it runs).

A result: ``{"key", "index", "status": "ok" | "failed", "reason": "" or one line, "metrics": {name: number},
"wall_time": s}``. `run_task` never raises for a run's error (any Exception is the run's "failed" with
``"<Type>: <message>"``); a worker that dies is the backend's to report (`TaskLost`, then `lost_result`).
"""

from __future__ import annotations

import math
import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..scenario import Scenario
from ..scenario.report import simulate_scenario
from .store import run_key


@dataclass(frozen=True)
class Task:
    """One run: its `key` (`toolkit.sweep.store.run_key`), its point's `index`, the scenario resolved
    (`Scenario.resolved`, TOML-ready) and, when the robot is a file, ``model_file`` = (its name, its text)."""

    key: str
    index: int
    table: dict[str, Any]
    model_file: tuple[str, str] | None = None


@dataclass(frozen=True)
class TaskLost:
    """What a backend yields for a task whose worker died before answering: the one-line `reason`."""

    reason: str


def make_task(index: int, scenario: Scenario) -> Task:
    """The task of a point: its scenario resolved, for a robot given as a file that file's contents, and the key
    of both (`toolkit.sweep.store.run_key`)."""
    table = scenario.resolved()
    robot = Path(table["robot"])
    model_file = (robot.name, robot.read_text(encoding="utf-8")) if robot.is_absolute() and robot.is_file() else None
    return Task(run_key(table, model_file), index, table, model_file)


def scenario_of(task: Task, folder: Path) -> Scenario:
    """The `Scenario` of a task, its model file (if any) written into `folder` first."""
    table = dict(task.table)
    if task.model_file is not None:
        name, text = task.model_file
        (folder / name).write_text(text, encoding="utf-8")
        table["robot"] = str(folder / name)
    return Scenario(**table)


def scalar_metrics(metrics: dict[str, Any]) -> dict[str, float]:
    """The numbers among a run's metrics (booleans, texts, lists and tables left out).

    >>> scalar_metrics({"max_tracking_error": 0.1, "model_mismatch": True, "joints": ["a"], "rate": 1000})
    {'max_tracking_error': 0.1, 'rate': 1000.0}
    """
    return {k: float(v) for k, v in metrics.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}


def run_task(task: Task) -> dict[str, Any]:
    """Run one task (no video, no plots, nothing written but a temporary model file) → its result (module doc).

    >>> from toolkit.scenario import Scenario
    >>> s = Scenario(name="demo", robot="planar2r", trajectory={"type": "quintic", "q0": [0.0, 0.0], "q1": [0.2, 0.1],
    ...              "duration": 0.0001}, controller={"type": "computed_torque"})
    >>> r = run_task(make_task(0, s))
    >>> r["status"], r["reason"][:72]
    ('failed', 'ValueError: demo: duration × rate = 0.0001 s × 1000 Hz gives 0 control s')
    """
    start = time.perf_counter()
    result: dict[str, Any] = {"key": task.key, "index": task.index}
    try:
        with tempfile.TemporaryDirectory(prefix="toolkit-sweep-") as folder, warnings.catch_warnings():
            warnings.simplefilter("ignore")                   # limit warnings: metrics.limit_violations says them
            run = simulate_scenario(scenario_of(task, Path(folder)))
            metrics = scalar_metrics(run.metrics())
        bad = [k for k in ("max_tracking_error",) if not math.isfinite(metrics.get(k, 0.0))]
        if bad:
            raise FloatingPointError(f"the run diverged: {bad[0]} = {metrics[bad[0]]}")
        result.update(status="ok", reason="", metrics=metrics)
    except Exception as exc:                                  # the run's error: recorded, the sweep goes on
        result.update(status="failed", reason=one_line(exc), metrics={})
    result["wall_time"] = time.perf_counter() - start
    return result


def lost_result(task: Task, lost: TaskLost) -> dict[str, Any]:
    """The failed result of a task whose worker died (`TaskLost`)."""
    return {"key": task.key, "index": task.index, "status": "failed", "reason": lost.reason, "metrics": {},
            "wall_time": math.nan, "lost": True}


def one_line(exc: BaseException) -> str:
    """``"<Type>: <message>"`` on one line."""
    text = " ".join(line.strip() for line in str(exc).strip().splitlines())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__
