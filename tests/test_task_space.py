"""Task-space controllers (toolkit/sim/task_space.py) in the MuJoCo closed loop, and Λ against Pinocchio.

The bounds come from the issue: panda's operational-space control tracks a 0.3 m line to ≤ 1 mm and ≤ 1 mrad with
its null-space posture held; Λ = (J M⁻¹ Jᵀ)⁻¹ equals Pinocchio's to 1e-9 relative; ur5's impedance under a constant
10 N at the tool for 1 s deflects by K⁻¹F within 5 %, measured in the rollout; a reference beyond the torque–speed
line warns before the run and the run reports saturation.
"""

from __future__ import annotations

import dataclasses
import warnings

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import toolkit as tk
from toolkit import scenario as sc
from toolkit.crosscheck import load_engines
from toolkit.dynamics import operational_space_terms
from toolkit.sim.limits import LimitError, LimitWarning
from toolkit.sim.metrics import null_space_posture_error
from toolkit.sim.rollout import Disturbance, _apply_wrench, plant_model, rollout
from toolkit.sim.task_space import X_WIDTH, JointPath, PoseLine, impedance, operational_space, reference_poses

from conftest import load_quiet


def _run(name: str, **changes) -> dict:
    scenario = sc.load_scenario(sc.find_scenario(name))
    if changes:
        scenario = dataclasses.replace(scenario, **changes)
    return sc.run_scenario(scenario, _run.out, video=False, plots=False, overwrite=True)[1]


@pytest.fixture(autouse=True)
def _out(tmp_path):
    _run.out = tmp_path


def test_lambda_agrees_with_pinocchio_crba_and_frame_jacobian(rng):
    """Λ = (J M⁻¹ Jᵀ)⁻¹ from our dynamics against Pinocchio's crba (armature set on its model, so puma560's drive is
    in both) and getFrameJacobian of the tool, LOCAL_WORLD_ALIGNED: 1e-9 relative where J M⁻¹ Jᵀ is well conditioned."""
    for name in ("panda", "ur5", "puma560"):
        model = load_quiet(name)
        engine = load_engines(model).pinocchio
        engine.model.armature = engine.velocity(model.armature)
        tool, compared = engine.frame_ids[-1], 0
        for q in tk.random_configurations(model, 100, rng):
            x = engine.configuration(q)
            M = pin.crba(engine.model, engine.data, x)
            M = np.triu(M) + np.triu(M, 1).T
            pin.computeJointJacobians(engine.model, engine.data, x)
            pin.updateFramePlacements(engine.model, engine.data)
            J = pin.getFrameJacobian(engine.model, engine.data, tool, pin.LOCAL_WORLD_ALIGNED)[:, engine.idx_v]
            A = J @ np.linalg.solve(engine.ours_v(M), J.T)
            if np.linalg.cond(A) > 1e6:
                continue
            ours = operational_space_terms(model, q, np.zeros(model.n)).Lambda
            assert np.linalg.norm(ours - np.linalg.inv(A)) <= 1e-9 * np.linalg.norm(ours), name
            compared += 1
        assert compared >= 50, name


def test_operational_space_law_is_khatibs_formula(rng):
    """The compiled law's τ equals Jᵀ (Λ a* + μ + p) + Nᵀ τ₀ + (the drive's damping and friction) built from
    `operational_space_terms` in numpy, with a* = a_d + K_d ė + K_p e − … and τ₀ = M q̈₀ + b (panda, 7 joints)."""
    model = load_quiet("panda")
    q0 = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8])
    ctrl = operational_space(model, natural_frequency=25.0, posture=q0, posture_frequency=4.0, saturate=False)
    for _ in range(5):
        q, qd = q0 + rng.normal(0, 0.2, 7), rng.normal(0, 0.5, 7)
        x = JointPath(model, tk.trajectory.quintic(q0, q0 + 0.3, 2.0)).rows(np.array([rng.uniform(0, 2)]))[0]
        T, J = tk.forward_kinematics(model, q), tk.jacobian(model, q)
        Rd = x[3:12].reshape(3, 3)
        e = np.concatenate([x[:3] - T[:3, 3], tk.spatial.matrix_to_rotation_vector(Rd @ T[:3, :3].T)])
        kp, kd = ctrl.task_gains
        a_star = x[18:24] + kd * (x[12:18] - J @ qd) + kp * e
        terms = operational_space_terms(model, q, qd)
        M = tk.mass_matrix(model, q)
        b = tk.inverse_dynamics(model, q, qd, np.zeros(7))
        q0dd = ctrl.kp * (q0 - q) - ctrl.kd * qd
        drive = b - tk.inverse_dynamics(model, q, qd, np.zeros(7), damping=False, friction=False)
        expected = J.T @ (terms.Lambda @ a_star + terms.mu + terms.p) + terms.N.T @ (M @ q0dd + b) \
            + (np.eye(7) - terms.N.T) @ drive
        got = ctrl.torque(q, qd, q, qd, qd, x)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9 * np.abs(expected).max())


def test_panda_osc_tracks_the_line_with_its_posture_held():
    metrics = _run("panda_osc_line")
    scenario = sc.load_scenario(sc.find_scenario("panda_osc_line"))
    assert np.linalg.norm(scenario.trajectory["delta_xyz"]) == pytest.approx(0.3)
    assert metrics["tool_reference"] == "the task-space pose path"
    assert metrics["max_position_error"] <= 1e-3 and metrics["max_orientation_error"] <= 1e-3
    # the posture held: the arm starts 0.1 rad off its posture along the self-motion (J's null space at q_start);
    # with the posture task the null space returns to it while the tool follows the line, without it it stays off
    model = load_quiet("panda")
    q0 = np.array(scenario.trajectory["q_start"])
    traj = sc.build_trajectory(scenario, model)
    line = sc.build.build_task_reference(scenario, model)
    self_motion = np.linalg.svd(tk.jacobian(model, q0))[2][-1]
    offset = 0.1 * self_motion
    gains = dict(natural_frequency=scenario.controller["natural_frequency"],
                 posture_frequency=scenario.controller["posture_frequency"])
    held = rollout(model, operational_space(model, posture=q0, **gains), traj, task_reference=line, q_offset=offset)
    free = rollout(model, operational_space(model, **gains), traj, task_reference=line, q_offset=offset)
    start = null_space_posture_error(model, (q0 + offset)[None], q0)
    held_end, free_end = (null_space_posture_error(model, run.q[-1:], q0) for run in (held, free))
    assert held_end < 0.25 * start and free_end > 0.5 * start and free_end > 5 * held_end, (start, held_end, free_end)
    assert metrics["null_space_posture_error"] < 0.05          # from the posture itself, along the line


def test_osc_and_resolved_rate_follow_a_line_in_the_rollout():
    model = load_quiet("ur5")
    q0 = np.array([0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])
    T0 = tk.forward_kinematics(model, q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.1, 0.15, -0.05]
    line = PoseLine(T0, T1, 2.0)
    joint = tk.trajectory.cartesian_line(model, T0, T1, 2.0, q0=q0)
    for controller in (operational_space(model, natural_frequency=30.0),
                       tk.sim.task_space.resolved_rate(model, gain=20.0, velocity_gain=60.0)):
        run = rollout(model, controller, joint, task_reference=line)
        T, T_ref = tk.forward_kinematics(model, run.q), reference_poses(run.task_ref)
        assert np.max(np.linalg.norm(T[:, :3, 3] - T_ref[:, :3, 3], axis=1)) < 1e-4, controller.kind
        np.testing.assert_allclose(T_ref[-1], T1, atol=1e-12)


def test_ur5_impedance_deflects_by_the_inverse_stiffness():
    """10 N along world x at ur5's tool for 1 s (ur5_impedance_hold): at the window's end the tool sits at
    R K⁻¹ Rᵀ F from the held pose (K in tool axes), within 5 %, measured on the MuJoCo plant."""
    scenario = sc.load_scenario(sc.find_scenario("ur5_impedance_hold"))
    metrics = _run("ur5_impedance_hold")
    force = np.array(scenario.disturbance["force"])
    assert np.linalg.norm(force) == pytest.approx(10.0) and scenario.disturbance["duration"] == 1.0
    model = load_quiet("ur5")
    R = tk.forward_kinematics(model, np.array(scenario.trajectory["q0"]))[:3, :3]
    K = np.array(scenario.controller["stiffness"][:3])
    expected = R @ np.diag(1.0 / K) @ R.T @ force
    got = np.array(metrics["disturbance"]["deflection_end"])
    assert np.linalg.norm(got - expected) <= 0.05 * np.linalg.norm(expected)
    assert metrics["disturbance"]["max_deflection"] < 1.2 * np.linalg.norm(expected)   # about critically damped


def test_the_disturbance_acts_at_the_tool_point():
    """The xfrc_applied row the tick writes (force at the COM plus the moment moved there) gives the generalized
    force of mj_applyFT for the same wrench applied at the tool point."""
    model = load_quiet("ur5")
    m = plant_model(model)
    d = mujoco.MjData(m)
    q = np.array([0.3, -1.2, 1.4, -0.8, -1.1, 0.5])
    wrench = np.array([10.0, -4.0, 2.5, 0.3, -0.2, 0.1])
    d.qpos[:] = q
    _apply_wrench(model.kernel_array, q, wrench, d.xfrc_applied[model.n + 1])
    mujoco.mj_forward(m, d)
    ours = d.qfrc_smooth.copy()
    d.xfrc_applied[:] = 0.0
    mujoco.mj_forward(m, d)
    qfrc = np.zeros(m.nv)
    mujoco.mj_applyFT(m, d, wrench[:3], wrench[3:], tk.forward_kinematics(model, q)[:3, 3], model.n + 1, qfrc)
    np.testing.assert_allclose(ours - d.qfrc_smooth, qfrc, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="disturbance force must be 3 finite numbers"):
        Disturbance(force=(1.0, 2.0))


def test_a_reference_beyond_the_torque_speed_line_warns_and_saturates(tmp_path):
    """ur5 with a torque–speed line on the elbow (no-load speed 2 rad/s): a fast move asks more torque than the line
    gives at its speed: a warning before the run naming the joint, an error with strict, saturation in the metrics."""
    base = load_quiet("ur5")
    joints = list(base.joints)
    joints[2] = dataclasses.replace(joints[2], no_load_speed=2.0)
    model = base.replace(joints=tuple(joints))
    q0 = np.array([0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])
    fast = tk.trajectory.quintic(q0, q0 + np.array([0, 0, -1.2, 0, 0, 0]), 1.0)     # elbow peaks at 2.25 rad/s
    with pytest.warns(LimitWarning, match="planned torque on the torque–speed line of joint 'elbow_joint'"):
        run = tk.simulate(model, fast)
    assert run.metrics()["saturated_fraction"] > 0.05
    assert any(v["quantity"] == "planned torque on the torque–speed line" for v in run.metrics()["limit_violations"])
    with pytest.raises(LimitError, match="torque–speed line"):
        tk.simulate(model, fast, strict=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error", LimitWarning)
        tk.simulate(model, tk.trajectory.quintic(q0, q0 + np.array([0, 0, -0.3, 0, 0, 0]), 1.0))   # slow: no warning


def test_task_space_controllers_refuse_what_they_cannot_do():
    with pytest.raises(ValueError, match="needs at least 6 joints, arm5 has 5"):
        operational_space(load_quiet("arm5"))
    with pytest.raises(ValueError, match="stiffness must be a number ≥ 0 or 6 of them"):
        impedance(load_quiet("ur5"), stiffness=[1.0, 2.0], damping=1.0)
    with pytest.raises(ValueError, match=r"x_ref must have shape \(24,\)"):
        operational_space(load_quiet("ur5")).torque(np.zeros(6), np.zeros(6), 0, 0, 0, np.zeros(5))
    assert X_WIDTH == 24


@pytest.mark.parametrize("table, message", [
    ({"type": "impedance", "damping": 3.0}, r"type 'impedance' needs 'stiffness'"),
    ({"type": "impedance", "stiffness": [1.0, 2.0]}, r"'stiffness' must be a number ≥ 0 or a list of 6"),
    ({"type": "operational_space", "posture": "home"}, r"'posture' must be \"start\""),
    ({"type": "operational_space", "stiffness": 3.0}, r"keys \['stiffness'\] do not apply to type 'operational_space'"),
])
def test_bad_task_space_tables_are_clear_errors(table, message):
    with pytest.raises(ValueError, match=message):
        sc.Scenario(name="bad", robot="ur5", trajectory={"type": "quintic", "q0": 0.0, "q1": 0.1, "duration": 1.0},
                    controller=table)


def test_bad_disturbance_tables_are_clear_errors():
    traj = {"type": "quintic", "q0": 0.0, "q1": 0.1, "duration": 1.0}
    with pytest.raises(ValueError, match=r"\[disturbance\]: a disturbance needs a 'force'"):
        sc.Scenario(name="bad", robot="ur5", trajectory=traj, controller={"type": "computed_torque"},
                    disturbance={"start": 0.2})
    with pytest.raises(ValueError, match=r"\[disturbance\]: 'force' must lie in"):
        sc.Scenario(name="bad", robot="ur5", trajectory=traj, controller={"type": "computed_torque"},
                    disturbance={"force": [1e6, 0.0, 0.0]})


def test_a_task_space_report_reruns_from_its_scenario_toml(tmp_path):
    """The resolved scenario.toml of a task-space run with a disturbance runs again into the same metrics."""
    folder, first = sc.run_scenario(sc.load_scenario(sc.find_scenario("ur5_impedance_hold")), tmp_path / "a",
                                    video=False, plots=False)
    _, again = sc.run_scenario(sc.load_scenario(folder / "scenario.toml"), tmp_path / "b", video=False, plots=False)
    assert again["disturbance"] == first["disturbance"]
    assert again["max_position_error"] == first["max_position_error"]


def test_a_saved_task_space_run_keeps_the_line_it_tracked(tmp_path):
    """rollout.npz keeps task_ref: a run read back measures its tool errors against the straight line it tracked, not
    against FK(q_ref) (the IK samples joined by a spline, which leave the line between samples)."""
    folder, metrics = sc.run_scenario(sc.load_scenario(sc.find_scenario("ur5_resolved_rate_line")), tmp_path,
                                      video=False, plots=False)
    saved = tk.load_run(folder)
    assert saved.rollout.task_ref is not None and saved.rollout.task_ref.shape == (saved.rollout.t.size, 24)
    again = saved.rollout.metrics()
    for key in ("max_position_error", "max_orientation_error"):
        assert again[key] == metrics[key], key
