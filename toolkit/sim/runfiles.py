"""The folder of a run, written whole: ``rollout.npz`` (the time series), ``metrics.json``, plots, a video, and a
page to look at it all (``index.html``, with ``thumbnail.png``: `toolkit.sim.report_page`).

``rollout.npz`` (`ARRAYS`, numpy's ``np.savez``, no pickles): t (m,) s; q, qd, qdd (MuJoCo's q̈ of each step), q_ref,
qd_ref, qdd_ref, tau (the applied torques), tau_inverse_dynamics (our Newton-Euler on the recorded (q, q̇, q̈), with
the inertials the MJCF holds) and tau_mj_inverse (MuJoCo's `mj_inverse` on the same samples), each (m, n); and
rate (Hz), wall_time (s), joints (names); for a task-space run also task_ref (m, 24), the tool reference it tracked
(`toolkit.sim.task_space`), which the tool errors are measured against. `read_arrays` gives a `Rollout` back with
exactly these arrays.

The rules of the folder (docs/bounds.md) are checked before the run by `prepare_folder` and kept by
`toolkit.export.files.staging` / `publish`: ``<out>/<name>/`` is written whole or not at all, and an existing one is
replaced only with ``overwrite`` (and only when it is a report folder, one holding metrics.json).
"""

from __future__ import annotations

import errno
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..export.files import output_path, staging
from . import VIDEO_FPS, VIDEO_SIZE

if TYPE_CHECKING:
    from .rollout import Rollout

#: The time series of rollout.npz, in order (``qdd`` is the Rollout's ``qacc``).
ARRAYS = ("t", "q", "qd", "qdd", "q_ref", "qd_ref", "qdd_ref", "tau", "tau_inverse_dynamics", "tau_mj_inverse")


def write_arrays(folder: Path, run: Rollout) -> str:
    """Write ``rollout.npz`` (`ARRAYS`, rate, wall_time, joints) of `run` into `folder`; returns the file name."""
    ours, theirs = run.inverse_dynamics_torques
    arrays = dict(t=run.t, q=run.q, qd=run.qd, qdd=run.qacc, q_ref=run.q_ref, qd_ref=run.qd_ref, qdd_ref=run.qdd_ref,
                  tau=run.tau, tau_inverse_dynamics=ours, tau_mj_inverse=theirs)
    if run.task_ref is not None:
        arrays["task_ref"] = run.task_ref
    with open(output_path(folder, "rollout.npz"), "xb") as fh:
        np.savez(fh, **arrays, rate=np.float64(run.rate), wall_time=np.float64(run.wall_time),
                 joints=np.array([j.name for j in run.plant.joints]))
    return "rollout.npz"


def read_arrays(folder: str | Path) -> dict[str, Any]:
    """The content of ``<folder>/rollout.npz``: `ARRAYS` as float arrays, ``rate``, ``wall_time`` (floats) and
    ``joints`` (a list of names), and ``task_ref`` (None unless saved); ValueError naming the file when it is
    missing or incomplete."""
    path = Path(folder) / "rollout.npz"
    if not path.is_file():
        raise FileNotFoundError(errno.ENOENT, f"{path} does not exist: {folder} is not a saved run")
    with np.load(path, allow_pickle=False) as data:
        missing = sorted((set(ARRAYS) | {"rate", "wall_time", "joints"}) - set(data.files))
        if missing:
            raise ValueError(f"{path}: lacks {missing}")
        out: dict[str, Any] = {name: np.array(data[name], dtype=float) for name in ARRAYS}
        out.update(rate=float(data["rate"]), wall_time=float(data["wall_time"]), joints=data["joints"].tolist(),
                   task_ref=np.array(data["task_ref"], dtype=float) if "task_ref" in data.files else None)
    return out


def write_run(folder: Path, run: Rollout, metrics: dict[str, Any], *, plots: bool = True, video: bool = False,
              fps: float = VIDEO_FPS, size: tuple[int, int] = VIDEO_SIZE, extra: dict[str, str] | None = None,
              description: str = "") -> dict:
    """Write the files of `run` into `folder` (a fresh staging folder): rollout.npz, the `extra` text files
    (name → text), the plots, the video (a failure of the video is recorded in ``video_error`` and leaves no file),
    the thumbnail and the page index.html (`toolkit.sim.report_page`; `description` under its title), and last
    metrics.json (`metrics` plus ``files``, the list of what was written). Returns the metrics written."""
    from . import plots as plot_module
    from . import report_page

    metrics = dict(metrics)
    files = ["metrics.json", write_arrays(folder, run)]
    for name, text in (extra or {}).items():
        output_path(folder, name).write_text(text, encoding="utf-8")
        files.append(name)
    if plots:
        files += plot_module.write_plots(folder, run)
    if video:
        target = output_path(folder, "video.mp4")
        try:
            run.video(target, fps=fps, size=size)
            files.append("video.mp4")
        except Exception as exc:                        # the run stays; the report says what became of its video
            target.unlink(missing_ok=True)
            lines = str(exc).strip().splitlines()
            metrics["video_error"] = f"{type(exc).__name__}: {lines[0] if lines else 'no message'}"
    thumbnail = report_page.write_thumbnail(folder, run, files)
    metrics["files"] = files + ([thumbnail] if thumbnail else []) + ["index.html"]
    output_path(folder, "index.html").write_text(report_page.run_page(run.plant, metrics, description=description),
                                                 encoding="utf-8")
    output_path(folder, "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    return metrics


def prepare_folder(out_dir: Path, final: Path, overwrite: bool, *, marker: str = "metrics.json") -> bool:
    """Check, before a run, that `final` (``<out_dir>/<name>``) may be written: `out_dir` is a folder (made if missing)
    that can be written, and `final` does not exist unless `overwrite` (and then it is a report folder: one holding
    `marker`, the file every report of its kind has — anything else a user put there is never replaced). One-line
    OSErrors; returns True when `out_dir` was made here (`remove_if_empty` undoes that after a failure)."""
    if out_dir.exists() and not out_dir.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, f"{out_dir} is a file, not a folder for reports")
    if os.path.lexists(final):
        if not overwrite:
            raise FileExistsError(errno.EEXIST, f"{final} exists (an earlier report): not replacing it without "
                                                f"overwrite (overwrite=True; toolkit run --overwrite)")
        if final.is_symlink() or not (final / marker).is_file():
            raise FileExistsError(errno.EEXIST, f"{final} exists and is not a report folder (no {marker}): "
                                                f"not replacing it, even with overwrite")
    created = not out_dir.exists()
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OSError(exc.errno, f"cannot make the report folder {out_dir}: {exc.strerror or exc}") from None
    try:
        with staging(out_dir, "probe"):                 # OSError "cannot write into <out_dir>: …"
            pass
    except OSError:
        remove_if_empty(out_dir, created)
        raise
    return created


def remove_if_empty(folder: Path, created: bool) -> None:
    """Remove `folder` when this run made it and it holds nothing."""
    if created and folder.is_dir() and not any(folder.iterdir()):
        folder.rmdir()
