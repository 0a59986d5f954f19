"""Scenario files: a TOML file names a robot, a trajectory, a controller, a rate and a model mismatch; running one
writes a report folder ``<out>/<name>/`` with metrics.json, PNG plots and an MP4.

File format (scenarios/*.toml; SI units, radians)::

    name = "ur5_quintic"              # optional, default: the file name
    robot = "ur5"                     # a name under models/, "example-robot-data:<arm>", or a path to a .toml or
                                      # .urdf file (relative to this file's folder)
    tip = "tool0"                     # with a .urdf path: the tip link of the serial chain
    description = "…"
    rate = 1000.0                     # control rate, Hz (the plant steps at the same rate)

    [trajectory]                      # type = cubic | quintic | lspb | via_points | cartesian_line
    type = "quintic"
    q0 = […]; q1 = […]; duration = 3.0           # cubic / quintic / lspb (+ qd0, qd1, qdd0, qdd1)
    # lspb: blend_time = …, or qd_max = … and/or qdd_max = …
    # via_points: points = [[…], …], times = […]
    # cartesian_line: q_start = […] (T0 = FK(q_start), the IK seed); q_end = […] (T1 = FK(q_end)) or
    #                 delta_xyz = […] (T1 = T0 moved in the world frame); duration; samples (optional)

    [controller]                      # type = computed_torque | pd_gravity
    type = "computed_torque"
    natural_frequency = 20.0          # rad/s, K_p = ω², K_d = 2ζω (computed torque)
    damping_ratio = 1.0
    # pd_gravity: kp = […], kd = […]   (N·m/rad, N·m·s/rad; scalars or one per joint)
    saturate = true                   # clip at the effort limits

    [mismatch]                        # optional: what the plant has and the controller does not know
    payload_mass = 2.0                # kg, at the tool of the PLANT (the controller's model has none)
    payload_com = [0.0, 0.0, 0.05]    # m, tool frame
    mass_error = 0.1                  # the controller's link masses and tensors are (1 + e) × the plant's

    [outputs]
    plots = true
    video = true
    fps = 30.0
    size = [640, 480]

Every key is checked up front (known, of the right type, belonging to the table's ``type``), with the file, the
table and the key named with what was expected and what came; ``name`` (it names the report folder) passes
`toolkit.model.check_name`: no path, at most 100 characters. The checks live in `Scenario` itself, so that a
scenario built in Python (``Scenario(name=..., robot=..., trajectory={...}, controller={...})``) is checked
exactly as a file is; `load_scenario` adds only what a file has and an object has not (unknown top-level keys,
the file name as the default name).

Bounds (docs/bounds.md), checked before anything expensive: `VALUE_RANGES` (payload ≤ 1 t, ``mass_error`` ≤ 10,
``natural_frequency`` ≤ 10⁴ rad/s), ``fps`` in [1, 120] and at most the control rate;
``size`` within [16, 16] … [1280, 720] pixels (the scene's offscreen buffer); Cartesian ``samples`` at most
`toolkit.trajectory.MAX_CARTESIAN_SAMPLES`; and, once the robot's joint count is known (`check_run_size`), at least 2
and at most `MAX_RUN_SAMPLES` control samples (duration × rate), and a video of at most `MAX_VIDEO_BYTES` of frames. The plant is always the robot of the file plus any payload; the controller's model is the robot of the file
with any mass error. ``torque_agreement_mj_inverse`` compares OUR inverse dynamics of the plant model with
MuJoCo's `mj_inverse` of the plant MJCF on the recorded states.
"""


from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..io import EXAMPLE_PREFIX, read_toml
from ..model import check_name, data_dir
from ..sim import VIDEO_FPS, VIDEO_SIZE
from ..trajectory import MAX_CARTESIAN_SAMPLES

SCENARIOS_DIR = data_dir("scenarios")
TRAJECTORY_TYPES = ("cubic", "quintic", "lspb", "via_points", "cartesian_line")
CONTROLLER_TYPES = ("computed_torque", "pd_gravity", "operational_space", "impedance", "resolved_rate")
#: The task-space controllers (`toolkit.sim.task_space`): they track the tool's pose along the trajectory.
TASK_CONTROLLERS = CONTROLLER_TYPES[2:]
#: The most control samples (duration × rate) one run holds: the rollout keeps 7 (samples, n) float64 arrays
#: (8 · (7n + 1) bytes a sample, 400 MB for 7 joints) and steps ~30,000 samples a second (half a minute).
MAX_RUN_SAMPLES = 1_000_000
#: The video's frames are rendered into memory first: at most this many bytes of RGB (1 GiB).
MAX_VIDEO_BYTES = 2**30
#: Video frames per second of simulated time, and frame sizes [width, height] in pixels; the largest frame is the
#: offscreen buffer `toolkit.export.mjcf.to_scene` declares.
VIDEO_FPS_RANGE = (1.0, 120.0)
VIDEO_MIN_SIZE, VIDEO_MAX_SIZE = (16, 16), (1280, 720)
# The value kinds a key may hold (`_check_value`), per table; a key of a trajectory or controller type the
# file does not name is an error too (`_TYPE_KEYS`).
_TOP_KEYS = {"name": "string", "robot": "string", "tip": "string", "description": "string", "rate": "positive",
             "trajectory": "table", "controller": "table", "mismatch": "table", "outputs": "table",
             "disturbance": "table"}
_SECTION_KEYS = {
    "trajectory": {"type": "string", "q0": "vector", "q1": "vector", "duration": "positive", "qd0": "vector",
                   "qd1": "vector", "qdd0": "vector", "qdd1": "vector", "blend_time": "positive", "qd_max": "vector",
                   "qdd_max": "vector", "points": "matrix", "times": "list", "q_start": "list", "q_end": "list",
                   "delta_xyz": "xyz", "samples": "count"},
    "controller": {"type": "string", "natural_frequency": "positive", "damping_ratio": "number", "kp": "vector",
                   "kd": "vector", "saturate": "bool", "posture": "posture", "posture_frequency": "non-negative",
                   "stiffness": "six", "damping": "six", "gain": "six", "velocity_gain": "vector",
                   "posture_gain": "non-negative"},
    "disturbance": {"force": "xyz", "torque": "xyz", "start": "non-negative", "duration": "positive"},
    "mismatch": {"payload_mass": "non-negative", "payload_com": "xyz", "mass_error": "number"},
    "outputs": {"plots": "bool", "video": "bool", "fps": "positive", "size": "size"},
}
_TYPE_KEYS = {
    "cubic": {"q0", "q1", "duration", "qd0", "qd1"},
    "quintic": {"q0", "q1", "duration", "qd0", "qd1", "qdd0", "qdd1"},
    "lspb": {"q0", "q1", "duration", "blend_time", "qd_max", "qdd_max"},
    "via_points": {"points", "times"},
    "cartesian_line": {"q_start", "q_end", "delta_xyz", "duration", "samples"},
    "computed_torque": {"natural_frequency", "damping_ratio", "saturate"},
    "pd_gravity": {"kp", "kd", "saturate"},
    "operational_space": {"natural_frequency", "damping_ratio", "posture", "posture_frequency", "saturate"},
    "impedance": {"stiffness", "damping", "saturate"},
    "resolved_rate": {"gain", "velocity_gain", "posture", "posture_gain", "saturate"},
}
_KIND_TEXT = {
    "string": "a string", "table": "a table", "bool": "true or false",
    "number": "a number", "positive": "a number > 0", "count": "an integer ≥ 2", "list": "a list of numbers",
    "vector": "a number or a list of numbers", "matrix": "a list of lists of numbers", "xyz": "a list of 3 numbers",
    "size": "[width, height], two integers > 0", "non-negative": "a number ≥ 0",
    "six": "a number ≥ 0 or a list of 6 ([x, y, z, rx, ry, rz])",
    "posture": '"start" (the trajectory\'s first configuration) or a list of numbers (one per joint)',
}


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and bool(np.isfinite(value))


def _is_numbers(value: Any) -> bool:
    return isinstance(value, list) and len(value) > 0 and all(_is_number(v) for v in value)


def _check_value(kind: str, value: Any) -> bool:
    """True when `value` (as TOML gives it) is of `kind` (a key of `_KIND_TEXT`)."""
    checks = {
        "string": lambda v: isinstance(v, str),
        "table": lambda v: isinstance(v, dict),
        "bool": lambda v: isinstance(v, bool),
        "number": _is_number,
        "positive": lambda v: _is_number(v) and v > 0,
        "count": lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 2,
        "list": _is_numbers,
        "vector": lambda v: _is_number(v) or _is_numbers(v),
        "matrix": lambda v: isinstance(v, list) and len(v) > 0 and all(_is_numbers(row) for row in v),
        "xyz": lambda v: _is_numbers(v) and len(v) == 3,
        "size": lambda v: (isinstance(v, list) and len(v) == 2
                           and all(isinstance(x, int) and not isinstance(x, bool) and x > 0 for x in v)),
        "non-negative": lambda v: _is_number(v) and v >= 0,
        "six": lambda v: (_is_number(v) and v >= 0) or (_is_numbers(v) and len(v) == 6 and min(v) >= 0),
        "posture": lambda v: v == "start" or _is_numbers(v),
    }
    return checks[kind](value)


def _check_table(where: str, table: dict, kinds: dict[str, str]) -> None:
    """Every key known and of its kind, else ValueError naming `where`, the key, what was expected and what came."""
    extra = set(table) - set(kinds)
    if extra:
        raise ValueError(f"{where}: unknown keys {sorted(extra)}; expected some of {sorted(kinds)}")
    for key, value in table.items():
        if not _check_value(kinds[key], value):
            raise ValueError(f"{where}: {key!r} must be {_KIND_TEXT[kinds[key]]}, got {value!r}")


def _check_type_keys(where: str, table: dict, choices: tuple[str, ...]) -> None:
    """The table's ``type`` is one of `choices` and its other keys belong to that type."""
    kind = table.get("type")
    if kind not in choices:
        raise ValueError(f"{where}: type must be one of {choices}, got {kind!r}")
    extra = set(table) - _TYPE_KEYS[kind] - {"type"}
    if extra:
        raise ValueError(f"{where}: keys {sorted(extra)} do not apply to type {kind!r}; "
                         f"it takes {sorted(_TYPE_KEYS[kind])}")


@dataclass(frozen=True)
class Scenario:
    """A scenario: robot, trajectory, controller, rate, mismatch, outputs (the sections as plain tables); checked
    when built, from a file or in Python alike (see the module doc); ``path`` is the file it was read from, if any.

    >>> s = Scenario(name="demo", robot="ur5", trajectory={"type": "quintic", "q0": 0.0, "q1": 0.5, "duration": 1.0},
    ...              controller={"type": "computed_torque", "natural_frequency": "20"})
    Traceback (most recent call last):
    ...
    ValueError: scenario 'demo': [controller]: 'natural_frequency' must be a number > 0, got '20'
    """

    name: str
    robot: str
    trajectory: dict[str, Any]
    controller: dict[str, Any]
    rate: float = 1000.0
    mismatch: dict[str, Any] = field(default_factory=dict)
    outputs: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    path: Path | None = None
    tip: str | None = None
    disturbance: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        where = self.label
        top = {key: getattr(self, key) for key in _TOP_KEYS if key != "tip" or self.tip is not None}
        _check_table(where, top, _TOP_KEYS)
        check_name(self.name, f"{where}: 'name'")              # it names the report folder: never a path
        for section in _SECTION_KEYS:
            check_table(f"{where}: [{section}]", section, getattr(self, section),
                        typed=section in ("trajectory", "controller"))
            object.__setattr__(self, section, copy.deepcopy(getattr(self, section)))
        _check_static_bounds(where, self)
        object.__setattr__(self, "rate", float(self.rate))
        if self.path is not None:
            object.__setattr__(self, "path", Path(self.path))

    @property
    def label(self) -> str:
        """How errors name this scenario: its file, else ``scenario '<name>'``."""
        return str(self.path) if self.path is not None else f"scenario {self.name!r}"

    def where(self, section: str) -> str:
        """How errors name a table of this scenario: ``<file or name>: [section]``."""
        return f"{self.label}: [{section}]"

    @property
    def duration(self) -> float | None:
        """The trajectory's duration in s (the last via-point time), None when the file gives none."""
        times = self.trajectory.get("times")
        value = times[-1] if self.trajectory.get("type") == "via_points" and times else self.trajectory.get("duration")
        return None if value is None else float(value)

    @property
    def model_mismatch(self) -> bool:
        """True when the plant differs from the controller's model."""
        return bool(self.mismatch.get("payload_mass", 0.0) or self.mismatch.get("mass_error", 0.0))

    @property
    def robot_source(self) -> str:
        """What `toolkit.io.load_model` loads: a name of models/ or ``example-robot-data:<arm>`` as given, and a path
        (anything with a file suffix or a separator) resolved from the scenario file's folder, made absolute."""
        robot = self.robot
        if robot.startswith(EXAMPLE_PREFIX) or not (Path(robot).suffix or "/" in robot or "\\" in robot):
            return robot
        path = Path(robot).expanduser()
        if not path.is_absolute() and self.path is not None:
            path = self.path.parent / path
        return str(path.resolve())

    def resolved(self) -> dict[str, Any]:
        """The scenario as a TOML-ready table with every default written out and the robot's path absolute: the
        ``scenario.toml`` of a report folder, which `load_scenario` reads back into the same run."""
        controller = {"type": self.controller["type"]}
        if controller["type"] == "computed_torque":
            controller.update(natural_frequency=20.0, damping_ratio=1.0)
        controller.update({"saturate": True, **self.controller})
        outputs = {"plots": True, "video": True, "fps": VIDEO_FPS, "size": list(VIDEO_SIZE), **self.outputs}
        table = {"name": self.name, "robot": self.robot_source, "description": self.description, "rate": self.rate,
                 "trajectory": dict(self.trajectory), "controller": controller, "mismatch": dict(self.mismatch),
                 "outputs": outputs}
        if self.disturbance:
            table["disturbance"] = {"torque": [0.0, 0.0, 0.0], "force": [0.0, 0.0, 0.0], "start": 0.0,
                                    "duration": self.duration, **self.disturbance}
        if self.tip is not None:
            table["tip"] = self.tip
        return table


def load_scenario(path: str | Path) -> Scenario:
    """Read and check a scenario file; ValueError naming the file and the key on anything unexpected."""
    path = Path(path)
    data = read_toml(path, "scenario file")
    _check_table(str(path), data, _TOP_KEYS)
    for key in ("robot", "trajectory", "controller"):
        if key not in data:
            raise ValueError(f"{path}: missing {key!r}")
    if "name" not in data:
        check_name(path.stem, f"{path}: the file name (the default 'name' of the report folder)")
    return Scenario(name=data.get("name", path.stem), robot=data["robot"], trajectory=data["trajectory"],
                    controller=data["controller"], rate=data.get("rate", 1000.0), mismatch=data.get("mismatch", {}),
                    outputs=data.get("outputs", {}), description=data.get("description", ""), path=path,
                    tip=data.get("tip"), disturbance=data.get("disturbance", {}))


#: (table, key) → (lowest, highest, unit) of values that are physical nonsense beyond (docs/bounds.md): a payload
#: beyond a tonne or a gain beyond 10⁴ rad/s only make MuJoCo's solver warn and the state diverge.
VALUE_RANGES = {("mismatch", "payload_mass"): (0.0, 1e3, "kg"), ("mismatch", "payload_com"): (-10.0, 10.0, "m"),
                ("mismatch", "mass_error"): (-1.0, 10.0, ""), ("controller", "natural_frequency"): (0.0, 1e4, "rad/s"),
                ("controller", "stiffness"): (0.0, 1e7, "N/m or N·m/rad"), ("controller", "damping"): (0.0, 1e6, ""),
                ("controller", "gain"): (0.0, 1e4, "1/s"), ("controller", "velocity_gain"): (0.0, 1e4, "1/s"),
                ("controller", "posture_frequency"): (0.0, 1e4, "rad/s"), ("controller", "posture_gain"): (0.0, 1e4, "1/s"),
                ("disturbance", "force"): (-1e4, 1e4, "N"), ("disturbance", "torque"): (-1e4, 1e4, "N·m"),
                ("disturbance", "start"): (0.0, 1e5, "s"), ("disturbance", "duration"): (0.0, 1e5, "s")}


def check_table(where: str, section: str, table: Any, *, typed: bool = False) -> None:
    """The checks of one table of a scenario (``trajectory``, ``controller``, ``mismatch`` or ``outputs``), from a
    file or from Python (`toolkit.scenario.simulate`): known keys of the right kinds, with `typed` a known ``type``
    whose keys they are, the table's `VALUE_RANGES` and its own rules; ValueError naming `where` and the key."""
    if not isinstance(table, dict):
        raise ValueError(f"{where}: must be a table, got {table!r}")
    _check_table(where, table, _SECTION_KEYS[section])
    if typed:
        _check_type_keys(where, table, TRAJECTORY_TYPES if section == "trajectory" else CONTROLLER_TYPES)
    if section == "trajectory" and table["type"] == "cartesian_line" and ("q_end" in table) == ("delta_xyz" in table):
        raise ValueError(f"{where}: type 'cartesian_line' needs one of 'q_end', 'delta_xyz'")
    if section == "controller" and table.get("type") == "impedance" and "stiffness" not in table:
        raise ValueError(f"{where}: type 'impedance' needs 'stiffness' (and takes 'damping')")
    if section == "disturbance" and table and not ("force" in table or "torque" in table):
        raise ValueError(f"{where}: a disturbance needs a 'force' (N) or a 'torque' (N·m), world axes, at the tool")
    if section == "mismatch":
        if "payload_com" in table and "payload_mass" not in table:
            raise ValueError(f"{where}: 'payload_com' needs a 'payload_mass' (the payload it places)")
        if not table.get("mass_error", 0.0) > -1:
            raise ValueError(f"{where}: 'mass_error' must be > −1, got {table['mass_error']!r}")
    for (name, key), (lo, hi, unit) in VALUE_RANGES.items():
        value = table.get(key) if name == section else None
        if value is not None and not all(lo <= v <= hi for v in np.atleast_1d(value)):
            raise ValueError(f"{where}: {key!r} must lie in [{lo:g}, {hi:g}]{' ' + unit if unit else ''} "
                             f"(docs/bounds.md), got {value!r}")


def _check_static_bounds(path: str, scenario: Scenario) -> None:
    """The bounds a scenario alone decides besides its tables' (docs/bounds.md): video fps and size, Cartesian
    samples."""
    outputs, trajectory = scenario.outputs, scenario.trajectory
    lo, hi = VIDEO_FPS_RANGE
    if "fps" in outputs and not lo <= outputs["fps"] <= hi:
        raise ValueError(f"{path}: [outputs]: 'fps' must lie in [{lo:g}, {hi:g}] frames per second "
                         f"(docs/bounds.md), got {outputs['fps']:g}")
    if "size" in outputs:
        (w0, h0), (w1, h1) = VIDEO_MIN_SIZE, VIDEO_MAX_SIZE
        width, height = outputs["size"]
        if not (w0 <= width <= w1 and h0 <= height <= h1):
            raise ValueError(f"{path}: [outputs]: 'size' must lie within [{w0}, {h0}] and [{w1}, {h1}] pixels "
                             f"(the scene's offscreen buffer; docs/bounds.md), got {outputs['size']}")
    if trajectory.get("samples", 0) > MAX_CARTESIAN_SAMPLES:
        raise ValueError(f"{path}: [trajectory]: 'samples' must be at most {MAX_CARTESIAN_SAMPLES} (one IK solve each; "
                         f"docs/bounds.md), got {trajectory['samples']}")


def check_run_size(scenario: Scenario, n: int, *, video: bool = True) -> None:
    """ValueError, naming the file and the keys, when a run of `scenario` on an `n`-joint robot would hold fewer than
    2 or more than `MAX_RUN_SAMPLES` control samples, or (with `video`) render more than `MAX_VIDEO_BYTES` of frames or
    more frames a second than control samples; the error gives the estimate. Called before anything is simulated."""
    duration = scenario.duration
    if duration is None:
        return                                      # a missing duration is build_trajectory's error
    samples = round(duration * scenario.rate)
    what = f"{scenario.path or scenario.name}: duration × rate = {duration:g} s × {scenario.rate:g} Hz"
    if samples < 2:
        raise ValueError(f"{what} gives {samples} control samples; a run needs at least 2 "
                         f"(a duration ≥ {2 / scenario.rate:g} s at this rate)")
    if samples > MAX_RUN_SAMPLES:
        raise ValueError(f"{what} = {samples:.3g} control samples, ≈ {_size(8 * samples * (7 * n + 1))} of rollout "
                         f"arrays; a run holds at most {MAX_RUN_SAMPLES:.0e} samples (docs/bounds.md)")
    if not video:
        return
    outputs = scenario.outputs
    fps = float(outputs.get("fps", VIDEO_FPS))
    if fps > scenario.rate:
        raise ValueError(f"{scenario.where('outputs')}: 'fps' ({fps:g}) must not exceed the control rate "
                         f"({scenario.rate:g} Hz): a frame shows a control sample")
    width, height = outputs.get("size", VIDEO_SIZE)
    frames = -(-samples // max(1, round(scenario.rate / fps)))
    if frames * width * height * 3 > MAX_VIDEO_BYTES:
        raise ValueError(f"{scenario.where('outputs')}: the video would hold {frames} frames of {width}×{height} "
                         f"({duration:g} s at {fps:g} fps), ≈ {_size(frames * width * height * 3)} in memory, more than "
                         f"{_size(MAX_VIDEO_BYTES)} (docs/bounds.md): lower 'fps' or 'size', or set video = false")


def _size(nbytes: float) -> str:
    """A byte count for people: 7.3 TiB, 512 MiB."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if nbytes < 1024 or unit == "PiB":
            return f"{nbytes:.3g} {unit}"
        nbytes /= 1024
    raise AssertionError("unreachable")


def scenario_paths() -> list[Path]:
    """Every scenario file under scenarios/, sorted by name."""
    return sorted(SCENARIOS_DIR.glob("*.toml"))


def find_scenario(name_or_path: str | Path) -> Path:
    """A scenario file: a path as given (when it exists or has a suffix), else ``scenarios/<name>.toml``."""
    path = Path(name_or_path)
    return path if path.exists() or path.suffix else SCENARIOS_DIR / f"{path}.toml"
