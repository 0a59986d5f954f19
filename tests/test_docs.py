"""The docs say what the code does: their example files load, and docs/course.md names only functions that exist.

Reference: the loaders themselves (`toolkit.io.load_toml`, `toolkit.scenario.load_scenario`) and the package's
namespaces; a renamed function or a format change that the docs did not follow fails here.
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import numpy as np

import toolkit as tk
from toolkit.io import load_toml
from toolkit.scenario import load_scenario

DOCS = Path(__file__).resolve().parent.parent / "docs"
MODULES = ["toolkit", "toolkit.spatial", "toolkit.dh", "toolkit.inertia", "toolkit.model", "toolkit.kinematics",
           "toolkit.singularity", "toolkit.ik.analytic", "toolkit.ik.course", "toolkit.ik.numeric", "toolkit.trajectory",
           "toolkit.dynamics.lagrange", "toolkit.dynamics.rnea", "toolkit.dynamics.payload"]


def _toml_example(doc: str, tmp_path: Path) -> Path:
    """The one ```toml block of a doc page, written to a file."""
    blocks = re.findall(r"```toml\n(.*?)```", (DOCS / doc).read_text(), flags=re.S)
    assert len(blocks) == 1, f"{doc}: expected one toml example, found {len(blocks)}"
    path = tmp_path / "example.toml"
    path.write_text(blocks[0])
    return path


def test_the_model_format_example_loads_with_the_documented_rules(tmp_path):
    model = load_toml(_toml_example("model-format.md", tmp_path))
    assert model.name == "planar2r" and model.n == 2 and model.convention == "standard"
    np.testing.assert_allclose(model.T_world_base[:3, 3], [0.0, 0.0, 1.0])
    assert model.links[0].inertial_source == "given"
    # link 2 gave its mass only: COM and tensor from a solid cylinder of radius 0.03 m along the 0.4 m link
    assert model.links[1].inertial_source.startswith("computed (com, inertia) from a solid cylinder r=0.03 m, L=0.4 m")
    assert model.links[1].mass == 1.5
    np.testing.assert_allclose(model.links[1].com_link, [0.2, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(tk.forward_kinematics(model, [0.0, 0.0])[:3, 3], [0.9, 0.0, 1.0], atol=1e-12)


def test_the_scenario_format_example_loads(tmp_path):
    scenario = load_scenario(_toml_example("scenario-format.md", tmp_path))
    assert scenario.robot == "ur5" and scenario.trajectory["type"] == "quintic"
    assert scenario.mismatch == {"payload_mass": 2.0, "payload_com": [0.0, 0.0, 0.05]}
    assert scenario.model_mismatch


def test_course_md_names_only_functions_that_exist():
    names = set()
    for module in MODULES:
        names |= {n for n in dir(importlib.import_module(module)) if not n.startswith("_")}
    tokens = re.findall(r"`([^`]+)`", (DOCS / "course.md").read_text())
    identifier = re.compile(r"^(?:tk\.|toolkit\.)?[a-z_][a-z0-9_]*(?:\.[a-z_][a-z0-9_]*)*$")
    named = [t for t in tokens if identifier.match(t) and not t.endswith((".py", ".md"))]
    assert len(named) > 40
    modules = set(MODULES) | {"toolkit.ik", "toolkit.dynamics"}
    missing = sorted({t for t in named if t.split(".")[-1] not in names and t not in modules})
    assert not missing, f"docs/course.md names functions that do not exist: {missing}"


def test_docs_link_only_to_pages_and_files_that_exist():
    root = DOCS.parent
    for page in [*DOCS.glob("*.md"), root / "README.md"]:
        for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", page.read_text()):
            if target.startswith("http"):
                continue
            assert (page.parent / target).exists(), f"{page.name} links to {target}, which does not exist"


def test_the_sweep_format_example_loads(tmp_path):
    from toolkit.sweep import load_sweep

    sweep = load_sweep(_toml_example("sweep-format.md", tmp_path))
    assert sweep.name == "ur5_payload_grid" and sweep.mode == "grid" and len(sweep.points) == 11 * 3
    assert sweep.points[-1].values == {"mismatch.payload_mass": 5.0, "controller.natural_frequency": 30.0}
    assert sweep.points[0].scenario.outputs["video"] is False and [g.name for g in sweep.gates] == \
        ["failures", "max_tracking_error.p99"]
