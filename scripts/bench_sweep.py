"""Throughput of a sweep: the 200-run ur5 payload Monte Carlo (sweeps/ur5_payload_monte_carlo.toml) on the local pool
and on Ray at 1 and 2 workers, against a bare loop of `tk.simulate` calls.

    MUJOCO_GL=egl python scripts/bench_sweep.py [--rounds 3] [--samples 200]

Per configuration, median [min–max] over the rounds:
  bare        the points run in this process in a plain loop: ``tk.simulate(model, trajectory, mismatch=…, gains…)``
              then ``.metrics()``, the model loaded once (what a user's own loop costs; no sweep machinery), on
              one numba thread as in a worker (a worker is one core: its metrics' batch kernels run unthreaded)
  pool N      `toolkit.sweep.run_tasks` on the local pool of N workers (from its fork server) (each run: the task's scenario
              rebuilt, its robot loaded, `simulate`, the metrics), fresh workers every round
  ray N       the same tasks on a local Ray of N CPUs (workers warmed by one round first: Ray keeps them)
  sweep N     the whole ``tk.sweep(…, jobs=N, worst=False)`` into a fresh folder: the runs plus storing each result,
              summary.csv/json, the plots and the page (end to end, what ``toolkit sweep`` costs)
runs/s = runs / wall seconds; speed-up = runs/s over the same backend's at 1 worker; overhead per run = (wall at 1
worker − bare) / runs (Ray's: − the pool's in its alternating rounds). Targets (issue 14): 2 workers ≥ 1.8× the runs
per second of 1; Ray within 20 % of the pool. The bare, pool and sweep rounds are interleaved; then Ray is started
at 1 CPU, then at 2, and its rounds alternate with rounds of the pool at as many workers ("pool N, Ray up": the
pool's workers come from its fork server, so the caller's Ray threads are never forked), which the Ray / pool ratio
compares. The machine is shared: read the spread.
"""

from __future__ import annotations

import argparse
import tempfile
import time
import warnings

import numba
import numpy as np

import toolkit as tk
from toolkit.scenario.build import build_trajectory, load_robot, mismatched_models
from toolkit.sweep import run_task, run_tasks, sweep_from_table
from toolkit.sweep.task import make_task
from toolkit.io import read_toml

SWEEP = "ur5_payload_monte_carlo"


def _tasks(sweep):
    return [make_task(p.index, p.scenario) for p in sweep.points]


def _bare(sweep) -> float:
    """Wall seconds of the plain loop (module doc)."""
    model = load_robot(sweep.points[0].scenario)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    start = time.perf_counter()
    for p in sweep.points:
        s = p.scenario
        traj = build_trajectory(s, mismatched_models(model, s.mismatch).controller)
        run = tk.simulate(model, traj, controller=s.controller["type"], rate=s.rate, mismatch=s.mismatch,
                          **{k: v for k, v in s.controller.items() if k != "type"})
        run.metrics()
    wall = time.perf_counter() - start
    numba.set_num_threads(threads)
    return wall


def _backend(tasks, **where) -> float:
    start = time.perf_counter()
    results = [r for _, r in run_tasks(run_task, tasks, **where)]
    wall = time.perf_counter() - start
    bad = [r for r in results if not isinstance(r, dict) or r["status"] != "ok"]
    assert not bad and len(results) == len(tasks), bad[:3]
    return wall


def _sweep_end_to_end(sweep, jobs: int) -> float:
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as out:
        result = tk.sweep(sweep, jobs=jobs, out=out, worst=False)
    assert result.ran == len(sweep.points) and result.statistics["failures"] == 0
    return time.perf_counter() - start


def _cell(runs: int, walls: list[float]) -> str:
    rates = runs / np.array(walls)
    return f"{np.median(rates):6.2f} [{rates.min():.2f}–{rates.max():.2f}]"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3, help="rounds per configuration (default 3)")
    parser.add_argument("--samples", type=int, default=200, help="runs of the Monte Carlo (default 200)")
    parser.add_argument("--no-ray", action="store_true", help="skip the Ray rows")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    table = read_toml(tk.sweep.find_sweep(SWEEP), "sweep file")
    sweep = sweep_from_table({**table, "samples": args.samples}, name=SWEEP)
    tasks = _tasks(sweep)
    n = len(tasks)
    duration = sweep.points[0].scenario.duration
    print(f"{n}-run ur5 payload Monte Carlo ({SWEEP}.toml: {duration:g} s at {sweep.points[0].scenario.rate:g} Hz "
          f"each), runs per second, median [min–max] of {args.rounds} rounds")
    _bare(sweep_from_table({**table, "samples": 2}, name=SWEEP))          # load the kernels
    walls: dict[str, list[float]] = {k: [] for k in ("bare", "pool 1", "pool 2", "sweep 1", "sweep 2")}
    for _ in range(args.rounds):
        walls["bare"].append(_bare(sweep))
        walls["pool 1"].append(_backend(tasks, jobs=1))
        walls["pool 2"].append(_backend(tasks, jobs=2))
        walls["sweep 1"].append(_sweep_end_to_end(sweep, 1))
        walls["sweep 2"].append(_sweep_end_to_end(sweep, 2))
    if not args.no_ray:
        import ray

        for cpus in (1, 2):
            ray.init(num_cpus=cpus, include_dashboard=False, log_to_driver=False, configure_logging=False)
            _backend(tasks[: 4 * cpus], ray=True)                            # start and warm the workers
            walls[f"ray {cpus}"], walls[f"pool {cpus}, Ray up"] = [], []
            for _ in range(args.rounds):                                     # Ray and the pool side by side
                walls[f"ray {cpus}"].append(_backend(tasks, ray=True))
                walls[f"pool {cpus}, Ray up"].append(_backend(tasks, jobs=cpus))
            ray.shutdown()
    bare = np.median(walls["bare"])
    print(f"{'configuration':<14} {'runs/s':>22} {'speed-up':>9} {'overhead per run vs bare':>26}")
    for name, w in walls.items():
        workers = name.split()[1].rstrip(",") if " " in name else ""
        one = walls.get(name.replace(f" {workers}", " 1", 1))
        speed = f"{np.median(one) / np.median(w):.2f}×" if workers == "2" and one else ""
        overhead = ""
        if name in ("pool 1", "sweep 1"):                          # measured in the rounds of the bare loop
            overhead = f"{(np.median(w) - bare) / n * 1e3:+.1f} ms"
        elif name == "ray 1":                                       # measured beside the pool's "Ray up" rounds
            overhead = f"{(np.median(w) - np.median(walls['pool 1, Ray up'])) / n * 1e3:+.1f} ms vs the pool"
        print(f"{name:<14} {_cell(n, w):>22} {speed:>9} {overhead:>26}")
    if not args.no_ray:
        for k in (1, 2):
            ratio = np.median(walls[f"pool {k}, Ray up"]) / np.median(walls[f"ray {k}"])
            print(f"ray {k} / pool {k} (their rounds alternating): {ratio:.0%} of the pool's runs per second")
    print("Targets: 2 workers ≥ 1.8× the runs per second of 1; Ray within 20 % of the local pool.")


if __name__ == "__main__":
    main()
