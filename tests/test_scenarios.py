"""Every scenario of scenarios/ runs headless for its whole duration and matches its committed baseline; the report folder.

Baselines: tests/baselines/<scenario>.json, written by scripts/update_scenario_baselines.py from the same
full run (no video, no plots: all of them take a few seconds), each stating its tolerances. The physical bounds asserted here besides the baselines come from
the issue: computed torque with the exact model tracks to ≤ 1e-3 rad, our τ equals mj_inverse to ≤ 1e-8.
"""

from __future__ import annotations

import json
from pathlib import Path

import mediapy
import numpy as np
import pytest

from toolkit import cli
import toolkit.sim.plots
from toolkit import scenario as sc

BASELINES = Path(__file__).parent / "baselines"
SCENARIOS = sc.scenario_paths()


@pytest.fixture(scope="module")
def full_runs(tmp_path_factory) -> dict[str, dict]:
    """Metrics of every scenario run for its whole duration (no video, no plots), by name."""
    out = tmp_path_factory.mktemp("runs")
    results = {}
    for path in SCENARIOS:
        scenario = sc.load_scenario(path)
        results[scenario.name] = sc.run_scenario(scenario, out, video=False, plots=False)[1]
    return results


def test_the_required_scenarios_exist():
    names = {p.stem for p in SCENARIOS}
    assert {"ur5_quintic", "puma560_lspb", "panda_via_points", "arm5_cartesian_line", "ur5_payload",
            "ur5_quintic_pd_gravity"} <= names
    assert {p.stem for p in BASELINES.glob("*.json")} == names, "every scenario needs a baseline and no stale ones"


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_scenario_matches_its_baseline(path, full_runs):
    baseline = json.loads((BASELINES / f"{path.stem}.json").read_text())
    got = full_runs[path.stem]
    for key in ("controller", "model_mismatch", "controller_model"):
        assert got[key] == baseline["metrics"][key]
    assert got["simulated_time"] == pytest.approx(baseline["simulated_time"], abs=1e-9)   # the whole scenario ran
    for key, tol in baseline["tolerances"].items():
        if "max" in tol:
            assert got[key] <= tol["max"], f"{key} = {got[key]:.3g} > {tol['max']:g}"
        else:
            np.testing.assert_allclose(got[key], baseline["metrics"][key], rtol=tol["rtol"], atol=tol["atol"], err_msg=key)


def test_exact_model_computed_torque_tracks_and_our_torque_equals_mj_inverse(full_runs):
    exact = {k: m for k, m in full_runs.items() if m["controller"] == "computed_torque" and not m["model_mismatch"]}
    assert len(exact) >= 4
    for name, m in exact.items():
        assert m["max_tracking_error"] <= 1e-3, name
    # the Puma 560's MJCF repairs link 3's tensor: its controller believes the exported numbers, not the published
    assert full_runs["puma560_lspb"]["controller_model"].startswith("as exported to MJCF")
    assert full_runs["puma560_lspb"]["torque_agreement_mj_inverse_published"] > 1e-6
    assert full_runs["ur5_quintic"]["controller_model"] == "as published"
    for name, m in full_runs.items():
        assert m["torque_agreement_mj_inverse"] <= 1e-8, name


def test_pd_gravity_and_the_unknown_payload_track_worse_than_computed_torque(full_runs):
    ct = full_runs["ur5_quintic"]["max_tracking_error"]
    assert full_runs["ur5_quintic_pd_gravity"]["max_tracking_error"] > 10 * ct
    assert full_runs["ur5_payload"]["max_tracking_error"] > 10 * ct
    assert full_runs["ur5_mass_error"]["max_tracking_error"] > 10 * ct
    assert full_runs["ur5_payload"]["model_mismatch"] and not full_runs["ur5_quintic"]["model_mismatch"]


def _write(tmp_path: Path, name: str, body: str) -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(body)
    return path


QUICK = """robot = "ur5"
[trajectory]
type = "quintic"
q0 = [0.0, -1.5, 1.5, -1.5, -1.5, 0.0]
q1 = [{q1}, -1.4, 1.4, -1.4, -1.4, 0.1]
duration = 0.3
[controller]
type = "computed_torque"
[outputs]
video = {video}
fps = 10.0
size = [320, 240]
"""


def test_report_folder_has_metrics_plots_and_a_video_with_the_frames(tmp_path):
    path = _write(tmp_path, "quick", QUICK.format(q1=0.2, video="true"))
    folder, metrics = sc.run_scenario(sc.load_scenario(path), tmp_path / "out")
    assert folder == tmp_path / "out" / "quick"
    assert sorted(p.name for p in folder.iterdir()) == sorted(metrics["files"])
    assert {"metrics.json", "rollout.npz", "scenario.toml", "tracking.png", "error.png", "torque.png",
            "tool_error.png", "video.mp4", "thumbnail.png", "index.html"} == set(metrics["files"])
    saved = json.loads((folder / "metrics.json").read_text())
    for key in ("scenario", "robot", "controller", "model_mismatch", "max_tracking_error", "rms_tracking_error",
                "max_torque", "torque_agreement_mj_inverse", "realtime_factor"):
        assert key in saved
    assert saved["controller"] == "computed_torque" and saved["model_mismatch"] is False
    assert len(saved["rms_tracking_error"]) == len(saved["max_torque"]) == 6
    video = mediapy.read_video(str(folder / "video.mp4"))
    assert video.shape == (3, 240, 320, 3)                  # 0.3 s at 10 frames/s
    assert video.std() > 10                                 # a scene, not a blank frame
    assert not any(p.name.startswith(".") for p in (tmp_path / "out").iterdir())   # no temporary left


def test_a_failing_scenario_leaves_no_files(tmp_path, monkeypatch):
    out = tmp_path / "out"
    bad = _write(tmp_path, "bad", QUICK.format(q1=9.0, video="false"))          # leaves the ±2π range
    with pytest.raises(ValueError, match=r"leaves joint 'shoulder_pan_joint'"):
        sc.run_scenario(sc.load_scenario(bad), out)
    assert not out.exists()
    # a failure while writing (here: the plots) removes what was already written
    good = sc.load_scenario(_write(tmp_path, "good", QUICK.format(q1=0.2, video="false")))

    def broken(folder, *args):
        (folder / "tracking.png").write_bytes(b"half")
        raise RuntimeError("disk full")

    monkeypatch.setattr(toolkit.sim.plots, "write_plots", broken)   # where run_scenario looks it up
    with pytest.raises(RuntimeError, match="disk full"):
        sc.run_scenario(good, out)
    assert not out.exists()


def test_run_all_runs_the_others_and_reports_the_failure(tmp_path, monkeypatch, capsys):
    paths = [_write(tmp_path, "bad", QUICK.format(q1=9.0, video="false")),
             _write(tmp_path, "good", QUICK.format(q1=0.2, video="false"))]
    monkeypatch.setattr(sc, "scenario_paths", lambda: paths)
    assert cli.main(["run", "--all", "--out", str(tmp_path / "out")]) == 1
    captured = capsys.readouterr()
    assert "bad.toml FAILED" in captured.err and "1 of 2 scenarios failed: bad" in captured.err
    assert f"outputs in {tmp_path / 'out' / 'good'}/" in captured.out
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["good", "index.html"]   # + the summary page


def test_run_all_survives_any_exception_of_one_scenario(tmp_path, monkeypatch, capsys):
    paths = [_write(tmp_path, name, QUICK.format(q1=0.2, video="false")) for name in ("first", "second")]
    monkeypatch.setattr(sc, "scenario_paths", lambda: paths)
    real = sc.run_scenario

    def first_breaks(scenario, *args, **kwargs):
        if scenario.name == "first":
            raise TypeError("unexpected")               # not one of the errors the command reports by default
        return real(scenario, *args, **kwargs)

    monkeypatch.setattr(sc, "run_scenario", first_breaks)
    assert cli.main(["run", "--all", "--no-video", "--out", str(tmp_path / "out")]) == 1
    captured = capsys.readouterr()
    assert "first.toml FAILED: TypeError: unexpected" in captured.err and "1 of 2 scenarios failed: first" in captured.err
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["index.html", "second"]


GOOD = QUICK.format(q1=0.2, video="false")


@pytest.mark.parametrize("old, new, message", [
    ('type = "computed_torque"', 'type = "computed_torque"\nomega = 3.0', r"\[controller\]: unknown keys \['omega'\]"),
    ('"quintic"', '"spline"', r"type must be one of \('cubic', 'quintic', 'lspb', 'via_points', 'cartesian_line'\), got 'spline'"),
    ('type = "computed_torque"', 'type = "computed_torque"\nsaturate = "no"', r"\[controller\]: 'saturate' must be true or false, got 'no'"),
    ("video = false", 'video = "false"', r"\[outputs\]: 'video' must be true or false, got 'false'"),
    ("size = [320, 240]", "size = 480", r"\[outputs\]: 'size' must be \[width, height\], two integers > 0, got 480"),
    ("size = [320, 240]", "size = [320.5, 240]", r"'size' must be \[width, height\]"),
    ("duration = 0.3", 'duration = "3"', r"\[trajectory\]: 'duration' must be a number > 0, got '3'"),
    ("duration = 0.3", "duration = true", r"'duration' must be a number > 0, got True"),
    ("q0 = [0.0, ", 'q0 = ["0", ', r"'q0' must be a number or a list of numbers"),
    ('robot = "ur5"', 'robot = "ur5"\nname = "../escape"', r"'name' must be a name without '/'"),
    ('robot = "ur5"', 'robot = 5', r"'robot' must be a string, got 5"),
    ('robot = "ur5"', 'robot = "ur5"\nrate = 0', r"'rate' must be a number > 0, got 0"),
    ('robot = "ur5"', 'robot = "ur5"\ncolour = "red"', r"unknown keys \['colour'\]"),
    ("duration = 0.3", "duration = 0.3\nblend_time = 0.1", r"keys \['blend_time'\] do not apply to type 'quintic'"),
    ("[outputs]", "[mismatch]\npayload_com = [0.0, 0.0, 0.1]\n[outputs]", r"'payload_com' needs a 'payload_mass'"),
    ("[outputs]", "[mismatch]\nmass_error = -1.5\n[outputs]", r"'mass_error' must be > −1, got -1.5"),
    ("[outputs]", "[mismatch]\npayload_mass = -2.0\n[outputs]", r"'payload_mass' must be a number ≥ 0"),
    ('robot = "ur5"', 'robot = "ur5"\nmismatch = 3', r"'mismatch' must be a table, got 3"),
])
def test_bad_scenario_files_are_clear_errors(tmp_path, old, new, message):
    assert old in GOOD
    path = _write(tmp_path, "bad", GOOD.replace(old, new, 1))
    with pytest.raises(ValueError, match=r"bad.toml: .*" + message):
        sc.load_scenario(path)


def test_a_missing_trajectory_value_is_a_clear_error(tmp_path):
    scenario = sc.load_scenario(_write(tmp_path, "bad3", GOOD.replace("duration = 0.3", "")))
    with pytest.raises(ValueError, match=r"bad3.toml: \[trajectory\]: type 'quintic' needs 'duration'"):
        sc.build_trajectory(scenario, sc.build_models(scenario).controller)
