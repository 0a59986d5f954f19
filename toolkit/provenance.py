"""Where a result comes from: the toolkit's version (the one place it is written), the git commit of the checkout it
runs from, the time, and the versions of Python and of the libraries that computed it.

``__version__`` is read by pyproject.toml (``[tool.setuptools.dynamic]``) and re-exported as ``toolkit.__version__``.
`environment` is the ``provenance`` of every metrics.json, without the model's hash (`toolkit.sim.metrics` adds it).

>>> sorted(environment())
['created', 'git_commit', 'mujoco', 'numpy', 'pinocchio', 'python', 'toolkit_version']
"""

from __future__ import annotations

import datetime
import functools
import importlib.metadata
import platform
import subprocess
from pathlib import Path

__version__ = "0.2.0"

#: Distribution names of the libraries whose versions a result records (Pinocchio's distribution is ``pin``).
LIBRARIES = {"numpy": "numpy", "mujoco": "mujoco", "pinocchio": "pin"}


@functools.cache
def library_version(distribution: str) -> str | None:
    """The installed version of a distribution (``numpy``, ``pin``), None when it is not installed (read once per
    process: the library this process runs is the one it imported)."""
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


@functools.cache
def git_commit() -> str | None:
    """The commit of the git checkout this package runs from (with ``+dirty`` when files differ from it), else None
    (an installed package, or no git). Read once per process, at its first result (two ``git`` calls cost ~6 ms, a
    sweep's run ~60 ms)."""
    root = Path(__file__).resolve().parent.parent
    if not (root / ".git").exists():
        return None
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return head + ("+dirty" if dirty else "") if head else None


def environment() -> dict[str, str | None]:
    """toolkit_version, git_commit (None outside a git checkout), created (UTC, ISO 8601), and the versions of
    Python, numpy, MuJoCo and Pinocchio (None for one that is not installed)."""
    created = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    return {"toolkit_version": __version__, "git_commit": git_commit(), "created": created,
            "python": platform.python_version(),
            **{name: library_version(dist) for name, dist in LIBRARIES.items()}}
