"""Headless closed loop: our controller drives the exported MJCF in MuJoCo at a fixed control rate.

The plant is ``tk.to_mjcf(plant)`` compiled by MuJoCo, with these choices made here (documented, not in the file):
the timestep equals the control period (default 1 kHz) and the integrator is MuJoCo's semi-implicit Euler,
so one `mj_step` per control tick applies the torque computed at that tick's state; Euler's implicit joint
damping is off (``mjDSBL_EULERDAMP``), so the velocity update uses exactly the q̈ that ``d.qacc`` records
(with it on, a damped joint would integrate a different, implicitly damped q̈ than the recorded one, and the
recorded samples would still agree with `mj_inverse` while the arm tracked worse); contacts and all
constraints (joint-limit, equality) are disabled, so the plant is the rigid-body arm alone (a reference that
leaves the joint range is rejected before the run instead), except the joints' frictionloss, which is the drive's
Coulomb friction (MuJoCo's constraint: it holds a resting joint softly and is ±τ_c while the joint slides; with no
Coulomb friction there is no constraint row at all). Torques go through the MJCF's motor actuators (``d.ctrl``,
gear 1, one per joint in our joint order, on the joint side: ctrl is the joint torque; their ctrlrange is the effort
limit), and each tick clips ``ctrl`` at the plant's torque–speed bounds, which MJCF cannot express
(`toolkit.dynamics.bodies.drive_torque_bounds`: the motor gives less torque along the motion as it speeds up).

A `Disturbance` is an external wrench at the tool point (world axes) over a time window, applied through
``xfrc_applied`` of the last body, which MuJoCo applies at that body's centre of mass: each tick inside the window
the tick writes the force and the moment moved from the tool point to the COM, m_COM = m + (p_tool − c) × f, with
p_tool and c from our kinematics of the plant at that tick's q.

Recorded per tick k (t_k = k / rate): the state (q, q̇)_k before the step, the reference, the applied τ_k and
MuJoCo's q̈_k computed inside that step, so that (q, q̇, q̈, τ)_k is one consistent inverse-dynamics sample.

A tick is one compiled call (`_tick`: record the last step, check the state, the controller's law
(`toolkit.sim.task_space.controller_law`: joint or task space), the plant's torque–speed bounds, the disturbance,
write the motors' ``ctrl``) on MuJoCo's own arrays, then one `mj_step`: the loop adds a few microseconds to the
step (`scripts/bench_rollout.py`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Mapping

import mujoco
import numpy as np
from numba import njit

from ..dynamics.bodies import clip_to_drives
from ..kinematics import link_frames
from ..model import K_COM, RobotModel
from ..trajectory import Trajectory
from . import VIDEO_FPS, VIDEO_SIZE
from .control import Controller
from .task_space import X_WIDTH, JointPath, controller_law

#: `_tick`'s statuses besides 0: the state after the last step diverged; the controller's torque is not finite;
#: the task-space law met a singular J (a status of the law: `task_space.STATUS_SINGULAR_TASK`, shifted by 8).
DIVERGED, BAD_TORQUE, SINGULAR_TASK = 1, 2, 11

if TYPE_CHECKING:
    from matplotlib.figure import Figure


class RolloutError(RuntimeError):
    """The closed loop failed: a non-finite or diverging state; the message names the time and the joint."""


@dataclass(frozen=True, eq=False)
class Rollout:
    """A closed-loop run: t (m,) s; q, qd, q_ref, qd_ref, qdd_ref, tau, qacc, error (m, n); timing; what ran.

    ``error`` = q_ref − q (rad or m); ``tau`` the joint torque the motors applied (``qfrc_actuator``: the
    controller's, clipped at the ctrlrange = effort limits even when the controller does not saturate); ``qacc`` MuJoCo's
    joint acceleration at each sample; ``wall_time`` the seconds the loop took; ``rate`` the control rate, Hz.
    ``task_ref`` (m, 24): the tool pose reference a task-space controller tracked (`toolkit.sim.task_space.X_P` …;
    None for a joint-space run, whose tool reference is FK(q_ref)); ``disturbance`` the external wrench, if any.
    ``plant`` is the simulated robot (with any payload), ``controller`` the controller that drove it, ``context`` the
    entries that describe the run in its metrics (``scenario``, ``trajectory``, ``mismatch``, ``model_mismatch``,
    ``controller_model``); `tk.simulate` and `run_scenario` fill them, and `metrics`, `plot`, `video` and `save` need
    the plant. ``mj_model`` is the MuJoCo model the loop stepped (None for a run read back: the metrics build it
    from the plant).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    tau: np.ndarray
    qacc: np.ndarray
    rate: float
    wall_time: float
    plant: RobotModel | None = None
    controller: Controller | None = None
    context: Mapping[str, Any] = field(default_factory=dict)
    task_ref: np.ndarray | None = None
    disturbance: Disturbance | None = None
    mj_model: mujoco.MjModel | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        for name in ("t", "q", "qd", "q_ref", "qd_ref", "qdd_ref", "tau", "qacc", "task_ref"):
            if getattr(self, name) is not None:
                getattr(self, name).setflags(write=False)
        object.__setattr__(self, "context", MappingProxyType(dict(self.context)))

    @property
    def error(self) -> np.ndarray:
        """Tracking error q_ref − q, (m, n)."""
        return self.q_ref - self.q

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second of the closed loop."""
        return float(self.t.size / self.rate / max(self.wall_time, 1e-12))

    @cached_property
    def inverse_dynamics_torques(self) -> tuple[np.ndarray, np.ndarray]:
        """(ours, MuJoCo's) inverse-dynamics torques (m, n) on the recorded (q, q̇, q̈), computed once
        (`toolkit.sim.metrics.inverse_dynamics_pair`)."""
        from .metrics import inverse_dynamics_pair

        return inverse_dynamics_pair(self)

    def metrics(self) -> dict[str, Any]:
        """The run's metrics, the keys of metrics.json (`toolkit.sim.metrics.run_metrics`; ``files`` aside)."""
        from .metrics import run_metrics

        return run_metrics(self)

    def plot(self) -> dict[str, Figure]:
        """Matplotlib figures (Agg canvas, no pyplot) by file name: tracking, error, torque, tool error
        (`toolkit.sim.plots.run_figures`)."""
        from .plots import run_figures

        return run_figures(self)

    def video(self, path: str | Path | None = None, *, fps: float = VIDEO_FPS, size: tuple[int, int] = VIDEO_SIZE,
              ghost: bool = False) -> np.ndarray | Path:
        """The run replayed offscreen (`toolkit.sim.video.RunVideo`: framed on the motion, the reference path, the
        overlay with the scenario's name, time and tool error, a payload drawn when the run had one; ``ghost`` adds a
        see-through arm at q_ref): RGB frames (f, height, width, 3) uint8 at `fps` frames per second of simulated
        time, or, with `path`, an MP4 streamed there (returns the path). ``size`` = (width, height).

        >>> import toolkit as tk
        >>> run = tk.simulate(tk.load_model("planar2r"), tk.trajectory.quintic([0, 0], [0.1, 0.05], 1.0))
        >>> run.video(fps=2, size=(64, 48)).shape
        (2, 48, 64, 3)
        """
        from .metrics import plant_of
        from .video import RunVideo, write_run_video

        plant = plant_of(self)
        looks = {"title": self.context.get("scenario") or plant.name, "ghost": ghost,
                 "payload_mass": (self.context.get("mismatch") or {}).get("payload_mass")}
        if path is not None:
            return write_run_video(path, plant, self, fps=fps, size=size, **looks)
        with RunVideo(plant, self, fps=fps, width=size[0], height=size[1], **looks) as frames:
            return np.stack(list(frames))

    def save(self, folder: str | Path, *, plots: bool = True, video: bool = False, overwrite: bool = False) -> Path:
        """Write the run into `folder` whole (rollout.npz, metrics.json, plots, with `video` an MP4); an existing
        `folder` is replaced only with `overwrite` (and only a report folder). `tk.load_run(folder)` reads it back."""
        from ..export.files import output_path, publish, staging
        from .runfiles import prepare_folder, remove_if_empty, write_run

        folder = Path(folder)
        out_dir = folder.parent
        final = output_path(out_dir, folder.name)
        created = prepare_folder(out_dir, final, overwrite)
        try:
            metrics = self.metrics()
            with staging(out_dir, folder.name) as tmp:
                write_run(tmp, self, metrics, plots=plots, video=video)
                publish(tmp, final, replace=overwrite)
        except BaseException:
            remove_if_empty(out_dir, created)
            raise
        return final


@dataclass(frozen=True)
class Disturbance:
    """An external wrench on the plant's tool: ``force`` (3,) N and ``torque`` (3,) N·m, world axes, the force acting
    at the tool point, from ``start`` for ``duration`` s (the ticks with start ≤ t < start + duration)."""

    force: tuple[float, float, float]
    torque: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start: float = 0.0
    duration: float = float("inf")

    def __post_init__(self) -> None:
        for name in ("force", "torque"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise ValueError(f"disturbance {name} must be 3 finite numbers, got {getattr(self, name)!r}")
            object.__setattr__(self, name, tuple(float(v) for v in value))
        if not (np.isfinite(self.start) and self.start >= 0 and self.duration > 0):
            raise ValueError(f"disturbance start must be ≥ 0 s and duration > 0 s, got {self.start}, {self.duration}")

    def window(self, rate: float) -> np.ndarray:
        """The ticks [k0, k1) it acts on at `rate` Hz, int64 (2,)."""
        k0 = int(np.ceil(self.start * rate - 1e-9))
        end = self.start + self.duration
        k1 = int(np.ceil(end * rate - 1e-9)) if np.isfinite(end) else np.iinfo(np.int64).max
        return np.array([k0, k1], dtype=np.int64)


def plant_model(plant: RobotModel, rate: float = 1000.0) -> mujoco.MjModel:
    """MuJoCo model of `plant` (``to_mjcf``) set up as the rollout's plant: timestep 1/rate, explicit-damping
    Euler, no contacts, joint limits or equalities (the frictionloss constraint, Coulomb friction, stays)."""
    from ..export.mjcf import to_mjcf

    if not (np.isfinite(rate) and rate > 0):
        raise ValueError(f"rate must be a number > 0 Hz, got {rate}")
    m = mujoco.MjModel.from_xml_string(to_mjcf(plant))
    m.opt.timestep = 1.0 / rate
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
    m.opt.disableflags |= (mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_LIMIT
                           | mujoco.mjtDisableBit.mjDSBL_EQUALITY | mujoco.mjtDisableBit.mjDSBL_EULERDAMP)
    _check_layout(plant, m)
    return m


def _check_layout(plant: RobotModel, m: mujoco.MjModel) -> None:
    """qpos/qvel in our joint order, one motor with gear 1 per joint: else a clear error (the export contract)."""
    names = [plant.joints[i].name for i in range(plant.n)]
    got = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)]
    if got != names or m.nq != plant.n or m.nv != plant.n:
        raise ValueError(f"the MJCF of {plant.name} must have joints {names} as qpos, got {got} (nq = {m.nq})")
    jnt = m.actuator_trnid[:, 0]
    if m.nu != plant.n or not np.array_equal(jnt, np.arange(plant.n)) or not np.allclose(m.actuator_gear[:, 0], 1.0):
        raise ValueError(f"the MJCF of {plant.name} must have one gear-1 motor per joint in joint order, "
                         f"got {m.nu} actuators on joints {jnt.tolist()}")


def rollout(plant: RobotModel, controller: Controller, trajectory: Trajectory, *, rate: float = 1000.0,
            q_offset: np.ndarray | None = None, max_speed: float = 100.0, progress: bool = False,
            mj_model: mujoco.MjModel | None = None, task_reference=None,
            disturbance: Disturbance | None = None) -> Rollout:
    """Run `controller` on the MuJoCo plant built from `plant` along `trajectory` at `rate` Hz.

    The arm starts at the reference's first state (plus ``q_offset``, (n,), if given). A task-space controller
    tracks ``task_reference`` (an object with ``rows(t)`` → (m, 24): `task_space.PoseLine`, `task_space.JointPath`;
    default: the tool path of `trajectory` on the plant); `trajectory` stays the joint reference the run records
    (q_ref). ``disturbance``: an external wrench at the tool (`Disturbance`). RolloutError when the state turns
    non-finite, a joint speed exceeds ``max_speed`` (rad/s or m/s) or a task-space law meets a singular J, naming the
    time and joint.
    """
    n = plant.n
    if controller.model.n != n or trajectory.n != n:
        raise ValueError(f"plant ({n} joints), controller ({controller.model.n}) and trajectory ({trajectory.n}) must agree")
    m = mj_model if mj_model is not None else plant_model(plant, rate)
    if abs(m.opt.timestep * rate - 1.0) > 1e-9:
        raise ValueError(f"the plant's timestep {m.opt.timestep:g} s must be the control period 1/{rate:g} s")
    steps = int(round(trajectory.duration * rate))
    t = np.arange(steps) / rate
    q_ref, qd_ref, qdd_ref = trajectory.at(t)
    _check_reference(plant, q_ref)
    task_ref = None
    if controller.is_task_space:
        task_ref = (task_reference if task_reference is not None else JointPath(plant, trajectory)).rows(t)
    d = mujoco.MjData(m)
    d.qpos[:] = q_ref[0] + (0.0 if q_offset is None else np.asarray(q_offset, dtype=float))
    d.qvel[:] = qd_ref[0]
    ref, rec = np.stack([q_ref, qd_ref, qdd_ref]), np.empty((4, steps, n))       # rec: q, q̇, τ, q̈ per tick
    x_ref = task_ref if task_ref is not None else np.zeros((1, X_WIDTH))
    wrench = np.zeros(6) if disturbance is None else np.array(disturbance.force + disturbance.torque)
    window = np.zeros(2, np.int64) if disturbance is None else disturbance.window(rate)
    law = (*controller.law, plant.kernel_array)
    arrays = (d.qpos, d.qvel, d.ctrl, d.qfrc_actuator, d.qacc, d.xfrc_applied)
    bad_qacc = d.warning[mujoco.mjtWarning.mjWARN_BADQACC]
    bar, step = _progress(steps, progress, plant.name), mujoco.mj_step
    tick, P = _tick, controller.model.kernel_array
    tick(P, *law, 0, ref, x_ref, wrench, window, rec, *arrays, max_speed)           # load the kernels untimed
    d.xfrc_applied[:] = 0.0
    start = time.perf_counter()
    for k in range(steps):
        status = tick(P, *law, k, ref, x_ref, wrench, window, rec, *arrays, max_speed)
        if status:
            _fail(plant, status, t[k], d, max_speed)
        step(m, d)
        if bad_qacc.number:
            _diverged(plant, t[k] + 1.0 / rate, d.qvel, max_speed)
        if bar is not None and k % 100 == 99:
            bar.update(100)
    status = tick(P, *law, steps, ref, x_ref, wrench, window, rec, *arrays, max_speed)   # the last step's record
    wall = time.perf_counter() - start
    if status:
        _fail(plant, status, t[-1] + 1.0 / rate, d, max_speed)
    if bar is not None:
        bar.close()
    return Rollout(t, rec[0], rec[1], q_ref, qd_ref, qdd_ref, rec[2], rec[3], float(rate), wall, task_ref=task_ref,
                   disturbance=disturbance, plant=plant, controller=controller, mj_model=m)


@njit(cache=True)
def _tick(P, law, gains, task_gains, posture, saturate, P_plant, k, ref, x_ref, wrench, window, rec, qpos, qvel,
          ctrl, qfrc_actuator, qacc, xfrc_applied, max_speed) -> int:
    """One control tick k on MuJoCo's arrays: record the applied τ and q̈ of step k − 1, check the state it reached
    (finite, |q̇| < max_speed), record (q, q̇)_k, then ctrl = the controller's τ_k clipped at the plant's drive bounds,
    and the disturbance's wrench on the last body (moved to its COM) inside its window. At k = steps only the record
    and the check. → 0, DIVERGED, BAD_TORQUE or SINGULAR_TASK (ctrl then holds the torque, for the message)."""
    n = qpos.shape[0]
    if k > 0:
        rec[2, k - 1], rec[3, k - 1] = qfrc_actuator, qacc
        for i in range(n):
            if not abs(qvel[i]) < max_speed:
                return DIVERGED
    if k == rec.shape[1]:
        return 0
    rec[0, k], rec[1, k] = qpos, qvel
    x = x_ref[min(k, x_ref.shape[0] - 1)]
    status = controller_law(law, P, rec[0, k], rec[1, k], ref[0, k], ref[1, k], ref[2, k], x, gains, task_gains,
                            posture, saturate, ctrl)
    if status:
        return SINGULAR_TASK if status == 3 and law >= 2 else BAD_TORQUE
    clip_to_drives(P_plant, qvel, ctrl)
    if window[0] <= k < window[1]:
        _apply_wrench(P_plant, rec[0, k], wrench, xfrc_applied[n + 1])
    elif k == window[1]:
        xfrc_applied[n + 1, :] = 0.0
    return 0


@njit(cache=True)
def _apply_wrench(P: np.ndarray, q: np.ndarray, wrench: np.ndarray, out: np.ndarray) -> None:
    """out (6,) = the xfrc_applied row of the last body: the force f and the moment m + (p_tool − c) × f at its COM c,
    for the wrench [f; m] (world axes) at the tool point, from our kinematics of the plant at q."""
    n = q.shape[0]
    poses = np.empty((n + 2, 4, 4))
    link_frames(P, q, poses)
    d = np.empty(3)
    for r in range(3):
        c = poses[n, r, 3] + poses[n, r, 0] * P[n, K_COM] + poses[n, r, 1] * P[n, K_COM + 1] \
            + poses[n, r, 2] * P[n, K_COM + 2]
        d[r] = poses[n + 1, r, 3] - c
    f0, f1, f2 = wrench[0], wrench[1], wrench[2]
    out[0], out[1], out[2] = f0, f1, f2
    out[3] = wrench[3] + d[1] * f2 - d[2] * f1
    out[4] = wrench[4] + d[2] * f0 - d[0] * f2
    out[5] = wrench[5] + d[0] * f1 - d[1] * f0


def _fail(plant: RobotModel, status: int, t: float, d: mujoco.MjData, max_speed: float) -> None:
    if status == DIVERGED:
        _diverged(plant, t, d.qvel, max_speed)
    if status == SINGULAR_TASK:
        raise RolloutError(f"{plant.name}: the task-space controller met a singular Jacobian at t = {t:.4g} s "
                           f"(J M⁻¹ Jᵀ not positive definite): the arm is at a singularity")
    j = int(np.argmax(~np.isfinite(d.ctrl)))          # MuJoCo would zero a non-finite ctrl with only a warning
    raise RolloutError(f"{plant.name}: the controller gave a non-finite torque at t = {t:.4g} s "
                       f"on joint {plant.joints[j].name!r}")


def _progress(steps: int, enabled: bool, name: str):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=steps, desc=f"{name} rollout", unit="step", unit_scale=True, mininterval=0.5, leave=False)


def _check_reference(plant: RobotModel, q_ref: np.ndarray) -> None:
    lo, hi = plant.q_min, plant.q_max
    bad = (q_ref < lo - 1e-9) | (q_ref > hi + 1e-9)
    if np.any(bad):
        k, j = np.argwhere(bad)[0]
        raise ValueError(f"the reference leaves joint {plant.joints[j].name!r}'s range [{lo[j]:g}, {hi[j]:g}] "
                         f"at sample {k} (q = {q_ref[k, j]:.4g})")


def _diverged(plant: RobotModel, t: float, qvel: np.ndarray, max_speed: float) -> None:
    bad = ~np.isfinite(qvel) | (np.abs(qvel) >= max_speed)
    j = int(np.argmax(bad)) if np.any(bad) else int(np.argmax(np.abs(qvel)))
    what = "is not finite" if not np.isfinite(qvel[j]) else f"reached {qvel[j]:.4g} (limit {max_speed:g})"
    raise RolloutError(f"{plant.name}: the state diverged at t = {t:.4g} s: joint {plant.joints[j].name!r} speed {what}")
