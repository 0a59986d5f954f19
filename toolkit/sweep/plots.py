"""The plots of a sweep (PNG, matplotlib on the Agg canvas, no pyplot): per numeric axis one figure with a panel per
metric (the metric against the axis, one dot per finished run), and a histogram of ``max_tracking_error``.

Metrics that are the same in every run (``rate``, ``simulated_time`` of a sweep that keeps them) are left out of
the panels (the statistics table has them); axes whose values are not numbers (``robot``, a list of ``q1``) get no
figure.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..export.files import output_path

DPI = 100
HISTOGRAM = "hist_max_tracking_error.png"


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def axis_file(axis: str) -> str:
    """The file name of an axis's figure: ``vs_mismatch.payload_mass.png``."""
    return f"vs_{axis}.png"


def write_plots(folder: Path, rows: Sequence[dict[str, Any]], axes: Sequence[str]) -> dict[str, str]:
    """Write the figures (module doc) into `folder`; returns file name → caption."""
    from matplotlib.figure import Figure

    ok = [r for r in rows if r["status"] == "ok"]
    metrics = sorted({m for r in ok for m in r["metrics"]})
    varying = [m for m in metrics if len({r["metrics"].get(m) for r in ok}) > 1]
    written: dict[str, str] = {}
    for axis in axes:
        points = [r for r in ok if _number(r["values"][axis])]
        if not points or not varying:
            continue
        x = np.array([r["values"][axis] for r in points], dtype=float)
        cols = min(3, len(varying))
        rows_ = -(-len(varying) // cols)
        fig = Figure(figsize=(4.2 * cols, 3.0 * rows_ + 0.6))
        for k, metric in enumerate(varying):
            ax = fig.add_subplot(rows_, cols, k + 1)
            y = np.array([r["metrics"].get(metric, math.nan) for r in points], dtype=float)
            ax.plot(x, y, "o", markersize=3)
            ax.set_xlabel(axis)
            ax.set_title(metric, fontsize=10)
            ax.grid(True, alpha=0.3)
        fig.suptitle(f"every metric against {axis} ({len(points)} finished runs)")
        fig.tight_layout()
        name = axis_file(axis)
        fig.savefig(output_path(folder, name), dpi=DPI)
        written[name] = f"the metrics against {axis}, one dot per finished run"
    errors = [r["metrics"]["max_tracking_error"] for r in ok if _number(r["metrics"].get("max_tracking_error"))]
    if errors:
        fig = Figure(figsize=(6.0, 3.6))
        ax = fig.add_subplot(1, 1, 1)
        ax.hist(errors, bins=min(30, max(5, len(errors) // 5)))
        ax.set_xlabel("max_tracking_error [rad | m]")
        ax.set_ylabel("runs")
        ax.set_title(f"max_tracking_error over {len(errors)} finished runs")
        fig.tight_layout()
        fig.savefig(output_path(folder, HISTOGRAM), dpi=DPI)
        written[HISTOGRAM] = "histogram of max_tracking_error"
    return written
