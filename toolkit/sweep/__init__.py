"""Sweeps: a sweep file (sweeps/<name>.toml, docs/sweep-format.md) names a base scenario and axes; every point is
an independent rollout on a local process pool or on Ray; the results are a summary (csv, json, plots, page), the
worst run's full report and gates for CI.

`spec` reads a sweep into its points (`load_sweep`), `task` is the unit of work a worker runs (`run_task`),
`pool` the local backend, `ray_backend` the Ray one (the only module that imports Ray, and only when asked),
`store` keeps each run's result as it arrives (resumption), `summary` and `plots` write the summary, `gates` judges
it, `run` puts it together (`run_sweep`).

This module is callable: ``tk.sweep(file_or_sweep, jobs=…, ray=…, out=…)`` is `run_sweep` (the package and the
function share the name the issue gave them; the module's class is set so that the call works however the
package was imported).
"""

import sys as _sys
import types as _types

from .gates import Gate, GateOutcome, parse_gates
from .pool import default_jobs, imap_unordered
from .run import SweepInterrupted, SweepResult, run_sweep, run_tasks
from .spec import SWEEPS_DIR, Axis, Point, Sweep, find_sweep, load_sweep, sweep_from_table, sweep_paths
from .task import Task, TaskLost, run_task

__all__ = ["Axis", "Gate", "GateOutcome", "Point", "SWEEPS_DIR", "Sweep", "SweepInterrupted", "SweepResult", "Task",
           "TaskLost", "default_jobs", "find_sweep", "imap_unordered", "load_sweep", "parse_gates", "run_sweep",
           "run_task", "run_tasks", "sweep_from_table", "sweep_paths"]


class _CallableModule(_types.ModuleType):
    """The module `toolkit.sweep`, callable as `run_sweep`."""

    def __call__(self, *args, **kwargs) -> SweepResult:
        return run_sweep(*args, **kwargs)


_sys.modules[__name__].__class__ = _CallableModule
