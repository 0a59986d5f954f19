"""Scenarios: a file (or a `Scenario`) names a robot, a trajectory, a controller, a rate and a model mismatch;
running one writes a report folder. `spec` reads and checks them (the format is in its docstring and in
docs/scenario-format.md), `build` makes the models, the reference and the controller, `simulate` runs a model
from Python, `report` runs a scenario into its folder and reads saved runs back (`load_run`).
"""

from .build import ScenarioModels, build_controller, build_models, build_trajectory, mismatched_models
from .report import SavedRun, load_run, run_scenario, simulate_scenario
from .simulate import check_reference, simulate
from .spec import (CONTROLLER_TYPES, MAX_RUN_SAMPLES, MAX_VIDEO_BYTES, SCENARIOS_DIR, TRAJECTORY_TYPES, Scenario,
                   check_run_size, find_scenario, load_scenario, scenario_paths)

__all__ = ["CONTROLLER_TYPES", "MAX_RUN_SAMPLES", "MAX_VIDEO_BYTES", "SCENARIOS_DIR", "TRAJECTORY_TYPES", "SavedRun",
           "Scenario", "ScenarioModels", "build_controller", "build_models", "build_trajectory", "check_reference",
           "check_run_size", "find_scenario", "load_run", "load_scenario", "mismatched_models", "run_scenario", "scenario_paths",
           "simulate", "simulate_scenario"]
