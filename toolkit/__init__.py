"""A simulation-validated manipulator toolkit: DH tables → models, kinematics, dynamics, cross-checks.

``import toolkit as tk``; ``dir(tk)`` lists the public API. The core math (numpy and numba) imports at once;
what needs a heavy library (yourdfpy for URDF text, MuJoCo for simulation) loads on first use, so that
``import toolkit`` stays light and has no side effects.

>>> import toolkit as tk
>>> model = tk.load_model("planar2r")                  # links of 0.5 m and 0.4 m, base 1 m up
>>> tk.forward_kinematics(model, [0.0, 0.0])[:3, 3].round(3).tolist()
[0.9, 0.0, 1.0]
"""

import importlib as _importlib
import typing as _typing

from . import dh, dynamics, ik, inertia, kinematics, singularity, spatial, trajectory
from .dynamics import (coriolis_matrix, forward_dynamics, gravity_torques, inverse_dynamics, lagrange_terms,
                       lagrange_torques, mass_matrix, with_payload)
from .ik import IKResult, analytic_ik, analytic_ik_report, solve_ik
from .io import from_dh, load_model
from .kinematics import analytic_jacobian, dh_frames, forward_kinematics, jacobian, jacobian_dot, link_poses
from .model import Joint, Link, ModelError, RobotModel, random_configurations, robot_names
from .provenance import __version__
from .singularity import manipulability, singularities
from .urdf_import import load_example_robot, load_urdf

if _typing.TYPE_CHECKING:
    from . import crosscheck, export, scenario, sim, sweep, testing
    from .export.mjcf import to_mjcf
    from .export.urdf import to_urdf
    from .scenario import Scenario, SavedRun, load_run, load_scenario, run_scenario, simulate
    from .sim.rollout import Rollout
    from .sim.render import render

#: Names that load their module on first use: name → module (heavy imports: yourdfpy, MuJoCo, Pinocchio).
_LAZY = {
    "to_urdf": "toolkit.export.urdf",
    "to_mjcf": "toolkit.export.mjcf",
    "simulate": "toolkit.scenario",
    "load_run": "toolkit.scenario",
    "run_scenario": "toolkit.scenario",
    "load_scenario": "toolkit.scenario",
    "Scenario": "toolkit.scenario",
    "SavedRun": "toolkit.scenario",
    "Rollout": "toolkit.sim.rollout",
    "render": "toolkit.sim.render",
}
#: ``sweep`` is a module and a call at once: ``tk.sweep(file, jobs=…, ray=…, out=…)`` runs a sweep
#: (`toolkit.sweep.run_sweep`; the module is callable).
_LAZY_MODULES = ("export", "crosscheck", "sim", "scenario", "sweep", "testing")

__all__ = [
    "__version__",
    # models
    "load_model", "from_dh", "load_example_robot", "load_urdf", "robot_names", "RobotModel", "Joint", "Link", "ModelError",
    "random_configurations",
    # kinematics, singularities, inverse kinematics
    "forward_kinematics", "link_poses", "dh_frames", "jacobian", "jacobian_dot", "analytic_jacobian",
    "singularities", "manipulability", "analytic_ik", "analytic_ik_report", "solve_ik", "IKResult",
    # dynamics
    "inverse_dynamics", "mass_matrix", "gravity_torques", "coriolis_matrix", "forward_dynamics", "lagrange_terms",
    "lagrange_torques", "with_payload",
    # exports, simulation, runs (loaded on first use: `_LAZY`)
    "to_urdf", "to_mjcf", "simulate", "load_run", "run_scenario", "load_scenario", "Scenario", "SavedRun", "Rollout",
    "render",
    # sweeps: tk.sweep(file, jobs=…, ray=…, out=…) (a callable module, loaded on first use)
    "sweep",
    # modules (the last five loaded on first use: `_LAZY_MODULES`, as ``sweep`` above)
    "spatial", "dh", "inertia", "kinematics", "singularity", "ik", "trajectory", "dynamics",
    "export", "crosscheck", "sim", "scenario", "testing",
]


def __getattr__(name: str) -> object:
    if name in _LAZY:
        return getattr(_importlib.import_module(_LAZY[name]), name)
    if name in _LAZY_MODULES:
        return _importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module 'toolkit' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
