"""Shared fixtures: the robots of models/ and seeded random configurations."""

from __future__ import annotations

import dataclasses
import os
import re
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

# One BLAS thread: the suite's arrays are small, and on this 2-core machine OpenBLAS's threads fight pytest's own
# work (the identification tests ran 20 s with one thread, 55 s with the default). Before numpy is imported.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

os.environ.setdefault("MUJOCO_GL", "egl")    # offscreen rendering in the video tests; before MuJoCo is imported

import toolkit as tk
from toolkit.io import load_toml
from toolkit.model import MODELS_DIR, InertiaWarning, robot_names
from toolkit.urdf_import import EXAMPLE_ARMS, load_example_robot

#: Every robot with a model file under models/.
ROBOTS = robot_names()


def load_quiet(name: str) -> tk.RobotModel:
    """Load a robot of models/ without the triangle-inequality warnings its published data raise (tested elsewhere)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InertiaWarning)
        return tk.load_model(name)


def fresh_python(code: str, env: dict[str, str] | None = None) -> str:
    """What `code` prints in a new interpreter started in the checkout (nothing of the test process imported), with
    `env` as its environment (default: this one's); the interpreter must exit 0."""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                            cwd=Path(__file__).resolve().parent.parent, timeout=300)
    assert result.returncode == 0, result.stderr
    return result.stdout.strip()


def model_variant(name: str, tmp_path: Path, edits: list[tuple[str, str]]) -> tk.RobotModel:
    """The robot's model file with some lines changed (regex → replacement, each matching once), loaded from tmp_path."""
    text = (MODELS_DIR / name / f"{name}.toml").read_text()
    for pattern, repl in edits:
        text, count = re.subn(pattern, repl, text, count=1, flags=re.M)
        assert count == 1, pattern
    path = tmp_path / f"{name}_variant.toml"
    path.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InertiaWarning)
        return load_toml(path)


@pytest.fixture(params=ROBOTS)
def robot(request) -> tk.RobotModel:
    """Each robot of models/ in turn."""
    return load_quiet(request.param)


#: The example-robot-data arms that `toolkit.urdf_import.load_example_robot` imports.
IMPORTED = sorted(EXAMPLE_ARMS)


@pytest.fixture(params=IMPORTED)
def imported_arm(request) -> tk.RobotModel:
    """Each imported example-robot-data arm in turn (a URDF serial chain)."""
    return load_example_robot(request.param)


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator, so that a failure can be reproduced."""
    return np.random.default_rng(20261214)


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels() -> None:
    """Compile (or load from numba's cache) every kernel once, in this process, before any test runs.

    In a fresh checkout the first call of a kernel compiles it and the toolkit says so on stderr (one line); the
    tests that run the command line in a subprocess and read its stderr must never be the first caller. Single
    configurations, batches below and above the parallel threshold, IK one pose and a batch, the regressor, and
    every scenario shortened to 0.1 s (each controller type, a disturbance) cover every kernel.
    """
    from toolkit.dynamics.regressor import torque_regressor
    from toolkit.kinematics import PARALLEL_ROWS
    from toolkit.scenario import load_scenario, run_scenario, scenario_paths

    model = load_quiet("ur5")
    for Q in (np.zeros(model.n), tk.random_configurations(model, 3, 0), tk.random_configurations(model, PARALLEL_ROWS, 0)):
        tk.forward_kinematics(model, Q), tk.link_poses(model, Q), tk.analytic_jacobian(model, Q)
        tk.jacobian(model, Q), tk.jacobian(model, Q, "tool"), tk.jacobian(model, Q, link=2, point=[0.1, 0.0, 0.0])
        tk.jacobian_dot(model, Q, Q), tk.jacobian_dot(model, Q, Q, "tool")
        tk.inverse_dynamics(model, Q, Q, Q), tk.gravity_torques(model, Q), tk.mass_matrix(model, Q)
        tk.coriolis_matrix(model, Q, Q), tk.forward_dynamics(model, Q, Q, Q)
        torque_regressor(model, Q, Q, Q)
    targets = tk.forward_kinematics(model, tk.random_configurations(model, 64, 0))
    tk.solve_ik(model, targets[0]), tk.solve_ik(model, targets), tk.solve_ik(model, targets[0], timeout=1.0)
    with warnings.catch_warnings(), tempfile.TemporaryDirectory() as out:
        warnings.simplefilter("ignore")
        for path in scenario_paths():                  # every controller type, disturbance, task-space reference
            scenario = load_scenario(path)
            if scenario.trajectory["type"] not in ("cubic", "quintic", "cartesian_line"):
                continue                                 # the others' timing keys do not shorten to 0.1 s
            shortened = {"trajectory": {**scenario.trajectory, "duration": 0.1}}
            if scenario.disturbance:
                shortened["disturbance"] = {**scenario.disturbance, "start": 0.02, "duration": 0.05}
            run_scenario(dataclasses.replace(scenario, **shortened), out, video=False, plots=False)
