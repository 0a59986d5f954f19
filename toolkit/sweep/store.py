"""A sweep's folder ``<out>/<sweep>/``: each finished run's result stored whole as it arrives
(``runs/<key>.json``, `toolkit.sim.output.write_whole`), keyed by `run_key`, so that a rerun into the same folder
runs only what is missing and an interrupted sweep keeps what finished.

`run_key` = SHA-256 of the canonical JSON (sorted keys, no spaces) of the resolved scenario, the toolkit's version
and, for a robot given as a file, the SHA-256 of that file's text: a changed scenario, model file or toolkit runs
again, an unchanged one never does. A stored result whose worker died (``"lost"``: killed, out of memory) counts
as not finished: a rerun tries it again.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..export.files import output_path
from ..provenance import __version__
from ..sim.output import write_whole

if TYPE_CHECKING:                                     # task.py imports run_key from here
    from .task import Task

RUNS = "runs"


def run_key(table: dict[str, Any], model_file: tuple[str, str] | None = None) -> str:
    """The key of a run: SHA-256 (hex) of its resolved scenario `table`, the toolkit version and the model file.

    >>> run_key({"robot": "ur5", "rate": 1000.0}) == run_key({"rate": 1000.0, "robot": "ur5"})
    True
    >>> len(run_key({"robot": "ur5"}))
    64
    """
    model = None if model_file is None else hashlib.sha256(model_file[1].encode()).hexdigest()
    text = json.dumps({"scenario": table, "toolkit": __version__, "model_sha256": model}, sort_keys=True,
                      separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def runs_folder(folder: Path) -> Path:
    """``<folder>/runs``, made if missing."""
    path = output_path(folder, RUNS)
    path.mkdir(parents=True, exist_ok=True)
    return path


def store_result(folder: Path, task: Task, result: dict[str, Any], values: dict[str, Any]) -> Path:
    """Write one run's result whole as ``runs/<key>.json`` (with its point's axis `values`)."""
    record = {**result, "values": values, "toolkit_version": __version__}
    text = json.dumps(record, indent=1, sort_keys=True)
    return write_whole(output_path(runs_folder(folder), f"{task.key}.json"),
                       lambda partial: partial.write_text(text, encoding="utf-8"))


def stored_results(folder: Path, keys: list[str]) -> dict[str, dict[str, Any]]:
    """key → stored result, for the `keys` finished in `folder` (unreadable files and lost runs left out)."""
    found = {}
    runs = folder / RUNS
    for key in keys:
        path = runs / f"{key}.json"
        try:
            record = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if record.get("key") == key and record.get("status") in ("ok", "failed") and not record.get("lost"):
            found[key] = record
    return found
