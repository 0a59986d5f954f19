"""Sweeps (issue 14): sweep files checked before anything runs, the same numbers on one worker, two and Ray, runs
that fail or whose worker dies recorded while the others finish, resumption, interruption, gates through the real
command line, and ``toolkit run --all --jobs``.

The Ray tests come last and share one local Ray started by a module fixture. The sweeps are the ur5 payload grid
of sweeps/ur5_payload_grid.toml shortened to 0.3 s over a smaller motion (each run ~40 ms).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import toolkit as tk
from toolkit import cli
from toolkit.sweep import SweepInterrupted, load_sweep, run_task, sweep_from_table
from toolkit.sweep.gates import METRICS

ROOT = Path(__file__).resolve().parent.parent
SHORT = {"trajectory.duration": 0.3, "trajectory.q1": [0.3, -1.3, 1.3, -1.4, -1.4, 0.2]}
#: Metrics that measure the machine, not the run.
TIMING = {"realtime_factor"}


def short_grid(**extra) -> tk.sweep.Sweep:
    """The shipped ur5 payload grid (0–5 kg, 11 points) on the shortened motion."""
    table = {"name": "payload", "scenario": "ur5_payload", "set": SHORT,
             "axes": {"mismatch.payload_mass": {"start": 0.0, "stop": 5.0, "num": 11}}, **extra}
    return sweep_from_table(table)


class DieOn:
    """A task function for the tests: the worker running point `index` dies (``os._exit(3)``), or with
    ``action="interrupt"`` first sends SIGINT to the process that made this object (the sweep's: Ctrl-C); other
    points run `run_task`. Picklable (Ray ships it by value, see `ray_session`)."""

    def __init__(self, index: int, action: str = "exit") -> None:
        self.index, self.action, self.caller = index, action, os.getpid()

    def __call__(self, task):
        if task.index == self.index:
            if self.action == "interrupt":            # Ctrl-C reaching the parent while this run is under way
                os.kill(self.caller, signal.SIGINT)
                time.sleep(30)
            os._exit(3)
        return run_task(task)


def numbers(result) -> list[dict]:
    return [{k: v for k, v in row["metrics"].items() if k not in TIMING} for row in result.rows]


def test_the_shipped_sweeps_load():
    grid = load_sweep("ur5_payload_grid")
    assert [p.values["mismatch.payload_mass"] for p in grid.points] == pytest.approx(np.linspace(0, 5, 11).tolist())
    assert [g.name for g in grid.gates] == ["failures", "max_tracking_error.max"]
    mc = load_sweep(ROOT / "sweeps" / "ur5_payload_monte_carlo.toml")
    assert mc.mode == "monte_carlo" and len(mc.points) == 200
    masses = [p.scenario.mismatch["payload_mass"] for p in mc.points]
    frequencies = [p.scenario.controller["natural_frequency"] for p in mc.points]
    assert 0 <= min(masses) and max(masses) <= 5 and 10 <= min(frequencies) and max(frequencies) <= 40
    again = load_sweep(ROOT / "sweeps" / "ur5_payload_monte_carlo.toml")
    assert [p.values for p in again.points] == [p.values for p in mc.points]      # drawn from the seed alone


BAD = [
    ('"mismatch.payload_mas" = [1.0]', "[axes]: 'mismatch.payload_mas': [mismatch]: unknown keys ['payload_mas']"),
    ('"mismatch.payload_mass" = ["heavy"]', "[axes]: 'mismatch.payload_mass': [mismatch]: 'payload_mass' must be a number ≥ 0, got 'heavy'"),
    ('"controler.natural_frequency" = [10.0]', "[axes]: 'controler.natural_frequency': not a scenario key"),
    ('"rate" = {start = 100.0, stop = 0.0, num = 3}', "[axes]: 'rate': 'rate' must be a number > 0, got 0.0"),
    ('"rate" = {distribution = "uniform", low = 1.0, high = 2.0}', "[axes]: 'rate': a random distribution needs mode = 'monte_carlo'"),
    ('"rate" = [1000.0]\n[gates]\n"max_trackin_error.p99" = "< 1"', "[gates]: 'max_trackin_error.p99': unknown metric 'max_trackin_error'"),
    ('"rate" = [1000.0]\n[gates]\n"max_tracking_error.p98" = "< 1"', "[gates]: 'max_tracking_error.p98': unknown statistic 'p98'"),
    ('"rate" = [1000.0]\n[gates]\n"failures" = "=< 0"', "[gates]: 'failures': the condition must be '<operator> <number>'"),
]


@pytest.mark.parametrize("axes, message", BAD, ids=[m.split(":")[1].strip() for _, m in BAD])
def test_a_bad_sweep_file_is_one_line_naming_file_and_axis_before_any_run(tmp_path, capsys, axes, message):
    path = tmp_path / "bad.toml"
    path.write_text(f'scenario = "ur5_payload"\n[axes]\n{axes}\n')
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"toolkit sweep: error: {path}: {message}"), err
    assert not (tmp_path / "out").exists()                                  # nothing ran, nothing written


def test_payload_grid_error_grows_and_is_the_same_on_one_and_two_workers(tmp_path, shared):
    one = tk.sweep(short_grid(), jobs=1, out=tmp_path / "one", worst=False)
    two = tk.sweep(short_grid(), jobs=2, out=tmp_path / "two", worst=True)
    errors = one.column("max_tracking_error")
    assert one.statistics["failures"] == 0 and len(errors) == 11 and np.all(np.diff(errors) > 0), errors
    np.testing.assert_allclose(two.column("max_tracking_error"), errors, rtol=0, atol=1e-12)
    assert numbers(one) == numbers(two)                                     # every metric, bit for bit
    shared["local"] = numbers(one)
    folder = two.folder
    assert (folder / "worst" / "index.html").is_file() and (folder / "worst" / "video.mp4").is_file()
    worst = json.loads((folder / "worst" / "metrics.json").read_text())
    assert worst["max_tracking_error"] == pytest.approx(max(errors), abs=1e-12)
    page = (folder / "index.html").read_text()
    assert 'href="worst/index.html"' in page and "vs_mismatch.payload_mass.png" in page
    assert (folder / "vs_mismatch.payload_mass.png").is_file() and (folder / "hist_max_tracking_error.png").is_file()
    stats = json.loads((folder / "summary.json").read_text())
    assert stats["failures"] == 0 and stats["metrics"]["max_tracking_error"]["max"] == max(errors)
    assert set(stats["metrics"]["max_tracking_error"]) >= {"min", "median", "p95", "p99", "max"}
    header, *lines = (folder / "summary.csv").read_text().splitlines()
    assert header.startswith("index,key,mismatch.payload_mass,status,reason,wall_time,") and len(lines) == 11
    assert {m for row in one.rows for m in row["metrics"]} <= set(METRICS)  # a gate may name every metric


def test_the_pool_works_after_the_caller_ran_parallel_kernels(tmp_path):
    """The workers come from a fork server, not from a fork of this process, which has used numba's parallel
    (GNU OpenMP) kernels: a forked child running one again was terminated by libgomp."""
    model = tk.load_model("ur5")
    tk.forward_kinematics(model, tk.random_configurations(model, 4000, 0))   # above PARALLEL_ROWS: threads
    sweep = short_grid(set={**SHORT, "trajectory.duration": 1.2}, axes={"mismatch.payload_mass": [0.0, 1.0]})
    result = tk.sweep(sweep, jobs=2, out=tmp_path, worst=False)                # 1200 samples: parallel metrics
    assert [row["status"] for row in result.rows] == ["ok", "ok"], result.rows


def test_a_run_that_fails_or_whose_worker_dies_is_recorded_and_the_others_finish(tmp_path):
    sweep = short_grid(axes={"mismatch.payload_mass": [0.0, 1.0, 2.0, 3.0], "trajectory.duration": [0.3, 0.001]})
    result = tk.sweep(sweep, jobs=2, out=tmp_path, worst=False, task_fn=DieOn(2))
    by_index = {row["index"]: row for row in result.rows}
    assert len(by_index) == 8
    assert by_index[2]["status"] == "failed" and by_index[2]["reason"] == "worker died: exit code 3"
    for i, row in by_index.items():
        if row["values"]["trajectory.duration"] == 0.001:                  # 1 control sample: the run raises
            assert row["status"] == "failed" and row["reason"].startswith("ValueError: ") and "at least 2" in row["reason"]
        elif i != 2:
            assert row["status"] == "ok", row
    assert result.statistics["failures"] == 5
    again = tk.sweep(sweep, jobs=2, out=tmp_path, worst=False)             # the lost run is tried again, alone
    assert again.ran == 1 and again.reused == 7 and again.statistics["failures"] == 4


def test_an_interrupted_sweep_keeps_what_finished_and_a_rerun_goes_on(tmp_path):
    with pytest.raises(SweepInterrupted) as caught:
        tk.sweep(short_grid(), jobs=1, out=tmp_path, worst=False, task_fn=DieOn(4, "interrupt"))
    assert caught.value.finished == 4 and caught.value.total == 11
    lines = (tmp_path / "payload" / "summary.csv").read_text().splitlines()
    assert len(lines) == 1 + 4 and json.loads((tmp_path / "payload" / "summary.json").read_text())["runs"] == 4
    rest = tk.sweep(short_grid(), jobs=2, out=tmp_path, worst=False)
    assert rest.ran == 7 and rest.reused == 4 and rest.statistics["failures"] == 0


def _toolkit(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])),
           "MUJOCO_GL": "egl"}
    return subprocess.run([sys.executable, "-m", "toolkit", *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=300)


def test_a_failing_gate_exits_1_naming_it_and_a_rerun_runs_nothing_new(tmp_path):
    path = tmp_path / "gated.toml"
    path.write_text('scenario = "ur5_payload"\n[set]\n"trajectory.duration" = 0.3\n'
                    '"trajectory.q1" = [0.3, -1.3, 1.3, -1.4, -1.4, 0.2]\n'
                    '[axes]\n"mismatch.payload_mass" = [0.0, 2.0, 4.0]\n'
                    '[gates]\n"max_tracking_error.p99" = "< 1e-3"\n"failures" = "== 0"\n')
    first = _toolkit("sweep", str(path), "--jobs", "2", "--out", "out", "--no-worst", cwd=tmp_path)
    assert first.returncode == 1, first.stderr
    assert first.stderr.splitlines() == [line for line in first.stderr.splitlines() if "gate failed" in line]
    failed, = first.stderr.splitlines()
    assert failed.startswith("toolkit sweep: gate failed: max_tracking_error.p99 = 0.") and failed.endswith("needs < 0.001")
    assert "gated: 3 runs (3 ran now, 0 already finished), 0 failed" in first.stdout
    runs = tmp_path / "out" / "gated" / "runs"
    stamps = {p.name: p.stat().st_mtime_ns for p in runs.iterdir()}
    second = _toolkit("sweep", str(path), "--out", "out", "--no-worst", cwd=tmp_path)
    assert second.returncode == 1 and "gated: 3 runs (0 ran now, 3 already finished)" in second.stdout
    assert {p.name: p.stat().st_mtime_ns for p in runs.iterdir()} == stamps               # nothing ran again


def test_run_all_on_the_pool_keeps_its_lines_order_and_summary(tmp_path, monkeypatch, capsys):
    """``toolkit run --all --jobs 2``: the lines in scenario order, the broken scenario fails alone, the page."""
    from toolkit.scenario import spec

    scenarios = tmp_path / "scenarios"
    scenarios.mkdir()
    text = (ROOT / "scenarios" / "ur5_payload.toml").read_text().replace("duration = 3.0", "duration = 0.2")
    for name in ("a_first", "c_third"):
        (scenarios / f"{name}.toml").write_text(text)
    (scenarios / "b_broken.toml").write_text(text.replace("duration = 0.2", "duration = 0.0001"))
    monkeypatch.setattr(spec, "SCENARIOS_DIR", scenarios)
    code = cli.main(["run", "--all", "--jobs", "2", "--no-video", "--out", str(tmp_path / "out")])
    out, err = capsys.readouterr()
    assert code == 1
    assert [line.split(":")[0] for line in out.splitlines() if not line.startswith(" ")] == \
        ["a_first", "c_third", "summary page"]
    assert "toolkit run: b_broken.toml FAILED: ValueError: " in err
    assert err.strip().splitlines()[-1] == "toolkit run: 1 of 3 scenarios failed: b_broken"
    page = (tmp_path / "out" / "index.html").read_text()
    assert "a_first/index.html" in page and "b_broken" in page


# ---- Ray (last: see the module doc) ----

@pytest.fixture(scope="module")
def shared() -> dict:
    """Numbers one test leaves for a later one (the local pool's, for the Ray comparison)."""
    return {}


@pytest.fixture(scope="module")
def ray_session():
    """A real local Ray of 2 CPUs for this module's Ray tests; this module's `DieOn` shipped by value."""
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'manipulator-toolkit[ray]')")
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield ray
    ray.shutdown()


def test_ray_gives_the_same_numbers_and_survives_a_dead_worker(tmp_path, ray_session, shared):
    on_ray = tk.sweep(short_grid(), ray=True, out=tmp_path / "ray", worst=False)
    local = shared.get("local") or numbers(tk.sweep(short_grid(), jobs=2, out=tmp_path / "local", worst=False))
    assert numbers(on_ray) == local and on_ray.statistics["failures"] == 0
    assert ray_session.is_initialized()                                    # a Ray of the caller's stays up
    killed = tk.sweep(short_grid(), ray=True, out=tmp_path / "killed", worst=False, task_fn=DieOn(5))
    rows = {row["index"]: row for row in killed.rows}
    assert rows[5]["status"] == "failed" and rows[5]["reason"].startswith("worker died: "), rows[5]
    assert all(row["status"] == "ok" for i, row in rows.items() if i != 5) and len(rows) == 11
    assert numbers(killed)[:5] == local[:5] and numbers(killed)[6:] == local[6:]
