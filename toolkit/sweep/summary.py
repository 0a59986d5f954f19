"""A sweep's summary in ``<out>/<sweep>/``: summary.csv (one row per run: index, key, the axis values, status,
failure reason, wall time, every scalar metric), summary.json (per metric min/median/mean/p95/p99/max over the
finished runs, the failure count, the gates' outcomes, the worst run) and index.html (the statistics table, the
gates, the plots, a link to the worst run's report), each written whole (`toolkit.sim.output.write_whole`).

>>> rows = [{"status": "ok", "metrics": {"e": 1.0}}, {"status": "ok", "metrics": {"e": 3.0}},
...         {"status": "failed", "metrics": {}}]
>>> s = statistics(rows)
>>> s["runs"], s["failures"], s["metrics"]["e"]["median"], s["metrics"]["e"]["max"]
(3, 1, 2.0, 3.0)
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..export.files import output_path
from ..provenance import __version__, environment
from ..sim.output import write_whole
from ..sim.pages import (Html, Link, Marked, check_page_target, figure, paragraph, section, summary_page,
                         write_page)
from .gates import GateOutcome

CSV, JSON, PAGE = "summary.csv", "summary.json", "index.html"


def statistics(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Runs, failures, and per metric (over the runs that finished ``ok``) count, min, median, mean, p95, p99, max."""
    ok = [r for r in rows if r["status"] == "ok"]
    names = sorted({name for r in ok for name in r["metrics"]} | ({"wall_time"} if ok else set()))
    metrics = {}
    for name in names:
        values = np.array([_value(r, name) for r in ok], dtype=float)
        values = values[np.isfinite(values)]
        if not values.size:
            continue
        p95, p99 = np.percentile(values, [95, 99])
        metrics[name] = {"count": int(values.size), "min": float(values.min()), "median": float(np.median(values)),
                         "mean": float(values.mean()), "p95": float(p95), "p99": float(p99), "max": float(values.max())}
    return {"runs": len(rows), "failures": len(rows) - len(ok), "metrics": metrics}


def _value(row: dict[str, Any], name: str) -> float:
    return row.get("wall_time", math.nan) if name == "wall_time" else row["metrics"].get(name, math.nan)


def metric_names(rows: Sequence[dict[str, Any]]) -> list[str]:
    """Every scalar metric some run measured, sorted."""
    return sorted({name for r in rows for name in r["metrics"]})


def _cell(value: Any) -> Any:
    """A CSV cell: numbers and text as they are, anything else (a list of a q1 axis) as JSON."""
    return value if isinstance(value, (int, float, str)) and not isinstance(value, bool) else json.dumps(value)


def write_csv(folder: Path, rows: Sequence[dict[str, Any]], axes: Sequence[str]) -> Path:
    """summary.csv: one row per run, in point order (the module doc's columns)."""
    metrics = metric_names(rows)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["index", "key", *axes, "status", "reason", "wall_time", *metrics])
    for r in sorted(rows, key=lambda r: r["index"]):
        writer.writerow([r["index"], r["key"], *(_cell(r["values"][a]) for a in axes), r["status"], r["reason"],
                         repr(float(r["wall_time"])), *(repr(r["metrics"][m]) if m in r["metrics"] else ""
                                                        for m in metrics)])
    text = buffer.getvalue()
    return write_whole(output_path(folder, CSV), lambda partial: partial.write_text(text, encoding="utf-8"))


def write_json(folder: Path, content: dict[str, Any]) -> Path:
    """summary.json (`content`: the statistics and what the sweep adds), with the toolkit's provenance."""
    text = json.dumps({**content, "provenance": environment()}, indent=1, allow_nan=True)
    return write_whole(output_path(folder, JSON), lambda partial: partial.write_text(text, encoding="utf-8"))


def read_json(folder: Path) -> dict[str, Any]:
    """summary.json of an earlier run into `folder`, or {} when there is none (or it cannot be read)."""
    try:
        return json.loads((folder / JSON).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def check_page(folder: Path) -> Path:
    """The path of ``<folder>/index.html`` when the summary page may be written there (`check_page_target`);
    FileExistsError otherwise. Called before any run."""
    return check_page_target(output_path(folder, PAGE))


STAT_COLUMNS = ("metric", "runs", "min", "median", "p95", "p99", "max")


def write_summary_page(folder: Path, name: str, stats: dict[str, Any], gates: Sequence[GateOutcome],
                       plots: dict[str, str], worst: str | None, *, description: str = "") -> Path:
    """index.html: the statistics table, the gates, the plots (file name → caption) and a link to the worst run's
    report page (`worst`: its folder, relative to `folder`)."""
    rows = [[metric, s["count"], s["min"], s["median"], s["p95"], s["p99"], s["max"]]
            for metric, s in stats["metrics"].items()]
    notes: list[Html] = []
    if description:
        notes.append(paragraph(description))
    if gates:
        notes.append(section("Gates", *(paragraph(Marked("pass" if g.passed else "FAIL", "good" if g.passed else "bad"),
                                                  f"  {g.text}") for g in gates)))
    if worst is not None:
        notes.append(paragraph("Worst run (largest max_tracking_error), re-run with its full report: ",
                               Link(worst, f"{worst}/index.html")))
    notes.append(paragraph("Per run: ", Link(CSV, CSV), "; statistics: ", Link(JSON, JSON), "."))
    if plots:
        notes.append(section("Plots", *(figure(file, caption) for file, caption in plots.items())))
    subtitle = (f"{stats['runs']} runs, {stats['failures']} failed; statistics over the finished runs; written "
                f"{environment()['created']} by toolkit {__version__}.")
    return write_page(folder, summary_page(f"toolkit sweep: {name}", STAT_COLUMNS, rows, subtitle=subtitle,
                                           notes=notes), PAGE)
