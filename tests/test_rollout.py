"""The closed loop against hand-derived behaviour: error dynamics, holding still, saturation, divergence.

With an exact model, computed torque makes every joint's error obey ë + K_d ė + K_p e = 0; critically
damped (K_p = ω², K_d = 2ω) from e(0) = e0, ė(0) = 0 the closed form is e(t) = e0 (1 + ωt) e^{−ωt}
(any linear-ODE text). The plant is MuJoCo (real, from our MJCF); the controller is ours.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import toolkit as tk
from conftest import load_quiet
from toolkit.sim import RolloutError, computed_torque, pd_gravity
from toolkit.sim.metrics import relative_gap
from toolkit.sim.rollout import plant_model, rollout

Q0_UR5 = np.array([0.0, -1.5, 1.5, -1.5, -1.5, 0.0])


def test_computed_torque_error_decays_as_the_critically_damped_closed_form():
    model = load_quiet("ur5")
    w = 20.0
    hold = tk.trajectory.quintic(Q0_UR5, Q0_UR5, 0.4)             # stand still at Q0
    e0 = np.array([0.02, -0.02, 0.01, 0.02, -0.01, 0.01])
    run = rollout(model, computed_torque(model, natural_frequency=w), hold, q_offset=-e0)   # q = Q0 − e0
    want = e0 * ((1 + w * run.t) * np.exp(-w * run.t))[:, None]
    # semi-implicit Euler at h = 1 ms (ωh = 0.02) stays within 1.5 % of e0 (measured 0.6 %; PD + gravity: 80 %)
    np.testing.assert_allclose(run.error, want, atol=0.015 * np.max(np.abs(e0)))
    assert np.max(np.abs(run.error[-1])) < 0.01 * np.max(np.abs(e0))     # (1 + 8) e^{−8} ≈ 0.3 % left


def test_pd_gravity_holds_the_arm_still_with_our_gravity_torques():
    model = load_quiet("panda")
    q0 = np.array([0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8])
    run = rollout(model, pd_gravity(model, kp=0.0, kd=0.0), tk.trajectory.cubic(q0, q0, 0.5))
    # with zero gains only g(q) acts: any difference between our g and MuJoCo's would make the arm drift
    assert np.max(np.abs(run.error)) < 1e-9
    np.testing.assert_allclose(run.tau[0], tk.gravity_torques(model, q0), rtol=1e-12)


def test_rollout_records_consistent_inverse_dynamics_samples():
    model = load_quiet("ur5")
    traj = tk.trajectory.quintic(Q0_UR5, Q0_UR5 + 0.3, 0.3)
    m = plant_model(model)
    run = rollout(model, computed_torque(model), traj, mj_model=m)
    assert run.q.shape == run.tau.shape == run.qacc.shape == (300, 6) and run.t[1] == pytest.approx(1e-3)
    assert relative_gap(*run.inverse_dynamics_torques) <= 1e-8   # ours on the MJCF's inertials vs mj_inverse
    # the recorded (q, q̇, q̈) need exactly the applied τ (no passive terms in this model)
    np.testing.assert_allclose(tk.inverse_dynamics(model, run.q, run.qd, run.qacc), run.tau, atol=1e-9)
    assert run.realtime_factor > 0
    with pytest.raises(ValueError, match="read-only"):
        run.q[0, 0] = 1.0


def test_a_damped_plant_integrates_the_recorded_acceleration():
    # Euler's implicit damping (MuJoCo's default) would step with another q̈ than d.qacc records: the samples
    # would still agree with mj_inverse while computed torque tracked ~0.1 rad off (measured 0.14 rad, 1.3e-4 without)
    model = load_quiet("ur5")
    model = model.replace(joints=tuple(dataclasses.replace(j, damping=2.0) for j in model.joints))
    m = plant_model(model)
    run = rollout(model, computed_torque(model), tk.trajectory.quintic(Q0_UR5, Q0_UR5 + 0.5, 1.0), mj_model=m)
    assert np.max(np.abs(run.error)) <= 1e-3
    assert relative_gap(*run.inverse_dynamics_torques) <= 1e-8   # ours on the MJCF's inertials vs mj_inverse
    # the recorded samples need the applied τ including the damping term damping·q̇ (RNEA adds it)
    np.testing.assert_allclose(tk.inverse_dynamics(model, run.q, run.qd, run.qacc), run.tau, atol=1e-9)


def test_torques_saturate_at_the_effort_limits():
    model = load_quiet("ur5")
    ctl = computed_torque(model, natural_frequency=200.0)
    tau = ctl.torque(Q0_UR5, np.zeros(6), Q0_UR5 + 1.0, np.zeros(6), np.zeros(6))
    limits = np.array([j.tau_max for j in model.joints])
    assert np.all(np.abs(tau) <= limits) and np.any(np.abs(tau) == limits)
    free = computed_torque(model, natural_frequency=200.0, saturate=False)
    assert np.any(np.abs(free.torque(Q0_UR5, np.zeros(6), Q0_UR5 + 1.0, np.zeros(6), np.zeros(6))) > limits)


def test_divergence_stops_with_the_time_and_the_joint():
    model = load_quiet("ur5")
    # K_d·h far beyond the wrist's tiny inertia: explicit integration blows up within a few steps
    unstable = pd_gravity(model, kp=0.0, kd=[0, 0, 0, 0, 0, 5.0], saturate=False)
    with pytest.raises(RolloutError, match=r"diverged at t = 0\.0\d+ s: joint 'wrist_3_joint' speed"):
        rollout(model, unstable, tk.trajectory.quintic(Q0_UR5, Q0_UR5 + 0.2, 0.5))
    overflow = pd_gravity(model, kp=[1.7e308, 0, 0, 0, 0, 0], kd=0.0, saturate=False)     # 2 rad × 1.7e308 = inf
    with np.errstate(over="ignore"), pytest.raises(RolloutError, match=r"non-finite torque at t = 0 s on joint 'shoulder_pan_joint'"):
        rollout(model, overflow, tk.trajectory.quintic(Q0_UR5, Q0_UR5, 0.1), q_offset=[-2.0, 0, 0, 0, 0, 0])


def test_bad_rollout_input_is_a_clear_error():
    model = load_quiet("ur5")
    with pytest.raises(ValueError, match=r"leaves joint 'elbow_joint'.s range"):
        rollout(model, computed_torque(model), tk.trajectory.quintic(Q0_UR5, Q0_UR5 + [0, 0, 9, 0, 0, 0], 0.2))
    with pytest.raises(ValueError, match=r"must agree"):
        rollout(model, computed_torque(model), tk.trajectory.quintic(np.zeros(5), np.ones(5), 0.2))
    with pytest.raises(ValueError, match=r"kp must be a number ≥ 0 or 6 of them for ur5"):
        pd_gravity(model, kp=[1.0, 2.0], kd=1.0)
    with pytest.raises(ValueError, match=r"rate must be a number > 0 Hz"):
        plant_model(model, rate=0.0)
    with pytest.raises(ValueError, match=r"timestep 0.002 s must be the control period 1/1000 s"):
        rollout(model, computed_torque(model), tk.trajectory.quintic(Q0_UR5, Q0_UR5, 0.1), mj_model=plant_model(model, 500.0))
