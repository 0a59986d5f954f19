"""Running a sweep: every point not finished yet (`toolkit.sweep.store`) as an independent rollout on the local
pool or on Ray, each result stored as it arrives, then the summary (csv, json, plots, page), the worst run's full
report and the gates.

`run_sweep` is ``tk.sweep(...)``. The same sweep gives the same numbers on every backend: the points are built in
this process (`toolkit.sweep.spec`) and each worker runs the same `run_task` on the same resolved table. On Ctrl-C
the workers stop, summary.csv and summary.json are written for what finished, and `SweepInterrupted` (a
KeyboardInterrupt) says how far it came; a rerun into the same folder goes on from there.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..export.files import output_path
from ..scenario import run_scenario
from . import pool, summary
from .gates import GateOutcome, judge
from .plots import write_plots
from .spec import Point, Sweep, load_sweep
from .store import store_result, stored_results
from .task import Task, TaskLost, lost_result, make_task, run_task

#: The folder of the worst run's report inside ``<out>/<sweep>/``.
WORST = "worst"


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep: `finished` of `total` runs are stored, the summary of those is in `folder`."""

    def __init__(self, finished: int, total: int, folder: Path) -> None:
        super().__init__(f"{finished} of {total} runs finished; summary of those in {folder}")
        self.finished, self.total, self.folder = finished, total, folder


@dataclass(frozen=True)
class SweepResult:
    """A sweep's outcome: its folder, one row per run (point order: ``index``, ``key``, ``values``, ``status``,
    ``reason``, ``wall_time``, ``metrics``), the statistics (`toolkit.sweep.summary.statistics`), the gates judged,
    how many runs ran now (``ran``) and how many were already finished (``reused``), and the worst run's folder."""

    name: str
    folder: Path
    rows: tuple[dict[str, Any], ...]
    statistics: dict[str, Any]
    gates: tuple[GateOutcome, ...]
    ran: int
    reused: int
    worst: Path | None

    @property
    def failed_gates(self) -> list[GateOutcome]:
        """The gates that do not hold."""
        return [g for g in self.gates if not g.passed]

    def column(self, metric: str) -> list[float | None]:
        """One metric over the runs, in point order (None for a failed run)."""
        return [r["metrics"].get(metric) for r in self.rows]


def run_tasks(fn: Callable[[Any], Any], tasks: list[Any], *, jobs: int | None = None,
              ray: bool | str | None = None) -> Iterator[tuple[Any, Any]]:
    """(task, result) as each finishes, on Ray (``ray``: True for a local one or Ray already initialised, or an
    address) or on the local pool of `jobs` processes; a lost task's result is a `TaskLost`."""
    if ray:
        from . import ray_backend

        return ray_backend.imap_unordered(fn, tasks, address=None if ray is True else ray)
    return pool.imap_unordered(fn, tasks, jobs=jobs)


def run_sweep(sweep: Sweep | str | Path, *, jobs: int | None = None, ray: bool | str | None = None,
              out: str | Path = "out", worst: bool = True, progress: bool = False,
              task_fn: Callable[[Task], dict[str, Any]] = run_task) -> SweepResult:
    """Run a sweep (a `Sweep`, a sweep file, or a name under sweeps/) into ``<out>/<name>/``; see the module doc.

    ``jobs``: local worker processes (default: all cores); ``ray``: run on Ray instead (True: a local Ray, or the
    one already initialised; a string: the cluster's address). ``worst``: re-run the run of largest
    ``max_tracking_error`` with its full report (plots and video) into ``<out>/<name>/worst/``. ``progress``: a
    progress bar on stderr. ``task_fn``: what each worker runs (`run_task`; tests pass a wrapper).

    >>> import tempfile, toolkit as tk
    >>> s = tk.sweep.sweep_from_table({"name": "demo", "scenario": {"robot": "planar2r", "trajectory": {"type":
    ...     "quintic", "q0": [0.0, 0.0], "q1": [0.3, 0.2], "duration": 0.2}, "controller": {"type": "computed_torque"}},
    ...     "axes": {"mismatch.payload_mass": [0.0, 1.0]}, "gates": {"failures": "== 0"}})
    >>> r = tk.sweep(s, jobs=1, out=tempfile.mkdtemp(), worst=False)
    >>> r.ran, r.statistics["failures"], [g.passed for g in r.gates], r.column("max_tracking_error")[0] < r.column("max_tracking_error")[1]
    (2, 0, [True], True)
    """
    if not isinstance(sweep, Sweep):
        sweep = load_sweep(sweep)
    out = Path(out)
    folder = output_path(out, sweep.name)
    summary.check_page(folder)                                  # a page of the user's there: before any run
    folder.mkdir(parents=True, exist_ok=True)
    tasks = [make_task(p.index, p.scenario) for p in sweep.points]
    done = stored_results(folder, [t.key for t in tasks])
    todo = list({t.key: t for t in tasks if t.key not in done}.values())     # a scenario twice: one run
    results = dict(done)
    axes = [a.key for a in sweep.axes]
    try:
        _collect(sweep, folder, todo, results, task_fn, jobs=jobs, ray=ray, progress=progress)
    except KeyboardInterrupt:
        rows = _rows(sweep, tasks, results)
        _write_tables(folder, sweep, rows, summary.statistics(rows), axes, [], None)
        raise SweepInterrupted(len(rows), len(tasks), folder) from None
    rows = _rows(sweep, tasks, results)
    stats = summary.statistics(rows)
    gates = tuple(judge(sweep.gates, stats))
    worst_folder = _worst(sweep, folder, rows) if worst else None
    plots = write_plots(folder, rows, axes)
    _write_tables(folder, sweep, rows, stats, axes, gates, worst_folder)
    summary.write_summary_page(folder, sweep.name, stats, gates, plots,
                               None if worst_folder is None else worst_folder.name, description=sweep.description)
    return SweepResult(sweep.name, folder, tuple(rows), stats, gates, len(todo), len(done), worst_folder)


def _collect(sweep: Sweep, folder: Path, todo: list[Task], results: dict[str, dict], task_fn, *, jobs, ray,
             progress: bool) -> None:
    """Run `todo`, storing each result as it arrives (into `results` and ``runs/<key>.json``), with a progress bar."""
    from tqdm import tqdm

    points = {p.index: p for p in sweep.points}
    failed = 0
    with tqdm(total=len(todo), unit="run", file=sys.stderr, disable=not progress or not todo,
              desc=sweep.name, dynamic_ncols=True) as bar:
        for task, result in run_tasks(task_fn, todo, jobs=jobs, ray=ray):
            if isinstance(result, TaskLost):
                result = lost_result(task, result)
            store_result(folder, task, result, points[task.index].values)
            results[task.key] = {**result, "values": points[task.index].values}
            failed += result["status"] != "ok"
            bar.set_postfix(failed=failed, refresh=False)
            bar.update()


def _rows(sweep: Sweep, tasks: list[Task], results: dict[str, dict]) -> list[dict[str, Any]]:
    """One row per point that has a result, in point order (a point's own index and values: two points of the same
    scenario share one run)."""
    rows = []
    for point, task in zip(sweep.points, tasks):
        if task.key in results:
            r = results[task.key]
            rows.append({"index": point.index, "key": task.key, "values": point.values, "status": r["status"],
                         "reason": r["reason"], "wall_time": r["wall_time"], "metrics": r["metrics"]})
    return rows


def _write_tables(folder: Path, sweep: Sweep, rows: list[dict], stats: dict[str, Any], axes: list[str], gates,
                  worst: Path | None) -> None:
    summary.write_csv(folder, rows, axes)
    content = {"sweep": sweep.name, "mode": sweep.mode, "points": len(sweep.points), **stats,
               "gates": [{"gate": g.gate.name, "condition": g.gate.condition, "value": g.value, "passed": g.passed}
                         for g in gates],
               "worst": None if worst is None else {"folder": worst.name, "key": _worst_row(rows)["key"]}}
    summary.write_json(folder, content)


def _worst_row(rows: list[dict]) -> dict | None:
    ok = [r for r in rows if r["status"] == "ok" and "max_tracking_error" in r["metrics"]]
    return max(ok, key=lambda r: r["metrics"]["max_tracking_error"]) if ok else None


def _worst(sweep: Sweep, folder: Path, rows: list[dict]) -> Path | None:
    """Re-run the worst finished run with its full report into ``<folder>/worst/`` (unless the report there is
    already that run's, as summary.json says)."""
    row = _worst_row(rows)
    if row is None:
        return None
    target = folder / WORST
    earlier = summary.read_json(folder).get("worst") or {}
    if earlier.get("key") == row["key"] and (target / "index.html").is_file():
        return target
    point: Point = sweep.points[row["index"]]
    outputs = {**point.scenario.outputs, "plots": True, "video": True}
    scenario = dataclasses.replace(point.scenario, name=WORST, outputs=outputs,
                                   description=f"the worst run of sweep {sweep.name}: point {point.index}, "
                                               f"{point.values}")
    final, _ = run_scenario(scenario, folder, overwrite=True)
    return final
