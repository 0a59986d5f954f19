"""Sweep files: a base scenario, keys set on every point, and axes → the points of the sweep, each a `Scenario`
checked up front (the format is in docs/sweep-format.md)::

    name = "ur5_payload_grid"                 # optional, default: the file name
    scenario = "ur5_payload"                  # a name under scenarios/ or a path (from this file's folder),
                                              # or an inline [scenario] table (a scenario file's keys)
    mode = "grid"                             # "grid": every combination; "monte_carlo": `samples` random points
    # samples = 200                           # monte_carlo: how many points
    # seed = 0                                # monte_carlo: the seed of numpy.random.default_rng

    [set]                                     # optional: dotted keys set on every point
    "trajectory.duration" = 1.0

    [axes]                                    # dotted key → values
    "mismatch.payload_mass" = {start = 0.0, stop = 5.0, num = 11}                    # numpy.linspace
    "controller.natural_frequency" = [10.0, 20.0]                                    # a list
    "mismatch.mass_error" = {distribution = "uniform", low = -0.2, high = 0.2}       # monte_carlo only; also
    # {distribution = "normal", mean = …, std = …}, {distribution = "log_uniform", low = … > 0, high = …}

    [gates]                                   # toolkit.sweep.gates
    "max_tracking_error.p99" = "< 1e-3"

A dotted key is ``<table>.<key>`` of a scenario table (``trajectory``, ``controller``, ``mismatch``, ``disturbance``,
``outputs``) or a top-level key (``robot``, ``rate``, ``tip``, ``description``). In monte_carlo mode a list axis is
drawn from uniformly. Every random number is drawn here, in the parent, from one ``default_rng(seed)`` (axis by
axis, in file order), so every backend runs the very same scenarios. Each axis's values are first checked alone on
the base (an error names the file and the axis), then every point as a whole (an error names the point).
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..io import read_toml
from ..model import check_name, data_dir
from ..scenario import Scenario, find_scenario, load_scenario
from .gates import Gate, parse_gates

SWEEPS_DIR = data_dir("sweeps")
MODES = ("grid", "monte_carlo")
DISTRIBUTIONS = {"uniform": ("low", "high"), "normal": ("mean", "std"), "log_uniform": ("low", "high")}
#: The most points one sweep may hold (each a rollout; docs/sweep-format.md).
MAX_POINTS = 100_000
_TOP_KEYS = {"name", "description", "scenario", "mode", "samples", "seed", "set", "axes", "gates"}
#: Top-level keys of a scenario a sweep may set (``name`` and ``path`` belong to the sweep).
SCENARIO_TOP = ("robot", "rate", "tip", "description")
SCENARIO_TABLES = ("trajectory", "controller", "mismatch", "disturbance", "outputs")


@dataclass(frozen=True)
class Axis:
    """One axis: a dotted scenario key and either its `values` (a list, or a linspace made one) or a random
    `distribution` (a name of `DISTRIBUTIONS` and its two parameters)."""

    key: str
    values: tuple[Any, ...] | None = None
    distribution: tuple[str, float, float] | None = None

    def draw(self, rng: np.random.Generator, n: int) -> list[Any]:
        """`n` values of this axis drawn from `rng` (a list axis: uniformly among its values)."""
        if self.distribution is None:
            return [self.values[int(i)] for i in rng.integers(0, len(self.values), n)]
        kind, a, b = self.distribution
        if kind == "uniform":
            drawn = rng.uniform(a, b, n)
        elif kind == "normal":
            drawn = rng.normal(a, b, n)
        else:
            drawn = np.exp(rng.uniform(np.log(a), np.log(b), n))
        return [float(v) for v in drawn]


@dataclass(frozen=True)
class Point:
    """One point of a sweep: its index, the axis values (dotted key → value) and its checked `Scenario`."""

    index: int
    values: dict[str, Any]
    scenario: Scenario


@dataclass(frozen=True)
class Sweep:
    """A sweep read and checked (`load_sweep`): its name, mode, axes, gates and every point."""

    name: str
    mode: str
    axes: tuple[Axis, ...]
    gates: tuple[Gate, ...]
    points: tuple[Point, ...]
    description: str = ""
    path: Path | None = None


def find_sweep(name_or_path: str | Path) -> Path:
    """A sweep file: a path as given (when it exists or has a suffix), else ``sweeps/<name>.toml``."""
    path = Path(name_or_path)
    return path if path.exists() or path.suffix else SWEEPS_DIR / f"{path}.toml"


def sweep_paths() -> list[Path]:
    """Every sweep file under sweeps/, sorted by name."""
    return sorted(SWEEPS_DIR.glob("*.toml"))


def load_sweep(path: str | Path) -> Sweep:
    """Read and check a sweep file (a path, or a name under sweeps/) into a `Sweep` with every point built;
    ValueError naming the file and the key (an axis, a gate) on anything wrong, before anything runs.

    >>> s = load_sweep("ur5_payload_grid")
    >>> s.mode, len(s.points), s.points[-1].values, s.points[-1].scenario.mismatch["payload_mass"]
    ('grid', 11, {'mismatch.payload_mass': 5.0}, 5.0)
    """
    path = find_sweep(path)
    data = read_toml(path, "sweep file")
    return sweep_from_table(data, path=path)


def sweep_from_table(data: dict[str, Any], *, path: Path | None = None, name: str | None = None) -> Sweep:
    """A `Sweep` from the tables of a sweep file (`path`: the file they come from, if any: it names errors and
    resolves the base scenario's path); the checks of `load_sweep`.

    >>> s = sweep_from_table({"name": "demo", "scenario": "ur5_payload", "axes": {"rate": [500.0, 1000.0]}})
    >>> [p.scenario.rate for p in s.points]
    [500.0, 1000.0]
    >>> sweep_from_table({"name": "demo", "scenario": "ur5_payload", "axes": {"mismatch.payload_mas": [1.0]}})
    Traceback (most recent call last):
    ...
    ValueError: sweep 'demo': [axes]: 'mismatch.payload_mas': [mismatch]: unknown keys ['payload_mas']; expected some of ['mass_error', 'payload_com', 'payload_mass']
    """
    name = data.get("name", name or (path.stem if path is not None else None))
    where = str(path) if path is not None else f"sweep {name!r}"
    if not isinstance(data, dict):
        raise ValueError(f"{where}: a sweep is a table, got {data!r:.60}")
    extra = set(data) - _TOP_KEYS
    if extra:
        raise ValueError(f"{where}: unknown keys {sorted(extra)}; expected some of {sorted(_TOP_KEYS)}")
    if not isinstance(name, str):
        raise ValueError(f"{where}: 'name' must be a string, got {name!r}")
    check_name(name, f"{where}: 'name'")
    mode = data.get("mode", "grid")
    if mode not in MODES:
        raise ValueError(f"{where}: 'mode' must be one of {MODES}, got {mode!r}")
    samples, seed = _samples_and_seed(where, data, mode)
    base = _base_scenario(where, data.get("scenario"), path, name)
    base = _with_values(f"{where}: [set]", base, _table(where, data, "set"), keyed=True)
    axes = tuple(_axis(f"{where}: [axes]", key, spec, mode) for key, spec in _table(where, data, "axes").items())
    if not axes:
        raise ValueError(f"{where}: [axes]: a sweep needs at least one axis (a dotted scenario key → values)")
    gates = parse_gates(f"{where}: [gates]", _table(where, data, "gates"))
    columns = _columns(where, axes, mode, samples, seed)
    for axis, values in zip(axes, columns):                # each axis alone first: its error names it
        for value in dict.fromkeys(json.dumps(v) for v in values):
            _with_values(f"{where}: [axes]: {axis.key!r}", base, {axis.key: json.loads(value)})
    rows = list(itertools.product(*columns)) if mode == "grid" else list(zip(*columns))
    points = []
    for index, row in enumerate(rows):
        values = {axis.key: value for axis, value in zip(axes, row)}
        scenario = _with_values(f"{where}: point {index} {values}", base, values)
        points.append(Point(index, values, scenario))
    return Sweep(name, mode, axes, gates, tuple(points), description=str(data.get("description", "")), path=path)


def _table(where: str, data: dict, key: str) -> dict:
    table = data.get(key, {})
    if not isinstance(table, dict):
        raise ValueError(f"{where}: [{key}] must be a table, got {table!r:.60}")
    return table


def _samples_and_seed(where: str, data: dict, mode: str) -> tuple[int, int]:
    """(samples, seed) of a monte_carlo sweep, checked; a grid takes neither."""
    if mode == "grid":
        given = sorted({"samples", "seed"} & set(data))
        if given:
            raise ValueError(f"{where}: {given} belong to mode = 'monte_carlo', not 'grid'")
        return 0, 0
    samples, seed = data.get("samples"), data.get("seed", 0)
    if not (isinstance(samples, int) and not isinstance(samples, bool) and 1 <= samples <= MAX_POINTS):
        raise ValueError(f"{where}: mode 'monte_carlo' needs 'samples', an integer in [1, {MAX_POINTS}], got {samples!r}")
    if not (isinstance(seed, int) and not isinstance(seed, bool) and seed >= 0):
        raise ValueError(f"{where}: 'seed' must be an integer ≥ 0, got {seed!r}")
    return samples, seed


def _base_scenario(where: str, spec: Any, path: Path | None, name: str) -> Scenario:
    """The base scenario: a scenario file (a name under scenarios/ or a path from the sweep file's folder), or an
    inline table; renamed after the sweep (the name of every point)."""
    if isinstance(spec, str):
        file = Path(spec)
        if path is not None and (file.suffix or "/" in spec) and not file.is_absolute():
            file = path.parent / file
        file = find_scenario(file)
        try:
            base = load_scenario(file)
        except (OSError, ValueError) as exc:
            raise ValueError(f"{where}: 'scenario': {exc}") from None
    elif isinstance(spec, dict):
        table = {"name": name, **spec}
        for key in ("robot", "trajectory", "controller"):
            if key not in table:
                raise ValueError(f"{where}: [scenario]: missing {key!r}")
        try:
            base = Scenario(**table, path=path)             # a robot's path resolves from the sweep file's folder
        except TypeError:
            known = ["name", *SCENARIO_TOP, *SCENARIO_TABLES]
            raise ValueError(f"{where}: [scenario]: unknown keys {sorted(set(table) - set(known))}; expected some "
                             f"of {sorted(known)}") from None
        except ValueError as exc:
            raise ValueError(f"{where}: [scenario]: {str(exc).removeprefix(where + ': ')}") from None
    else:
        raise ValueError(f"{where}: 'scenario' must be a scenario name or path, or a [scenario] table, got {spec!r:.60}")
    return dataclasses.replace(base, name=name, robot=base.robot_source, path=None)   # a path made absolute


def _axis(where: str, key: Any, spec: Any, mode: str) -> Axis:
    """One axis of [axes], checked (its values are checked against the scenario later, `sweep_from_table`)."""
    here = f"{where}: {key!r}"
    _split(here, key)
    if isinstance(spec, list):
        if not spec:
            raise ValueError(f"{here}: an axis needs at least one value, got []")
        return Axis(key, values=tuple(spec))
    if not isinstance(spec, dict):
        raise ValueError(f"{here}: an axis is a list of values, {{start, stop, num}} (a linspace) or "
                         f"{{distribution, …}}, got {spec!r:.60}")
    if "distribution" in spec:
        kind = spec["distribution"]
        if kind not in DISTRIBUTIONS:
            raise ValueError(f"{here}: 'distribution' must be one of {sorted(DISTRIBUTIONS)}, got {kind!r}")
        if mode != "monte_carlo":
            raise ValueError(f"{here}: a random distribution needs mode = 'monte_carlo' (a grid takes lists and "
                             f"linspaces)")
        a, b = _numbers(here, spec, ("distribution", *DISTRIBUTIONS[kind]), DISTRIBUTIONS[kind])
        if (kind == "normal" and b < 0) or (kind != "normal" and not a <= b) or (kind == "log_uniform" and a <= 0):
            rule = {"normal": "std ≥ 0", "uniform": "low ≤ high", "log_uniform": "0 < low ≤ high"}[kind]
            raise ValueError(f"{here}: {kind} needs {rule}, got {spec}")
        return Axis(key, distribution=(kind, a, b))
    start, stop = _numbers(here, {"num": None, **spec}, ("start", "stop", "num"), ("start", "stop"))  # num: below
    num = spec.get("num")
    if not (isinstance(num, int) and not isinstance(num, bool) and 1 <= num <= MAX_POINTS):
        raise ValueError(f"{here}: a linspace's 'num' must be an integer in [1, {MAX_POINTS}], got {num!r}")
    return Axis(key, values=tuple(float(v) for v in np.linspace(start, stop, num)))


def _numbers(here: str, spec: dict, keys: tuple[str, ...], numbers: tuple[str, str]) -> tuple[float, float]:
    """The two `numbers` of an axis table whose keys are exactly `keys`, each checked to be a finite number."""
    if set(spec) != set(keys):
        raise ValueError(f"{here}: takes the keys {list(keys)}, got {sorted(spec)}")
    for k in numbers:
        if not (isinstance(spec[k], (int, float)) and not isinstance(spec[k], bool) and np.isfinite(spec[k])):
            raise ValueError(f"{here}: {k!r} must be a number, got {spec[k]!r}")
    return float(spec[numbers[0]]), float(spec[numbers[1]])


def _columns(where: str, axes: tuple[Axis, ...], mode: str, samples: int, seed: int) -> list[list[Any]]:
    """Per axis, its values: a grid's lists, or a monte_carlo's `samples` draws (one rng, axis by axis)."""
    if mode == "grid":
        count = int(np.prod([len(a.values) for a in axes], dtype=float))
        if count > MAX_POINTS:
            raise ValueError(f"{where}: the grid has {count} points, more than {MAX_POINTS} (docs/sweep-format.md)")
        return [list(a.values) for a in axes]
    rng = np.random.default_rng(seed)
    return [axis.draw(rng, samples) for axis in axes]


def _split(where: str, key: Any) -> tuple[str, ...]:
    """A dotted key's parts: ``("rate",)`` or ``("mismatch", "payload_mass")``; ValueError for any other key."""
    parts = tuple(key.split(".")) if isinstance(key, str) else ()
    if (len(parts) == 1 and parts[0] in SCENARIO_TOP) or (len(parts) == 2 and parts[0] in SCENARIO_TABLES and parts[1]):
        return parts
    raise ValueError(f"{where}: not a scenario key (a top-level key {list(SCENARIO_TOP)} or <table>.<key> of "
                     f"{list(SCENARIO_TABLES)}; docs/sweep-format.md)")


def _with_values(where: str, base: Scenario, values: dict[str, Any], *, keyed: bool = False) -> Scenario:
    """`base` with the dotted keys of `values` set, checked by `Scenario` itself; its error prefixed by `where`."""
    changes: dict[str, Any] = {}
    for key, value in values.items():
        parts = _split(f"{where}: {key!r}" if keyed else where, key)
        if len(parts) == 1:
            changes[parts[0]] = value
        else:
            table = changes.setdefault(parts[0], copy.deepcopy(getattr(base, parts[0])))
            table[parts[1]] = value
    try:
        return dataclasses.replace(base, **changes)
    except ValueError as exc:
        message = str(exc).removeprefix(f"{base.label}: ")
        raise ValueError(f"{where}: {message}") from None
