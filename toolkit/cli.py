"""The `toolkit` command: thin, parses arguments and calls the library; exits non-zero with a one-line reason.

No traceback reaches a user: `main` turns any exception into ``toolkit <command>: error: …`` (exit 1) and any warning
into ``toolkit <command>: warning: …``; ``toolkit --debug <command>`` prints the traceback too. A closed pipe
(``toolkit show ur5 | head -1``) ends the command quietly with exit 0.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import traceback
import warnings
from pathlib import Path

import numpy as np

from .provenance import __version__

ROBOT_HELP = "a name under models/, example-robot-data:<arm> (toolkit list), or a path to a .toml or .urdf file"
TIP_HELP = "with a .urdf path: the tip link of the serial chain (default: the only leaf link)"

#: The controllers judged by the tool's error (they track a tool path; the joint reference is only a guide).
TASK_SPACE_CONTROLLERS = ("operational_space", "impedance", "resolved_rate")

#: The most random configurations `toolkit check` compares (docs/bounds.md): the checks hold every frame of every
#: sample for three engines, about 4.5 kB a sample for a 6-joint arm (measured), and take ~0.6 ms a sample.
MAX_CHECK_SAMPLES = 100_000


def _show(args: argparse.Namespace) -> int:
    from . import forward_kinematics, load_model
    from .spatial import matrix_to_rpy

    model = load_model(args.robot, tip=args.tip)
    q = np.zeros(model.n) if args.q is None else np.array(args.q, dtype=float)
    if q.shape != (model.n,):
        raise ValueError(f"--q needs {model.n} values for {model.name}, got {q.size}")
    deg = np.where(model.revolute, np.rad2deg(1.0), 1.0) if args.deg else np.ones(model.n)  # display factor per joint
    q = q / deg
    unit = "deg" if args.deg else "rad"
    ang = np.rad2deg(1.0) if args.deg else 1.0
    title, *table = model.describe(degrees=args.deg).splitlines()
    print(title)
    if model.source:
        print("source:", " ".join(model.source.split()))
    print()
    print("\n".join(table))
    print("\n link  mass [kg]  inertial data")
    for link in model.links:
        print(f" {link.name:<6} {link.mass:>8.4g}  {link.inertial_source}")
    outside = [j.name for j, v in zip(model.joints, q) if not j.q_min <= v <= j.q_max]
    if outside:
        print(f"\nwarning: q is outside the joint limits at {outside}")
    T = forward_kinematics(model, q)
    print(f"\nq [{unit} | m] = {np.array2string(q * deg, precision=4)}")
    print("T_world_tool =")
    print(np.array2string(T, precision=5, suppress_small=True))
    rpy = matrix_to_rpy(T[:3, :3])
    print(f"position [m] = {np.array2string(T[:3, 3], precision=5)}")
    print(f"rpy [{unit}]   = {np.array2string(rpy * ang, precision=4)}")
    return 0


def _export(args: argparse.Namespace) -> int:
    from . import load_model
    from .export.files import export_robot
    from .export.mjcf import mjcf_approximations
    from .io import EXAMPLE_PREFIX, model_path
    from .model import MODELS_DIR, robot_names

    if args.all == (args.robot is not None):
        raise ValueError("give one robot name (or model-file path) or --all, not both and not neither")
    if args.tip is not None and args.all:
        raise ValueError("--tip goes with one URDF path, not --all")
    names = robot_names() if args.all else [args.robot]
    for name in names:
        if name.startswith(EXAMPLE_PREFIX):
            if not args.out:
                raise ValueError(f"{name} is not a model file of ours: give --out DIR")
            source = Path(args.out)
        else:
            source = model_path(name)
        if source.suffix.lower() != ".toml" and not args.out:
            raise ValueError(f"{source} is not a model file (.toml): give --out DIR, so that its export never overwrites it")
        model = load_model(name, tip=args.tip)
        out_dir = Path(args.out) if args.out else source.parent
        for path in export_robot(model, out_dir, models_dir=MODELS_DIR):
            print(f"wrote {path}")
        for note in mjcf_approximations(model):
            print(f"  MJCF approximation, {model.name} {note}")
    return 0


def _check(args: argparse.Namespace) -> int:
    from . import load_model
    from .crosscheck import format_report
    from .crosscheck.report import junit_xml, report_rows
    from .export.files import output_path
    from .model import robot_names
    from .urdf_import import EXAMPLE_ARMS, load_example_robot

    if sum([args.robot is not None, args.example is not None, args.all]) != 1:
        raise ValueError("give one robot (name or model-file path), --example NAME or --all")
    if args.against is not None and args.robot is None:
        raise ValueError("--against compares one robot: give its name or path")
    if args.tip is not None and args.robot is None:
        raise ValueError("--tip goes with a URDF path (or with --against: the vendor file's tip link)")
    if args.seed < 0:
        raise ValueError(f"--seed must be ≥ 0, got {args.seed}")
    if args.samples > MAX_CHECK_SAMPLES:
        raise ValueError(f"--samples {args.samples} would hold ≈ {args.samples * 4.5e3 / 2**30:,.1f} GiB of frames and take "
                         f"≈ {args.samples * 6e-4 / 60:,.0f} min; at most {MAX_CHECK_SAMPLES} (docs/bounds.md)")
    junit = None
    if args.junit is not None:                      # refused before any check runs, never written half
        junit = Path(args.junit)
        output_path(junit.parent, junit.name)
    # (loader, label suffix): imported arms are labelled, models/ has robots of the same names (ur5, panda)
    loaders = []
    if args.robot is not None:
        model_tip = None if args.against is not None else args.tip
        loaders.append((lambda: load_model(args.robot, tip=model_tip), ""))
    if args.all:
        loaders += [(lambda name=name: load_model(name), "") for name in robot_names()]
    for name in sorted(EXAMPLE_ARMS) if args.all else [args.example] if args.example else []:
        loaders.append((lambda name=name: load_example_robot(name), " (example-robot-data)"))
    failed, reports, rows = [], [], []
    for load, suffix in loaders:
        model = load()
        if args.against is not None:
            report, not_computed = _against_report(model, args.against, args.tip, args.samples, args.seed), []
        else:
            report, not_computed = _checks_report(model, args.samples, args.seed, model.name + suffix)
        reports.append(report)
        rows += report_rows(report)
        if not args.json:
            print(format_report(report))
            for quantity, reason in not_computed:
                print(f"  {quantity}: not computed: {reason}")
            print()
        failed += [f"{report.robot} {r.quantity} ({r.engine})" for r in report.rows if r.status == "FAIL"]
    if args.json:
        print(json.dumps(rows, indent=1))
    if junit is not None:
        _write_whole(junit, junit_xml(reports))
    if failed:
        print(f"toolkit check: tolerance broken: {'; '.join(failed)}", file=sys.stderr)
        return 1
    return 0


def _against_report(model, against: str, tip: str | None, samples: int, seed: int):
    """The comparison of `model` with the vendor URDF `against` (`toolkit.crosscheck.against`)."""
    from .crosscheck.against import check_against
    from .urdf_import import urdf_chain

    chain, tip_link = urdf_chain(against, tip=tip)
    return check_against(model, against, chain=chain, tip=tip_link, samples=min(samples, 1000), seed=seed)


def _write_whole(path: Path, text: str) -> None:
    """Write `text` to `path` whole: into a temporary file beside it, then one rename."""
    import tempfile

    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _checks_report(model, samples: int, seed: int, label: str):
    """(report, [(quantity, why)]): every check at once, or, when one cannot be computed for this model (forward
    dynamics of a link that moves no mass), each check alone: the rows that can be, and for the others a failing
    row of engine "not computed" (max error nan) and why. When no check can be computed, the error is the run's
    (say, samples < 1) and is raised."""
    from .crosscheck import Report, Row, all_checks, load_engines, run_checks
    from .export.mjcf import mjcf_approximations

    try:
        return run_checks(model, samples=samples, seed=seed, label=label), []
    except (ValueError, RuntimeError, np.linalg.LinAlgError) as exc:
        first = exc
    engines = load_engines(model)
    rows, not_computed = [], []
    for check in all_checks():
        try:
            rows += run_checks(model, samples=samples, seed=seed, checks=[check], engines=engines, label=label).rows
        except (ValueError, RuntimeError, np.linalg.LinAlgError) as exc:
            rows.append(Row(check.quantity, "not computed", float("nan"), check.tolerance))
            not_computed.append((check.quantity, _one_line(exc)))
    if len(not_computed) == len(rows):
        raise first
    report = Report(robot=label, samples=samples, seed=seed, rows=tuple(rows),
                    approximations=tuple(mjcf_approximations(model)))
    return report, not_computed


def _run(args: argparse.Namespace) -> int:
    from .scenario import find_scenario, scenario_paths
    from .scenario.report import check_summary, write_summary

    if (args.scenario is None) == (not args.all):
        raise ValueError("give one scenario file (or a name under scenarios/) or --all")
    if args.jobs < 1:
        raise ValueError(f"--jobs must be ≥ 1, got {args.jobs}")
    if args.jobs > 1 and not args.all:
        raise ValueError("--jobs runs the scenarios of --all side by side: give --all (one scenario is one process)")
    if args.all:
        paths = scenario_paths()
        check_summary(args.out)                                   # a page of the user's there: before any run
    else:
        paths = [find_scenario(args.scenario)]
    failed, outcomes = [], []
    for path, outcome in _run_outcomes(paths, args):
        if isinstance(outcome, str):                              # with --all, one broken scenario stops only itself
            print(f"toolkit run: {path.name} FAILED: {outcome}", file=sys.stderr)
            failed.append(path.stem)
            outcomes.append((path.stem, outcome))
            continue
        folder, metrics = outcome
        outcomes.append((folder.name, metrics))
        saturated = metrics["saturated_fraction"]
        tool = (f"tool error {1e3 * metrics['max_position_error']:.3g} mm, "
                f"{1e3 * metrics['max_orientation_error']:.3g} mrad")
        joints = f"max tracking error {metrics['max_tracking_error']:.3g}"
        print(f"{metrics['scenario']}: {metrics['controller']} on {metrics['robot']}, "
              + (f"{tool} (joint reference: {joints})" if metrics["controller"] in TASK_SPACE_CONTROLLERS
                 else f"{joints}, {tool}")
              + f", τ vs mj_inverse {metrics['torque_agreement_mj_inverse']:.2g}, "
              f"{metrics['realtime_factor']:.2g}× real time"
              + (f", SATURATED at the effort limits {saturated:.0%} of the time" if saturated > 0 else "")
              + (f", {len(metrics['limit_violations'])} limit violation(s) (metrics.json: limit_violations)"
                 if metrics["limit_violations"] else ""))
        print(f"  outputs in {folder}/: {', '.join(metrics['files'])}")
        if "video_error" in metrics:
            print(f"toolkit run: {metrics['scenario']}: the video failed ({metrics['video_error']}); metrics.json "
                  f"and the plots are in {folder}/", file=sys.stderr)
            failed.append(f"{path.stem} (video)")
    if args.all:
        print(f"summary page: {write_summary(args.out, outcomes)}")
    if failed and args.all:
        print(f"toolkit run: {len(failed)} of {len(paths)} scenarios failed: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


def _run_outcomes(paths: list[Path], args: argparse.Namespace):
    """(path, (folder, metrics) or the one-line reason it failed) per scenario, in the order of `paths`: in this
    process (``--jobs 1``; one scenario's error is raised unless ``--all``), or on the sweep's local pool of
    ``--jobs`` processes (`toolkit.sweep.pool`; a worker that dies fails only its scenario)."""
    import functools

    options = {"out": args.out, "video": False if args.no_video else None, "overwrite": args.overwrite,
               "strict": args.strict}
    if args.jobs == 1:
        for path in paths:
            try:
                yield path, _run_scenario_file(path, progress=sys.stderr.isatty(), **options)
            except Exception as exc:
                if not args.all:
                    raise
                if args.debug:
                    traceback.print_exc()
                yield path, f"{type(exc).__name__}: {_message(exc)}"
        return
    from .sweep.pool import imap_unordered
    from .sweep.task import TaskLost

    finished: dict[int, object] = {}
    ready = 0
    for (index, path), outcome in imap_unordered(functools.partial(_scenario_outcome, options=options),
                                                 list(enumerate(paths)), jobs=args.jobs):
        finished[index] = outcome.reason if isinstance(outcome, TaskLost) else outcome
        while ready in finished:                                  # the lines in scenario order, as soon as they can
            yield paths[ready], finished.pop(ready)
            ready += 1


def _run_scenario_file(path: Path, *, out: str, progress: bool = False, **options) -> tuple[Path, dict]:
    from .scenario import load_scenario, run_scenario

    return run_scenario(load_scenario(path), out, progress=progress, **options)


def _scenario_outcome(job: tuple[int, Path], *, options: dict) -> tuple[Path, dict] | str:
    """A pool worker's run of one scenario file: (folder, metrics), or the one-line reason it failed."""
    try:
        return _run_scenario_file(job[1], **options)
    except Exception as exc:
        return f"{type(exc).__name__}: {_message(exc)}"


def _sweep(args: argparse.Namespace) -> int:
    from .sweep import SweepInterrupted, load_sweep, run_sweep

    if args.jobs is not None and args.jobs < 1:
        raise ValueError(f"--jobs must be ≥ 1, got {args.jobs}")
    if args.jobs is not None and args.ray is not None:
        raise ValueError("--jobs sizes the local pool; with --ray the cluster's CPUs run the sweep: give one of them")
    sweep = load_sweep(args.sweep)                                # every point checked before anything runs
    try:
        result = run_sweep(sweep, jobs=args.jobs, ray=args.ray, out=args.out, worst=not args.no_worst,
                           progress=sys.stderr.isatty())
    except SweepInterrupted as exc:
        print(f"toolkit sweep: interrupted: {exc}", file=sys.stderr)
        return 130
    stats = result.statistics
    print(f"{result.name}: {stats['runs']} runs ({result.ran} ran now, {result.reused} already finished), "
          f"{stats['failures']} failed")
    for row in result.rows:
        if row["status"] != "ok":
            print(f"  point {row['index']} {row['values']} FAILED: {row['reason']}")
    error = stats["metrics"].get("max_tracking_error")
    if error is not None:
        print(f"  max_tracking_error: min {error['min']:.3g}, median {error['median']:.3g}, p95 {error['p95']:.3g}, "
              f"p99 {error['p99']:.3g}, max {error['max']:.3g}")
    if result.worst is not None:
        print(f"  worst run's report: {result.worst}/index.html")
    print(f"  summary: {result.folder}/index.html, summary.csv, summary.json")
    for outcome in result.gates:
        print(f"  gate {outcome.text}: {'pass' if outcome.passed else 'FAIL'}")
    for outcome in result.failed_gates:
        print(f"toolkit sweep: gate failed: {outcome.text}", file=sys.stderr)
    return 1 if result.failed_gates else 0


def _ik(args: argparse.Namespace) -> int:
    from . import forward_kinematics, load_model, solve_ik
    from .ik.analytic import analytic_ik_report
    from .spatial import matrix_to_axis_angle, transform_from_xyz_rpy

    xyz, rpy = np.array(args.pose[:3]), np.array(args.pose[3:])
    if not (np.all(np.isfinite(args.pose)) and np.all(np.abs(xyz) <= 1e3) and np.all(np.abs(rpy) <= 1e3)):
        raise ValueError(f"--pose must hold finite numbers, the position within ±1000 m and the angles within ±1000 "
                         f"(docs/bounds.md), got {args.pose}")
    model = load_model(args.robot, tip=args.tip)
    if args.render:
        from .sim.output import check_image_path

        check_image_path(args.render)                            # before any work: a bad path is refused first
    T = transform_from_xyz_rpy(xyz, np.deg2rad(rpy) if args.deg else rpy)

    def show(q: np.ndarray) -> str:
        F = forward_kinematics(model, q)
        _, angle = matrix_to_axis_angle(F[:3, :3].T @ T[:3, :3])
        shown = np.where(model.revolute, np.rad2deg(q), q) if args.deg else q
        return (f"{np.array2string(shown, precision=5, suppress_small=True, max_line_width=200)}   "
                f"FK residual {np.linalg.norm(F[:3, 3] - T[:3, 3]):.1e} m, {float(angle):.1e} rad")

    print(f"{model.name}: target xyz = {xyz.tolist()} m, rpy = {rpy.tolist()} {'deg' if args.deg else 'rad'}")
    position_only = args.position_only and model.n == 2
    report = analytic_ik_report(model, T, within_limits=args.within_limits, position_only=position_only)
    if report.family is None:
        print(f"analytic: {report.reason}")
    else:
        full = " (full pose: --position-only has a closed form for a planar 2R arm only)" \
            if args.position_only and not position_only else ""
        print(f"analytic ({report.family}){full}: {len(report.q)} branch(es){': ' + report.reason if report.reason else ''}")
        for k, q in enumerate(report.q, start=1):
            print(f"  {k}: {show(q)}")
    q0 = None if args.q0 is None else np.array(args.q0, dtype=float)
    if q0 is not None and args.deg and q0.shape == (model.n,):
        q0 = np.where(model.revolute, np.deg2rad(q0), q0)
    res = solve_ik(model, T, q0, position_only=args.position_only)
    print(f"numeric (damped least squares, {res.iterations} iterations): {res.reason}")
    print(f"  q: {show(res.q)}")
    if not res.success and not len(report.q):
        raise RuntimeError(f"no inverse kinematics solution for this pose: {res.reason}")
    if args.render:
        from .sim.render import render, write_image

        poses, what = (report.q, "the analytic branches, numbered as above") if len(report.q) else \
            (res.q, "the numeric solution")
        print(f"wrote {write_image(args.render, render(model, poses))} ({what})")
    return 0


def _render(args: argparse.Namespace) -> int:
    from . import load_model
    from .sim.output import check_image_path
    from .sim.render import render, write_image

    model = load_model(args.robot, tip=args.tip)
    check_image_path(args.out)
    poses = [np.zeros(model.n)] if args.q is None else [np.array(q, dtype=float) for q in args.q]
    for k, q in enumerate(poses, start=1):
        if q.shape != (model.n,):
            raise ValueError(f"--q number {k} needs {model.n} values for {model.name}, got {q.size}")
    Q = np.array(poses)
    if args.deg:
        Q = np.where(model.revolute, np.deg2rad(Q), Q)
    width, height = args.size
    image = render(model, Q[0] if len(Q) == 1 else Q, width=width, height=height, frames=args.frames,
                   azimuth=args.azimuth, elevation=args.elevation)
    print(f"wrote {write_image(args.out, image)} ({model.name}, {len(Q)} pose{'s' if len(Q) > 1 else ''})")
    return 0


def _workspace(args: argparse.Namespace) -> int:
    from . import load_model
    from .sim.workspace import write_workspace

    model = load_model(args.robot, tip=args.tip)
    print(f"wrote {write_workspace(model, args.out, samples=args.samples, seed=args.seed)}")
    return 0


def _identify(args: argparse.Namespace) -> int:
    from . import load_model
    from .scenario import find_scenario, load_scenario
    from .scenario.identification import (Experiment, Noise, identification_folder, identify_robot, summary,
                                          write_identification)

    if args.robot is None and args.scenario is None:
        raise ValueError("give a robot (a name under models/ or a model file) or --scenario NAME")
    noise = Noise(*args.noise, cutoff=args.cutoff) if args.noise else Noise(cutoff=args.cutoff)
    experiment = Experiment(harmonics=args.harmonics, period=args.period, periods=args.periods,
                            iterations=args.iterations, seed=args.seed)
    label = (load_scenario(find_scenario(args.scenario)).name if args.scenario
             else load_model(args.robot).name)                   # the report folder's name, known before the run
    final = identification_folder(label, args.out)
    if final.exists() and not args.overwrite:                    # before the experiment, not after it
        raise FileExistsError(f"{final} exists (an earlier identification): not replacing it without --overwrite")
    result = identify_robot(args.robot, scenario=args.scenario, noise=noise, experiment=experiment,
                            progress=sys.stderr.isatty())
    folder = write_identification(result, args.out, overwrite=args.overwrite)
    numbers = summary(result)
    exc, held = numbers["excitation"], numbers["heldout"]
    noise_text = (f"noise σ_q = {noise.q_std:g} rad, σ_τ = {100 * noise.tau_fraction:g} % of RMS τ, low-pass "
                  f"{noise.cutoff:g} Hz" if noise.active else "noise-free")
    print(f"{result.label}: {numbers['standard_parameters']} standard → {numbers['base_parameters']} base parameters; "
          f"excitation cond(W_b) {exc['condition_initial']:.3g} → {exc['condition_optimised']:.3g} "
          f"({numbers['condition_on_samples']:.3g} on the measured samples)")
    print(f"  {noise_text}; {numbers['samples']} samples; base parameters: relative error "
          f"{numbers['base_error_relative']:.2e} (largest per parameter {numbers['base_error_largest_relative']:.2e})")
    print(f"  held-out torque, RMS relative to RMS τ: measured − predicted {held['relative_measured_minus_predicted']:.2e}, "
          f"identified model {held['relative_identified_model_error']:.2e}, prior model {held['relative_prior_model_error']:.2e}")
    print(f"  physically consistent estimate: smallest pseudo-inertia eigenvalue "
          f"{min(numbers['consistent']['pseudo_inertia_min_eigenvalues']):.2e} (every J_i positive definite)")
    if result.tracking is not None:
        tr = result.tracking
        print(f"  tracking {result.label} (max |e|, rad or m): prior model {tr['prior']:.3g}, identified {tr['identified']:.3g}, "
              f"exact {tr['exact']:.3g}")
    print(f"  outputs in {folder}/: {', '.join(sorted(p.name for p in folder.iterdir()))}")
    return 0


def _list(args: argparse.Namespace) -> int:
    from .model import MODELS_DIR, robot_names
    from .scenario import SCENARIOS_DIR, scenario_paths
    from .sweep.spec import SWEEPS_DIR, sweep_paths
    from .urdf_import import EXAMPLE_ARMS

    print(f"models ({MODELS_DIR}):")
    for name in robot_names():
        print(f"  {name}")
    print("example-robot-data arms (load_model('example-robot-data:<arm>'), toolkit show example-robot-data:<arm>):")
    for name, arm in sorted(EXAMPLE_ARMS.items()):
        print(f"  example-robot-data:{name:<22} {arm.urdf}, tip {arm.tip}")
    print(f"scenarios ({SCENARIOS_DIR}):")
    for path in scenario_paths():
        print(f"  {path.stem}")
    print(f"sweeps ({SWEEPS_DIR}):")
    for path in sweep_paths():
        print(f"  {path.stem}")
    return 0


def _show_parser(sub: argparse._SubParsersAction) -> None:
    """The `toolkit show` sub-command's arguments."""
    p = sub.add_parser("show", help="print the DH table, DOF, limits and the tool pose")
    p.add_argument("robot", help=ROBOT_HELP)
    p.add_argument("--tip", help=TIP_HELP)
    p.add_argument("--q", type=float, nargs="+", help="joint values (rad and m, or degrees with --deg)")
    p.add_argument("--deg", action="store_true", help="read and print revolute joints in degrees")
    p.set_defaults(func=_show)


def _export_parser(sub: argparse._SubParsersAction) -> None:
    """The `toolkit export` sub-command's arguments."""
    p = sub.add_parser("export", help="write <robot>.urdf, <robot>.xml (MJCF) and scene.xml beside the model file")
    p.add_argument("robot", nargs="?", help=ROBOT_HELP)
    p.add_argument("--tip", help=TIP_HELP)
    p.add_argument("--all", action="store_true", help="every robot under models/")
    p.add_argument("--out", help="write into this folder instead of the model file's folder")
    p.set_defaults(func=_export)


def _check_parser(sub: argparse._SubParsersAction) -> None:
    """The `toolkit check` sub-command's arguments."""
    p = sub.add_parser("check", help="compare frames (and every registered quantity) with Pinocchio and MuJoCo")
    p.add_argument("robot", nargs="?", help=ROBOT_HELP)
    p.add_argument("--tip", help=TIP_HELP + "; with --against, the vendor file's tip link")
    p.add_argument("--example", help="an example-robot-data arm (toolkit list names them)")
    p.add_argument("--against", metavar="VENDOR.urdf",
                   help="compare with the vendor's original URDF, loaded straight into Pinocchio and MuJoCo")
    p.add_argument("--json", action="store_true", help="print the rows as JSON (robot, quantity, referee, error, "
                                                       "tolerance, status) instead of the table")
    p.add_argument("--junit", metavar="FILE", help="also write the rows as a JUnit XML file (for CI)")
    p.add_argument("--all", action="store_true", help="every robot under models/ and every example-robot-data arm")
    p.add_argument("--samples", type=int, default=1000, help="random configurations within the limits (default 1000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random configurations (default 0)")
    p.set_defaults(func=_check)


def _run_parser(sub: argparse._SubParsersAction) -> None:
    """The `toolkit run` sub-command's arguments."""
    p = sub.add_parser("run", help="run a scenario (MuJoCo closed loop) and write metrics, plots and a video")
    p.add_argument("scenario", nargs="?", help="a scenario file, or a name under scenarios/")
    p.add_argument("--all", action="store_true", help="every scenario under scenarios/ (the others run when one fails), "
                                                        "and a summary page <out>/index.html")
    p.add_argument("--out", default="out", help="report folder; each scenario writes <out>/<name>/ (default out)")
    p.add_argument("--no-video", action="store_true", help="skip the MP4")
    p.add_argument("--overwrite", action="store_true", help="replace an earlier report <out>/<name>/ (else an error)")
    p.add_argument("--strict", action="store_true", help="a reference above qd_max or tau_max is an error (before "
                                                         "the run), not a warning")
    p.add_argument("--jobs", type=int, default=1, help="with --all: run this many scenarios at once, each in a "
                                                       "worker process (default 1: one after the other, here)")
    p.set_defaults(func=_run)


def _sweep_parser(sub: argparse._SubParsersAction) -> None:
    """The `toolkit sweep` sub-command's arguments."""
    p = sub.add_parser("sweep", help="run a sweep (sweeps/<name>.toml: a scenario and axes) on a local pool or Ray; "
                                     "write the summary and judge its gates")
    p.add_argument("sweep", help="a sweep file, or a name under sweeps/ (format: docs/sweep-format.md)")
    p.add_argument("--jobs", type=int, help="local worker processes (default: all cores)")
    p.add_argument("--ray", nargs="?", const=True, metavar="ADDRESS",
                   help="run on Ray: the cluster at ADDRESS (head:6379), or with no address a local Ray")
    p.add_argument("--out", default="out", help="writes <out>/<sweep>/ (default out); a rerun into it runs only "
                                                "what is not finished")
    p.add_argument("--no-worst", action="store_true", help="do not re-run the worst run with its full report")
    p.set_defaults(func=_sweep)


def _ik_parser(sub: argparse._SubParsersAction) -> None:
    """The `toolkit ik` sub-command's arguments."""
    p = sub.add_parser("ik", help="every closed-form branch and the numeric solution for a tool pose, with FK residuals")
    p.add_argument("robot", help=ROBOT_HELP)
    p.add_argument("--tip", help=TIP_HELP)
    p.add_argument("--pose", type=float, nargs=6, required=True, metavar=("X", "Y", "Z", "ROLL", "PITCH", "YAW"),
                   help="T_world_tool: position (m) and URDF roll-pitch-yaw (rad, or degrees with --deg)")
    p.add_argument("--deg", action="store_true", help="read the angles and print revolute joints in degrees")
    p.add_argument("--q0", type=float, nargs="+", help="start of the numeric solver (rad, or degrees with --deg; m; default mid-range)")
    p.add_argument("--within-limits", action="store_true", help="keep only the branches inside the joint limits")
    p.add_argument("--position-only", action="store_true", help="reach the position, ignore the orientation")
    p.add_argument("--render", metavar="PNG", help="draw every analytic branch (or the numeric solution) into this PNG")
    p.set_defaults(func=_ik)


def _identify_parser(sub: argparse._SubParsersAction) -> None:
    """The `toolkit identify` sub-command's arguments."""
    p = sub.add_parser("identify", help="identify the dynamic parameters on the MuJoCo plant; write the model and a report")
    p.add_argument("robot", nargs="?", help="a name under models/ or a DH model file (optional with --scenario)")
    p.add_argument("--scenario", help="take the plant (payload, mass error) from this scenario and track its path "
                                      "with the prior, identified and exact models")
    p.add_argument("--noise", type=float, nargs=2, metavar=("SIGMA_Q", "TAU_FRACTION"),
                   help="Gaussian sensor noise: σ of q (rad or m) and σ of τ as a fraction of each joint's RMS torque")
    p.add_argument("--cutoff", type=float, default=10.0, help="low-pass cutoff with noise, Hz (default 10)")
    p.add_argument("--harmonics", type=int, default=5, help="harmonics of the Fourier excitation (default 5)")
    p.add_argument("--period", type=float, default=10.0, help="period of the excitation, s (default 10)")
    p.add_argument("--periods", type=int, default=2, help="periods run on the plant (default 2)")
    p.add_argument("--iterations", type=int, default=100, help="SLSQP iterations of the excitation design (default 100)")
    p.add_argument("--seed", type=int, default=0, help="seed of the excitation's start, the held-out motion and the noise")
    p.add_argument("--out", default="out", help="report folder; writes <out>/<robot or scenario>_identification/ (default out)")
    p.add_argument("--overwrite", action="store_true", help="replace an earlier identification report of the same name")
    p.set_defaults(func=_identify)


def _list_parser(sub: argparse._SubParsersAction) -> None:
    """The `toolkit list` sub-command's arguments."""
    p = sub.add_parser("list", help="the robots of models/, the example-robot-data arms, the scenarios and the sweeps")
    p.set_defaults(func=_list)


def _render_parser(sub: argparse._SubParsersAction) -> None:
    """The `toolkit render` sub-command's arguments."""
    p = sub.add_parser("render", help="a picture (PNG) of the robot at one pose, or several overlaid as ghosts")
    p.add_argument("robot", help="a name under models/ or a path to a model file")
    p.add_argument("--tip", help=TIP_HELP)
    p.add_argument("--q", type=float, nargs="+", action="append",
                   help="joint values (rad and m, or degrees with --deg; default 0); repeat --q for several poses")
    p.add_argument("--deg", action="store_true", help="read revolute joints in degrees")
    p.add_argument("--out", required=True, help="the PNG to write")
    p.add_argument("--size", type=int, nargs=2, default=[640, 480], metavar=("WIDTH", "HEIGHT"),
                   help="image size in pixels (default 640 480)")
    p.add_argument("--frames", action="store_true",
                   help="draw the link frames and the tool frame (x red, y green, z blue)")
    p.add_argument("--azimuth", type=float,
                   help="camera azimuth (deg, about world z from +x; default a three-quarter view)")
    p.add_argument("--elevation", type=float,
                   help="camera elevation (deg, negative looks down; default -30, or -55 for a flat arm)")
    p.set_defaults(func=_render)


def _workspace_parser(sub: argparse._SubParsersAction) -> None:
    """The `toolkit workspace` sub-command's arguments."""
    p = sub.add_parser("workspace", help="a picture (PNG) of the reachable workspace: three slices coloured by σ_min")
    p.add_argument("robot", help="a name under models/ or a path to a model file")
    p.add_argument("--tip", help=TIP_HELP)
    p.add_argument("--out", required=True, help="the PNG to write")
    p.add_argument("--samples", type=int, default=400_000,
                   help="random configurations within the limits (default 400000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random configurations (default 0)")
    p.set_defaults(func=_workspace)

#: One function per sub-command, in the order `toolkit --help` lists them.
SUBCOMMANDS = (_show_parser, _export_parser, _check_parser, _run_parser, _sweep_parser,
               _ik_parser, _identify_parser, _list_parser, _render_parser, _workspace_parser)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the `toolkit` command, one sub-command per job."""
    parser = argparse.ArgumentParser(prog="toolkit", description=__doc__.splitlines()[0])
    parser.add_argument("--debug", action="store_true", help="print the traceback of an error")
    parser.add_argument("--version", action="version", version=f"toolkit {__version__} (manipulator-toolkit)")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in SUBCOMMANDS:
        add(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `toolkit` console command."""
    args = build_parser().parse_args(argv)
    command = args.command
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.showwarning = lambda message, *_, **__: print(f"toolkit {command}: warning: {message}",
                                                                   file=sys.stderr)
            code = int(args.func(args) or 0)
            sys.stdout.flush()                     # a closed pipe shows here, not at the interpreter's exit
            return code
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())   # the reader left: nothing more to say
        return 0
    except KeyboardInterrupt:
        print(f"toolkit {command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:                       # every error, as one line
        if args.debug:
            traceback.print_exc()
        print(f"toolkit {command}: error: {_one_line(exc)}", file=sys.stderr)
        return 1


def _one_line(exc: BaseException) -> str:
    """The message of `exc` on one line (`_message`), an unexpected type named, with a pointer to --debug."""
    if isinstance(exc, (ValueError, OSError, RuntimeError)):
        return _message(exc)
    return f"{type(exc).__name__}: {_message(exc)} (--debug shows the traceback)"


def _message(exc: BaseException) -> str:
    """The text of `exc` on one line: an OSError as "file: reason" (without "[Errno …]")."""
    if isinstance(exc, OSError) and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}" if exc.filename else exc.strerror
    else:
        text = str(exc)
    return " ".join(line.strip() for line in text.strip().splitlines()) or type(exc).__name__


if __name__ == "__main__":
    sys.exit(main())
