"""The package graph follows the layout table (docs/architecture.md): imports go only downward, never to another
module's underscore names, and the heavy engines are imported only where the table allows them.

`violations(root)` walks every ``.py`` file under ``root`` (a copy of ``toolkit/``) with `ast`, including imports
inside functions, and returns one line per broken rule: ``file:line: rule``. The table below is the layout table:
each place, the places it may import (the closure of that relation is allowed: what a place may import, its
importers may too), and the third-party packages it may import besides the standard library.
"""

from __future__ import annotations

import ast
import shutil
import sys
from pathlib import Path

import pytest
from conftest import fresh_python

TOOLKIT = Path(__file__).resolve().parent.parent / "toolkit"

#: place → the places it may import directly, in the order of the layout table (top to bottom).
MAY_IMPORT: dict[str, set[str]] = {
    "provenance": set(),   # the version and where a result comes from: the standard library only
    "spatial": set(),
    "inertia": {"spatial"},
    "model": {"spatial", "inertia"},
    "dh": {"spatial", "model"},
    "io": {"model", "dh", "inertia"},
    "kinematics": {"spatial", "model"},
    "singularity": {"kinematics"},
    "ik": {"kinematics", "singularity"},
    "trajectory": {"spatial", "ik"},
    "dynamics": {"kinematics", "inertia"},
    "identify": {"dynamics", "trajectory"},
    "export": {"model", "inertia", "spatial"},
    "crosscheck": {"export", "dynamics", "kinematics"},
    "sim": {"dynamics", "export", "trajectory", "provenance"},
    "scenario": {"sim", "trajectory", "io", "identify"},   # identification experiments run on the simulator
    "sweep": {"scenario"},
    "top": set(),  # the package facade, the command line and the test helpers: everything (see `allowed`)
}
CORE = {"numpy", "numba"}
#: place → third-party packages it may import (besides the standard library).
THIRD_PARTY: dict[str, set[str]] = {
    "provenance": set(),
    **{place: CORE for place in ("spatial", "inertia", "model", "dh", "kinematics", "singularity", "ik",
                                 "trajectory", "dynamics")},
    "io": CORE | {"yourdfpy", "lxml", "tomli"},
    "identify": CORE | {"scipy"},
    "export": CORE | {"yourdfpy", "lxml"},
    "crosscheck": CORE | {"pinocchio", "mujoco"},
    "sim": CORE | {"mujoco", "mediapy", "imageio_ffmpeg", "matplotlib", "tqdm", "PIL"},
    "scenario": CORE | {"mujoco", "matplotlib", "tqdm", "scipy", "tomli_w"},
    "sweep": CORE | {"ray", "tqdm", "matplotlib"},   # matplotlib: the sweep's plots (toolkit/sweep/plots.py)
    "top": CORE | {"yourdfpy", "matplotlib", "tqdm"},
}
#: The engines, named in the rule they break.
ENGINES = {"pinocchio": "only crosscheck/ imports Pinocchio", "mujoco": "only sim/, scenario and crosscheck/ import MuJoCo",
           "ray": "only sweep/ imports Ray"}


def place_of(relative: Path) -> str | None:
    """The layout-table place of a module path relative to the package root (``kinematics.py``, ``ik/numeric.py``)."""
    head = relative.parts[0].removesuffix(".py")
    if head in ("__init__", "__main__", "cli", "testing"):
        return "top"
    if head == "urdf_import":
        return "io"
    return head if head in MAY_IMPORT else None


def allowed(place: str) -> set[str]:
    """Every place `place` may import: the closure of `MAY_IMPORT`, plus itself; everything for the top."""
    if place == "top":
        return set(MAY_IMPORT)
    seen, todo = {place}, list(MAY_IMPORT[place])
    while todo:
        other = todo.pop()
        if other not in seen:
            seen.add(other)
            todo.extend(MAY_IMPORT[other])
    return seen


def _target(relative: Path, node: ast.ImportFrom) -> list[str]:
    """The dotted module path inside the package (``["kinematics"]``) of a relative or ``toolkit.`` import, else []."""
    if node.level == 0:
        parts = (node.module or "").split(".")
        return parts[1:] if parts[0] == "toolkit" else []
    package = list(relative.parent.parts)
    base = package[: len(package) - (node.level - 1)] if node.level > 1 else package
    return base + (node.module.split(".") if node.module else [])


def violations(root: Path) -> list[str]:
    """``file:line: rule`` for every import under `root` that breaks the layout table (see the module docstring)."""
    found = []
    stdlib = set(sys.stdlib_module_names)
    for path in sorted(root.rglob("*.py")):
        relative = path.relative_to(root)
        place = place_of(relative)
        where = lambda node: f"{root.name}/{relative}:{node.lineno}"  # noqa: E731
        if place is None:
            found.append(f"{root.name}/{relative}:1: the module is not in the layout table")
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.Import):
                external = [alias.name for alias in node.names if not alias.name.startswith("toolkit")]
                internal = [alias.name.split(".")[1:] for alias in node.names if alias.name.startswith("toolkit.")]
            elif isinstance(node, ast.ImportFrom):
                inside = _target(relative, node)
                is_internal = node.level > 0 or (node.module or "").split(".")[0] == "toolkit"
                external = [] if is_internal or node.module == "__future__" else [node.module]
                internal = []
                own = list(relative.with_suffix("").parts)
                for alias in node.names:
                    dunder = alias.name.startswith("__") and alias.name.endswith("__")
                    if alias.name.startswith("_") and not dunder and inside != own:
                        found.append(f"{where(node)}: imports the private name {alias.name!r} of another module "
                                     f"({'.'.join(inside) or 'toolkit'})")
                    if is_internal and (root.joinpath(*inside, alias.name + ".py").exists()
                                        or root.joinpath(*inside, alias.name).is_dir()):
                        internal.append(inside + [alias.name])          # `from . import trajectory`: that module
                    elif is_internal:
                        internal.append(inside)                         # a name of module `inside` ([]: the facade)
            else:
                continue
            for parts in internal:
                other = place_of(Path(parts[0] + ".py")) if parts else "top"   # [] is the package facade itself
                if other is not None and other not in allowed(place):
                    found.append(f"{where(node)}: {place} may not import {other} "
                                 f"(it may import {sorted(allowed(place) - {place}) or 'nothing of toolkit'})")
            for name in external:
                top = name.split(".")[0]
                if top in stdlib:
                    continue
                if top in ENGINES and top not in THIRD_PARTY[place]:
                    found.append(f"{where(node)}: imports {top}: {ENGINES[top]}")
                elif top not in THIRD_PARTY[place]:
                    found.append(f"{where(node)}: {place} may not import {top} "
                                 f"(it may import {sorted(THIRD_PARTY[place])} and the standard library)")
    return found


def test_the_package_follows_the_layout_table():
    found = violations(TOOLKIT)
    for line in found:
        print(line)
    assert not found, "imports against the layout table:\n" + "\n".join(found)


@pytest.fixture
def copy(tmp_path: Path) -> Path:
    """A copy of toolkit/ to break on purpose."""
    target = tmp_path / "toolkit"
    shutil.copytree(TOOLKIT, target, ignore=shutil.ignore_patterns("__pycache__"))
    assert violations(target) == []
    return target


@pytest.mark.parametrize("file, line, rule", [
    ("spatial.py", "from .kinematics import forward_kinematics", "spatial may not import kinematics"),
    ("model.py", "from toolkit.dynamics.rnea import inverse_dynamics", "model may not import dynamics"),
    ("export/urdf.py", "from ..io import load_model", "export may not import io"),
    ("dynamics/rnea.py", "from ..kinematics import _chain_kernel", "imports the private name '_chain_kernel'"),
    ("kinematics.py", "import pinocchio as pin", "only crosscheck/ imports Pinocchio"),
    ("dynamics/lagrange.py", "import mujoco", "only sim/, scenario and crosscheck/ import MuJoCo"),
    ("scenario/report.py", "import ray", "only sweep/ imports Ray"),
    ("trajectory.py", "import scipy.interpolate", "trajectory may not import scipy"),
    ("sim/control.py", "from .. import cli", "sim may not import top"),
    ("ik/numeric.py", "from .. import load_model", "ik may not import top"),
])
def test_the_test_catches_a_bad_import(copy: Path, file: str, line: str, rule: str):
    """An import added against the table (at the end of the file, or inside a function) is reported with file,
    line and rule."""
    path = copy / file
    text = path.read_text(encoding="utf-8")
    path.write_text(text + f"\n\ndef _added():\n    {line}\n", encoding="utf-8")
    found = violations(copy)
    lineno = text.count("\n") + 4
    assert any(v.startswith(f"toolkit/{file}:{lineno}: ") and rule in v for v in found), found


def test_a_module_outside_the_table_is_reported(copy: Path):
    (copy / "helpers.py").write_text("import numpy\n")
    assert violations(copy) == ["toolkit/helpers.py:1: the module is not in the layout table"]


def test_dir_of_the_package_is_its_public_api():
    """`import toolkit as tk; dir(tk)` (what tab completion shows) lists `__all__` (and `__version__`): the
    functions a user calls, and no helper that the module's own imports would leave behind."""
    names = fresh_python("import toolkit as tk\n"
                          "print(' '.join(n for n in dir(tk) if not n.startswith('_')))\n"
                          "public = sorted(n for n in dir(tk) if not n.startswith('_'))\n"
                          "assert public == sorted(n for n in tk.__all__ if not n.startswith('_'))").split()
    assert {"forward_kinematics", "jacobian", "solve_ik", "inverse_dynamics", "mass_matrix", "load_model",
            "simulate", "load_run", "render", "sweep"} <= set(names)
    assert not {"Any", "annotations", "importlib", "TYPE_CHECKING", "np"} & set(names)


def test_the_control_laws_and_the_package_do_not_load_mujoco():
    """The heavy engines stay lazy: the package and the control laws import without MuJoCo or matplotlib."""
    loaded = fresh_python("import sys, toolkit, toolkit.sim.control\n"
                           "print(' '.join(m for m in ('mujoco', 'matplotlib', 'pinocchio', 'ray') if m in sys.modules))")
    assert loaded == ""
