"""A real package: the newcomer's path from a built wheel, away from the checkout.

The wheel is built from a copy of the project's files (``pip wheel --no-deps --no-build-isolation``: no download),
installed with ``pip install --no-deps --target`` into a temporary folder, and used from another folder with
PYTHONPATH set to that folder only, so that the checkout cannot be imported: ``python -m toolkit --version``,
``python -m toolkit run ur5_quintic --out X --no-video`` and ``load_model('ur5')`` must work from what the wheel
holds (models/ and scenarios/ ship inside it as toolkit/models and toolkit/scenarios).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import toolkit as tk
from toolkit.io import read_toml

ROOT = Path(__file__).resolve().parent.parent


def test_every_package_of_toolkit_is_in_pyproject():
    listed = set(read_toml(ROOT / "pyproject.toml", "pyproject")["tool"]["setuptools"]["packages"])
    found = {".".join(p.relative_to(ROOT).parent.parts) for p in (ROOT / "toolkit").rglob("__init__.py")}
    assert found <= listed, f"add {sorted(found - listed)} to [tool.setuptools] packages in pyproject.toml"


def test_the_version_has_one_place():
    project = read_toml(ROOT / "pyproject.toml", "pyproject")
    assert project["project"]["dynamic"] == ["version"] and "version" not in project["project"]
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "toolkit.provenance.__version__"}
    assert project["project"]["name"] == "manipulator-toolkit"


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The wheel installed with --target into a temporary folder (the project copied first: the checkout stays clean)."""
    work = tmp_path_factory.mktemp("wheel")
    source = work / "src"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, source / name)
    for name in ("toolkit", "models", "scenarios", "sweeps"):
        shutil.copytree(ROOT / name, source / name, ignore=shutil.ignore_patterns("__pycache__"))
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "--no-input"]
    subprocess.run(pip + ["wheel", "--quiet", "--no-deps", "--no-build-isolation", "-w", str(work / "dist"), str(source)],
                   check=True, timeout=300, capture_output=True)
    wheel, = (work / "dist").glob("manipulator_toolkit-*.whl")
    target = work / "site"
    subprocess.run(pip + ["install", "--quiet", "--no-deps", "--target", str(target), str(wheel)], check=True,
                   timeout=300, capture_output=True)
    return target


def _run(target: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(PYTHONPATH=str(target), MUJOCO_GL="egl")
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


def test_the_installed_wheel_works_from_another_folder(installed, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    where = _run(installed, elsewhere, "-c", "import toolkit as tk; m = tk.load_model('ur5'); "
                 "print(tk.__file__); print(tk.model.MODELS_DIR); print(m.n)")
    assert where.returncode == 0, where.stderr
    package, models, n = where.stdout.split()
    assert Path(package).is_relative_to(installed) and Path(models) == installed / "toolkit" / "models" and n == "6"
    version = _run(installed, elsewhere, "-m", "toolkit", "--version")
    assert version.returncode == 0 and version.stdout.strip() == f"toolkit {tk.__version__} (manipulator-toolkit)"
    run = _run(installed, elsewhere, "-m", "toolkit", "run", "ur5_quintic", "--out", "X", "--no-video")
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("ur5_quintic: computed_torque on ur5, max tracking error 3.8")
    metrics = json.loads((elsewhere / "X" / "ur5_quintic" / "metrics.json").read_text())
    assert metrics["provenance"]["git_commit"] is None                 # an installed package is no git checkout
    assert metrics["provenance"]["toolkit_version"] == tk.__version__
    sweep = _run(installed, elsewhere, "-c", "import toolkit as tk; s = tk.sweep.load_sweep('ur5_payload_grid'); "
                 "print(len(s.points), tk.sweep.SWEEPS_DIR)")
    assert sweep.returncode == 0, sweep.stderr
    count, folder = sweep.stdout.split()
    assert count == "11" and Path(folder) == installed / "toolkit" / "sweeps"
    listing = _run(installed, elsewhere, "-m", "toolkit", "list")
    assert "  ur5_quintic" in listing.stdout and "  puma560" in listing.stdout
