"""The numbers of a run: `run_metrics` is what ``Rollout.metrics()`` returns and metrics.json holds.

Per-joint lists are in joint order (rad or m, N·m or N). ``torque_agreement_mj_inverse`` = max over the run of
‖τ_ours − τ_mj‖ / max(1, ‖τ_mj‖): our Newton-Euler inverse dynamics of the plant against MuJoCo's `mj_inverse` on
the recorded (q, q̇, q̈), with the inertials the MJCF holds; where the export had to change some
(``mjcf_approximations``), ``torque_agreement_mj_inverse_published`` gives the agreement with the published
numbers too (it measures the approximation, not the dynamics). Where the plant has Coulomb friction, MuJoCo's is a
constraint that equals τ_c·sign(q̇) only while a joint slides: the agreement is taken over the samples where every
joint slides in MuJoCo (`toolkit.crosscheck.checks_dynamics.sliding`'s rule: its friction force is −τ_c·sign(q̇)),
and ``torque_agreement_samples`` says what fraction that is.

The tool: ``max_position_error`` (m) and ``max_orientation_error`` (rad, the angle of R_refᵀ R) of the plant's tool
against the run's tool reference: the pose path a task-space controller tracked (``Rollout.task_ref``), else the
tool path of the joint reference, FK(q_ref). ``disturbance`` (with one): the wrench, its window, the tool's
deflection from the reference at the window's last sample (``deflection_end``, m, world axes) and the largest during
and after it (``max_deflection``). ``null_space_posture_error`` (operational space and resolved rate with a
posture): max over the run of ‖N (q_posture − q)‖, N = I − J̄ J the dynamically consistent null-space projector:
the part of the posture error the null space could still correct (0 when the posture is held). ``saturated_fraction``:
the samples where some joint's torque sits at its drive's bound (``tau_max`` or the torque–speed line).
``provenance`` says where the numbers come from (`toolkit.provenance.environment` and the model's SHA-256,
`model_sha256`).
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from ..dynamics import inverse_dynamics
from ..export.mjcf import as_exported, mjcf_approximations, to_mjcf
from ..kinematics import forward_kinematics, jacobian
from ..model import RobotModel
from ..provenance import environment
from ..spatial import pose_errors
from .limits import drive_bounds, reference_violations, run_violations
from .task_space import reference_poses

if TYPE_CHECKING:
    from .rollout import Rollout


def model_sha256(model: RobotModel) -> tuple[str, str]:
    """(SHA-256 hex digest, what was hashed): the bytes of the file the model was loaded from (its .toml or .urdf),
    or, for a model built in Python (no file), the text of its MJCF export (`to_mjcf`)."""
    if model.path is not None and Path(model.path).is_file():
        return hashlib.sha256(Path(model.path).read_bytes()).hexdigest(), str(Path(model.path).resolve())
    return hashlib.sha256(to_mjcf(model).encode()).hexdigest(), "its MJCF export (built in Python, no file)"


def inverse_dynamics_pair(run: Rollout) -> tuple[np.ndarray, np.ndarray]:
    """(ours, MuJoCo's) inverse-dynamics torques (m, n) on each recorded (q, q̇, q̈) of `run`: our Newton-Euler on the
    plant with the inertials its MJCF holds (`as_exported`), and ``qfrc_inverse`` of `mj_inverse` on the plant's MJCF
    (the model the loop stepped, when the run carries it)."""
    from .rollout import plant_model

    plant = plant_of(run)
    m = run.mj_model if run.mj_model is not None else plant_model(plant, run.rate)
    d = mujoco.MjData(m)
    theirs, friction = np.empty_like(run.q), np.empty_like(run.q)
    for k in range(run.t.size):
        d.qpos[:], d.qvel[:], d.qacc[:] = run.q[k], run.qd[k], run.qacc[k]
        mujoco.mj_inverse(m, d)
        theirs[k], friction[k] = d.qfrc_inverse, d.qfrc_constraint
    sliding = np.all(np.abs(friction + plant.coulomb_friction * np.sign(run.qd))
                     <= 1e-12 * np.maximum(1.0, plant.coulomb_friction), axis=1)
    return inverse_dynamics(as_exported(plant), run.q, run.qd, run.qacc), np.where(sliding[:, None], theirs, np.nan)


def plant_of(run: Rollout) -> RobotModel:
    """The plant model `run` carries; ValueError when it carries none (a loaded run whose robot could not be found)."""
    if run.plant is None:
        raise ValueError("this Rollout carries no plant model (give it to load_run(folder, model=...)), "
                         "so what needs the robot cannot be computed")
    return run.plant


def relative_gap(ours: np.ndarray, theirs: np.ndarray) -> float:
    """max_k ‖ours_k − theirs_k‖ / max(1, ‖theirs_k‖) over the rows (m, n) where theirs is defined (not NaN)."""
    rows = ~np.isnan(theirs).any(axis=1)
    ours, theirs = ours[rows], theirs[rows]
    return float(np.max(np.linalg.norm(ours - theirs, axis=1) / np.maximum(1.0, np.linalg.norm(theirs, axis=1))))


def tool_error_series(run: Rollout) -> tuple[np.ndarray, np.ndarray]:
    """`toolkit.spatial.pose_errors` of the plant's tool against the run's tool reference (the module docstring) at
    every sample: (p_ref − p (m, 3), world axes, m; log(R_toolᵀ R_ref) (m, 3), tool axes, rad)."""
    plant = plant_of(run)
    T_ref = reference_poses(run.task_ref) if run.task_ref is not None else forward_kinematics(plant, run.q_ref)
    return pose_errors(forward_kinematics(plant, run.q), T_ref)


def tool_errors(run: Rollout) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(position errors (m,) m, orientation errors (m,) rad (the angle), position deflections p − p_ref (m, 3) world)
    of the plant's tool against the run's tool reference (`tool_error_series`)."""
    position, rotation = tool_error_series(run)
    return np.linalg.norm(position, axis=1), np.linalg.norm(rotation, axis=1), -position


def _disturbance(run: Rollout, deflection: np.ndarray) -> dict[str, Any]:
    """metrics.json's ``disturbance`` entry (the module docstring)."""
    w = run.disturbance
    k0, k1 = (int(min(k, run.t.size)) for k in w.window(run.rate))
    if k1 <= k0:
        return {"force": list(w.force), "torque": list(w.torque), "start": w.start, "duration": w.duration,
                "note": "the window lies outside the run"}
    return {"force": list(w.force), "torque": list(w.torque), "start": w.start, "duration": w.duration,
            "deflection_end": deflection[k1 - 1].tolist(), "deflection_end_norm": float(np.linalg.norm(deflection[k1 - 1])),
            "max_deflection": float(np.max(np.linalg.norm(deflection[k0:], axis=1)))}


def null_space_posture_error(plant: RobotModel, q: np.ndarray, posture: np.ndarray) -> float:
    """max_k ‖N_k (posture − q_k)‖, N = I − J̄ J with J̄ = M⁻¹ Jᵀ (J M⁻¹ Jᵀ)⁻¹ on `plant`, over the rows of q (m, n)."""
    from ..dynamics import mass_matrix

    M, J = mass_matrix(plant, q), jacobian(plant, q)
    Minv_JT = np.linalg.solve(M, np.swapaxes(J, 1, 2))
    J_bar = Minv_JT @ np.linalg.inv(J @ Minv_JT)
    N = np.eye(plant.n) - J_bar @ J
    return float(np.max(np.linalg.norm(np.einsum("kij,kj->ki", N, posture - q), axis=1)))


def run_metrics(run: Rollout) -> dict[str, Any]:
    """metrics.json of `run` (which must carry its ``plant``), without the report's ``files``.

    ``run.context`` gives the descriptive entries (``scenario``, ``model_mismatch``, ``mismatch``, ``trajectory``,
    ``controller_model``); ``limit_violations`` lists the reference's speeds and planned torques beyond the
    plant's limits (`limits.reference_violations`) and the run's speeds beyond ``qd_max``.
    """
    plant = plant_of(run)
    ctx = dict(run.context)
    err = run.error
    tool_err = np.linalg.norm(forward_kinematics(plant, run.q)[:, :3, 3] - forward_kinematics(plant, run.q_ref)[:, :3, 3],
                              axis=1)
    position_error, orientation_error, deflection = tool_errors(run)
    lo, hi = drive_bounds(plant, run.qd)
    at_bound = (run.tau >= hi - 1e-9 * np.maximum(1.0, np.abs(hi))) | (run.tau <= lo + 1e-9 * np.maximum(1.0, np.abs(lo)))
    controller = run.controller
    extra: dict[str, Any] = {}
    if run.disturbance is not None:
        extra["disturbance"] = _disturbance(run, deflection)
    posture_gain = {"operational_space": "kp", "resolved_rate": "kd"}.get(getattr(controller, "kind", None))
    if posture_gain and getattr(controller, posture_gain).any():
        extra["null_space_posture_error"] = null_space_posture_error(plant, run.q, controller.posture)
    approximations = mjcf_approximations(plant)
    tau_ours, tau_mj = run.inverse_dynamics_torques
    if plant.coulomb_friction.any():
        extra["torque_agreement_samples"] = float(np.mean(~np.isnan(tau_mj).any(axis=1)))
    violations = (reference_violations(plant, run.t, run.q_ref, run.qd_ref, run.qdd_ref)
                  + run_violations(plant, run.t, run.qd))
    sha, hashed = model_sha256(plant)
    return {
        "scenario": ctx.get("scenario"),
        "robot": plant.name,
        "controller": run.controller.kind if run.controller is not None else ctx.get("controller"),
        "model_mismatch": bool(ctx.get("model_mismatch", False)),
        "mismatch": dict(ctx.get("mismatch", {})),
        "trajectory": ctx.get("trajectory"),
        "joints": [j.name for j in plant.joints],
        "rate": run.rate,
        "simulated_time": float(run.t.size / run.rate),
        "max_tracking_error": float(np.max(np.abs(err))),
        "rms_tracking_error": np.sqrt(np.mean(err**2, axis=0)).tolist(),
        "max_tool_position_error": float(np.max(tool_err)),
        "max_position_error": float(np.max(position_error)),
        "max_orientation_error": float(np.max(orientation_error)),
        "tool_reference": "the task-space pose path" if run.task_ref is not None else "FK(q_ref)",
        "max_torque": np.max(np.abs(run.tau), axis=0).tolist(),
        "saturated_fraction": float(np.mean(np.any(at_bound, axis=1))),
        "limit_violations": [v.as_dict() for v in violations],
        "torque_agreement_mj_inverse": relative_gap(tau_ours, tau_mj),
        "realtime_factor": run.realtime_factor,
        "mjcf_approximations": approximations,
        "controller_model": ctx.get("controller_model", "as published"),
        **({"torque_agreement_mj_inverse_published":
            relative_gap(inverse_dynamics(plant, run.q, run.qd, run.qacc), tau_mj)} if approximations else {}),
        **extra,
        "provenance": {**environment(), "model_sha256": sha, "model_hashed": hashed},
    }

