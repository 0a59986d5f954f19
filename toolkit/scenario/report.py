"""Running a scenario into its report folder ``<out>/<name>/``, written whole or not at all, and reading it back.

Before anything is simulated, the folder is checked (`toolkit.sim.runfiles.prepare_folder`): ``<out>`` is a folder
(or can be made) that can be written, ``<out>/<name>/`` does not exist unless ``overwrite`` (and then it must be a
report folder, one holding metrics.json: nothing else is ever replaced), and the run's size is within the bounds
(`spec.check_run_size`). The report is then built in a locked staging folder inside ``<out>`` and appears by one
rename (`toolkit.export.files.staging`, `publish`): a killed run leaves only a staging folder that the next run into
``<out>`` removes; with ``overwrite`` the old report is swapped out atomically.

A report folder holds metrics.json (with ``provenance``), rollout.npz (`toolkit.sim.runfiles.ARRAYS`), scenario.toml
(the scenario resolved: every default written out, the robot's path absolute), the plots, the video, thumbnail.png and
index.html, the page that shows it all (`toolkit.sim.report_page`). `load_run` reads any saved run (a report, or
``Rollout.save``) back. `write_summary` writes ``<out>/index.html``, one row per scenario run into ``<out>`` (what
``toolkit run --all`` leaves), linking each report's page; `check_summary` says beforehand whether it may.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import tomli_w

from ..export.files import output_path, publish, staging
from ..model import RobotModel
from ..provenance import __version__, environment
from ..sim.pages import check_page_target, paragraph, summary_page, write_page
from ..sim.report_page import RUN_COLUMNS, failed_row, run_row
from ..sim.runfiles import prepare_folder, read_arrays, remove_if_empty, write_run
from .build import build_task_reference, build_trajectory, load_robot, mismatched_models
from .simulate import simulate
from ..sim import VIDEO_FPS, VIDEO_SIZE
from .spec import Scenario, check_run_size, load_scenario

if TYPE_CHECKING:                                   # sim.rollout imports MuJoCo: only when a run is read back
    from ..sim.rollout import Rollout


def run_scenario(scenario: Scenario | str | Path, out_dir: str | Path = "out", *, video: bool | None = None,
                 plots: bool | None = None, progress: bool = False, overwrite: bool = False,
                 strict: bool = False) -> tuple[Path, dict]:
    """Run a scenario (a `Scenario`, or a path to its file) and write ``<out_dir>/<name>/`` whole; returns (the
    folder, the metrics).

    ``video``/``plots`` override [outputs]. ``overwrite`` replaces an earlier report of the same name (without it,
    an existing ``<out_dir>/<name>/`` is an error raised before the run). ``strict`` turns the limit warnings of
    `toolkit.scenario.simulate.check_reference` into an error, before the run. Every check of the module
    docstring comes before the simulation; on any error nothing is left behind. A failure of the video step does
    not lose the run: the report is written without video.mp4, and ``metrics["video_error"]`` says why.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    out_dir = Path(out_dir)
    final = output_path(out_dir, scenario.name)
    outputs = scenario.outputs
    want_video = outputs.get("video", True) if video is None else video
    want_plots = outputs.get("plots", True) if plots is None else plots
    created = prepare_folder(out_dir, final, overwrite)
    try:
        run = simulate_scenario(scenario, video=want_video, strict=strict, progress=progress)
        metrics = run.metrics()
        with staging(out_dir, scenario.name) as tmp:
            metrics = write_run(tmp, run, metrics, plots=want_plots, video=want_video,
                                fps=float(outputs.get("fps", VIDEO_FPS)), size=tuple(outputs.get("size", VIDEO_SIZE)),
                                extra={"scenario.toml": tomli_w.dumps(scenario.resolved())},
                                description=scenario.description)
            publish(tmp, final, replace=overwrite)
    except BaseException:
        remove_if_empty(out_dir, created)
        raise
    return final, metrics


def simulate_scenario(scenario: Scenario, *, video: bool = False, strict: bool = False,
                      progress: bool = False) -> Rollout:
    """The rollout of `scenario`, writing nothing: its robot, its size checked (`check_run_size`, with the video's
    bounds when `video`), its reference on the controller's model, then `simulate` (what `run_scenario` reports and
    a sweep's worker measures).

    >>> from toolkit.scenario import Scenario
    >>> s = Scenario(name="demo", robot="planar2r", trajectory={"type": "quintic", "q0": [0.0, 0.0], "q1": [0.1, 0.05],
    ...              "duration": 0.5}, controller={"type": "computed_torque"}, mismatch={"payload_mass": 0.5})
    >>> bool(simulate_scenario(s).metrics()["max_tracking_error"] > 0)
    True
    """
    robot = load_robot(scenario)
    check_run_size(scenario, robot.n, video=video)
    believed = mismatched_models(robot, scenario.mismatch).controller
    traj = build_trajectory(scenario, believed)
    return simulate(robot, traj, controller=scenario.controller["type"], rate=scenario.rate,
                    mismatch=scenario.mismatch, name=scenario.name, strict=strict, progress=progress,
                    disturbance=scenario.disturbance, task_reference=build_task_reference(scenario, robot),
                    **{k: v for k, v in scenario.controller.items() if k != "type"})


#: The summary page of `write_summary`, in the report folder ``<out>``.
SUMMARY_PAGE = "index.html"


def check_summary(out_dir: str | Path) -> Path:
    """The path of ``<out_dir>/index.html`` when `write_summary` may write it (nothing there, or a page the toolkit
    wrote); FileExistsError otherwise. Called before the runs."""
    return check_page_target(output_path(out_dir, SUMMARY_PAGE))


def write_summary(out_dir: str | Path, outcomes: list[tuple[str, dict[str, Any] | str]]) -> Path:
    """Write ``<out_dir>/index.html`` whole: one row per (name, outcome) of `outcomes`, in order, where an outcome
    is the metrics of a finished run (its report is ``<out_dir>/<name>/``) or the one-line reason it failed.
    Returns the page's path."""
    rows = [run_row(outcome, name) if isinstance(outcome, dict) else failed_row(name, outcome)
            for name, outcome in outcomes]
    failed = sum(not isinstance(outcome, dict) for _, outcome in outcomes)
    subtitle = (f"{len(outcomes)} scenarios, {failed} failed; written {environment()['created']} by toolkit "
                f"{__version__}. Each name and picture opens the run's report page.")
    note = paragraph("max joint error: the largest |q_ref − q| over the joints and the run (rad for a revolute "
                     "joint, m for a prismatic one); max tool error: the largest ‖p_ref − p‖ of the tool point; "
                     "τ vs mj_inverse: max ‖τ_ours − τ_MuJoCo‖ / max(1, ‖τ_MuJoCo‖) over the recorded samples; "
                     "real time ×: simulated seconds per wall-clock second of the closed loop.")
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    return write_page(out_dir, summary_page("toolkit run: summary", RUN_COLUMNS, rows, subtitle=subtitle,
                                            notes=[note]), SUMMARY_PAGE)


@dataclass(frozen=True, eq=False)
class SavedRun:
    """A run read back from its folder: the `Rollout` (the saved arrays; its ``plant`` rebuilt when the robot could
    be found, else None), the saved ``metrics`` (metrics.json), the `Scenario` of a report (None for a folder
    written by ``Rollout.save``), and the ``folder``."""

    rollout: Rollout
    metrics: dict[str, Any]
    scenario: Scenario | None
    folder: Path


def load_run(folder: str | Path, *, model: RobotModel | None = None) -> SavedRun:
    """Read a saved run (a report folder of `run_scenario`, or one of ``Rollout.save``) back.

    The arrays are exactly those saved (rollout.npz). The plant is rebuilt from scenario.toml (a report), else
    from `model`, else from the model file the metrics name (``provenance.model_hashed``) when it still has the
    saved SHA-256; with the saved mismatch's payload. Without a plant, ``rollout.plant`` is None (the arrays and
    ``metrics`` are still there; pass ``model=`` to plot or render).

    >>> import tempfile, toolkit as tk
    >>> run = tk.simulate(tk.load_model("planar2r"), tk.trajectory.quintic([0, 0], [0.2, 0.1], 0.5))
    >>> saved = tk.load_run(run.save(tempfile.mkdtemp() + "/run", plots=False))
    >>> bool((saved.rollout.q == run.q).all()), saved.rollout.plant.name
    (True, 'planar2r')
    """
    from ..sim.rollout import Rollout

    folder = Path(folder)
    arrays = read_arrays(folder)
    metrics_path = folder / "metrics.json"
    metrics = json.loads(metrics_path.read_text(encoding="utf-8"))
    scenario = load_scenario(folder / "scenario.toml") if (folder / "scenario.toml").is_file() else None
    robot = model
    if robot is None and scenario is not None:
        try:
            robot = load_robot(scenario)
        except (OSError, ValueError):                # the robot's file moved or changed: the arrays still load
            robot = None
    if robot is None:
        robot = _model_from_provenance(metrics.get("provenance", {}))
    plant = None if robot is None else mismatched_models(robot, metrics.get("mismatch", {})).plant
    if plant is not None and [j.name for j in plant.joints] != arrays["joints"]:
        raise ValueError(f"{folder}: the run's joints {arrays['joints']} are not those of {plant.name} "
                         f"{[j.name for j in plant.joints]}")
    context = {key: metrics.get(key) for key in ("scenario", "trajectory", "mismatch", "model_mismatch",
                                                  "controller_model", "controller")}
    run = Rollout(arrays["t"], arrays["q"], arrays["qd"], arrays["q_ref"], arrays["qd_ref"], arrays["qdd_ref"],
                  arrays["tau"], arrays["qdd"], arrays["rate"], arrays["wall_time"], task_ref=arrays["task_ref"])
    return SavedRun(replace(run, plant=plant, context=context), metrics, scenario, folder)


def _model_from_provenance(provenance: dict) -> RobotModel | None:
    """The model file a run's provenance names, when it still exists with the same SHA-256; else None."""
    import hashlib

    from ..io import load_model

    path = Path(provenance.get("model_hashed", ""))
    if not path.is_file() or hashlib.sha256(path.read_bytes()).hexdigest() != provenance.get("model_sha256"):
        return None
    return load_model(path)
