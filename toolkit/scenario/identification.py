"""Identification experiments on the simulator: excite the MuJoCo plant, measure, identify, write the identified
model and a report, and prove the model by tracking with it (`toolkit identify`).

The experiment (`identify_robot`):

1. **Plant and prior.** The plant is the robot (with a scenario's payload, when a scenario is given), simulated as
   its MJCF (`toolkit.sim.rollout`); the true parameters are the plant's as the MJCF holds them (`as_exported`).
   The prior is the model one believes (the robot as published, or a scenario's controller model, without the
   payload and with any mass error): it designs the excitation, tracks it, and starts the consistent estimate.
2. **Excitation.** Base parameters of the prior (`toolkit.identify.base`), a Fourier excitation optimised for
   cond(W_b) within the prior's limits (`toolkit.identify.excitation`), run for ``periods`` periods on the plant
   under computed torque on the prior (ω = ``natural_frequency``), at ``rate`` Hz.
3. **Measurement** (`measure`). Recorded: q, q̇, MuJoCo's q̈ and the applied τ of every tick. With `Noise`, q gets
   Gaussian noise σ_q and τ Gaussian noise σ_τ,j = fraction × joint j's RMS torque; then q is low-passed and
   differentiated twice and τ low-passed (`toolkit.identify.signals`, cutoff ``Noise.cutoff``). Without noise
   the states are used as recorded. Samples are taken at 2 × cutoff (nearly independent residuals after the
   filter), leaving out 0.5 s at each end.
4. **Identification.** WLS for the base parameters with standard deviations, then the physically consistent full
   parameters (`toolkit.identify.consistent`) → the identified model (`with_parameters`), name ``<robot>_identified``.
5. **Held-out check.** Another Fourier motion (random, not optimised: `random_excitation`), run and measured the
   same way: τ measured vs Y_b π̂_b predicted (RMS per joint), and the identified model's own error (τ applied vs
   predicted from the noise-free states), beside the prior's.
6. **Proof by control** (with a scenario): the scenario's trajectory and controller, on the plant, with the
   controller built on the prior, on the identified model and on the exact plant model: max tracking errors.

`write_identification` writes the report folder whole (a temporary folder, then a rename): the model file
``<robot>_identified.toml``, ``base_parameters.csv`` (combination, true, estimate, error, σ), ``standard_parameters.csv``
(true, prior, consistent estimate), ``summary.json``, ``report.md``, ``heldout_torque.png``, ``excitation.png``.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import time
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..dynamics.regressor import parameter_names, standard_parameters, torque_regressor, with_parameters
from ..identify import (BaseParameters, ConsistentEstimate, Estimate, Excitation, FourierTrajectory, base_parameters,
                        differentiate, excitation_limits, lowpass, model_to_toml,
                        optimize_excitation, physically_consistent, random_excitation, weighted_least_squares)
from ..io import load_model
from ..model import InertiaWarning, RobotModel
from ..export.files import output_path, publish, staging
from ..sim.runfiles import prepare_folder, remove_if_empty
from .build import build_controller, build_models, build_trajectory
from .spec import Scenario, find_scenario, load_scenario

#: Seconds left out at each end of a run (the filter's edges).
EDGE_TIME = 0.5


@dataclass(frozen=True)
class Noise:
    """Sensor noise of an experiment: σ of q (rad or m), σ of τ as a fraction of each joint's RMS torque, and the
    low-pass cutoff (Hz) applied to q (before differentiating) and τ when there is noise."""

    q_std: float = 0.0
    tau_fraction: float = 0.0
    cutoff: float = 10.0

    def __post_init__(self) -> None:
        for name in ("q_std", "tau_fraction"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"noise {name} must be a number ≥ 0, got {value}")
        if not (math.isfinite(self.cutoff) and self.cutoff > 0):
            raise ValueError(f"the filter cutoff must be a number > 0 Hz, got {self.cutoff}")

    @property
    def active(self) -> bool:
        """True when any noise is added (then q and τ are filtered)."""
        return self.q_std > 0 or self.tau_fraction > 0


@dataclass(frozen=True)
class Experiment:
    """How the experiment runs: the excitation's ``harmonics`` and ``period`` (s), run ``periods`` times; the
    optimiser's ``iterations``; the control ``rate`` (Hz) and the tracking controller's ``natural_frequency``
    (rad/s); the joint ``terms`` to identify (None: those the plant has, armature, viscous and Coulomb friction
    where nonzero; with Coulomb, samples slower than `SLIDING_SPEED` are left out); the ``seed`` of the excitation's start, the held-out motion and the noise."""

    harmonics: int = 5
    period: float = 10.0
    periods: int = 2
    iterations: int = 100
    rate: float = 1000.0
    natural_frequency: float = 20.0
    terms: tuple[str, ...] | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        if self.periods < 1 or self.iterations < 1 or self.harmonics < 2:
            raise ValueError(f"periods and iterations must be ≥ 1 and harmonics ≥ 2, got {self.periods}, "
                             f"{self.iterations}, {self.harmonics}")
        if self.period <= 2 * EDGE_TIME:
            raise ValueError(f"period must exceed {2 * EDGE_TIME:g} s, got {self.period}")


@dataclass(frozen=True, eq=False)
class Measurement:
    """Identification samples of a run: t (m,), the measured (filtered) q, q̇, q̈, τ (m, n), and the noise-free
    recorded q, q̇, q̈ and applied τ at the same instants."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    q_true: np.ndarray
    qd_true: np.ndarray
    qdd_true: np.ndarray
    tau_true: np.ndarray


@dataclass(frozen=True, eq=False)
class HeldOut:
    """The held-out check: samples t (m,), τ measured, predicted by the identified base parameters and by the prior
    (m, n, both from the measured states), and RMS per joint (n,) of τ measured − predicted, of the identified and the
    prior model's own errors (τ applied − model, noise-free states), and of τ itself."""

    t: np.ndarray
    tau_measured: np.ndarray
    tau_predicted: np.ndarray
    tau_prior: np.ndarray
    rms_measured: np.ndarray
    rms_identified: np.ndarray
    rms_prior: np.ndarray
    rms_torque: np.ndarray


@dataclass(frozen=True, eq=False)
class Identification:
    """An identification experiment and its results (see the module docstring)."""

    label: str
    plant: RobotModel
    prior: RobotModel
    identified: RobotModel
    base: BaseParameters
    excitation: Excitation
    condition: float
    estimate: Estimate
    consistent: ConsistentEstimate
    true_parameters: np.ndarray
    noise: Noise
    experiment: Experiment
    samples: int
    torque_use: np.ndarray
    heldout: HeldOut
    tracking: dict[str, float] | None = None
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def true_base(self) -> np.ndarray:
        """The plant's base parameters K π_true (r,)."""
        return self.base.of(self.true_parameters)

    @property
    def base_error(self) -> np.ndarray:
        """Estimate − truth per base parameter (r,)."""
        return self.estimate.parameters - self.true_base

    @property
    def relative_base_error(self) -> float:
        """‖π̂_b − π_b‖ / ‖π_b‖."""
        return float(np.linalg.norm(self.base_error) / np.linalg.norm(self.true_base))

    @property
    def largest_relative_error(self) -> float:
        """max_k |π̂_b,k − π_b,k| / max(|π_b,k|, 1e-3 ‖π_b‖∞): per parameter, tiny ones against 1 ‰ of the largest."""
        truth = self.true_base
        return float(np.max(np.abs(self.base_error) / np.maximum(np.abs(truth), 1e-3 * np.abs(truth).max())))


def measure(t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, tau: np.ndarray, rate: float, noise: Noise,
            rng: np.random.Generator, *, min_speed: float = 0.0) -> Measurement:
    """Samples of one run's records (m, n) at `rate` Hz: noise, filtering and differentiation per `noise`,
    then every sample at 2 × cutoff, without `EDGE_TIME` at each end (see the module docstring), and with
    `min_speed` > 0 only those where every joint's measured |q̇| reaches it (`SLIDING_SPEED`)."""
    if noise.active:
        q_noisy = q + noise.q_std * rng.normal(size=q.shape)
        tau_noisy = tau + noise.tau_fraction * np.sqrt(np.mean(tau**2, axis=0)) * rng.normal(size=tau.shape)
        q_m, qd_m, qdd_m = differentiate(q_noisy, rate, noise.cutoff)
        tau_m = lowpass(tau_noisy, rate, noise.cutoff)
    else:
        q_m, qd_m, qdd_m, tau_m = q, qd, qdd, tau
    step = max(1, int(round(rate / (2 * noise.cutoff))))
    keep = np.arange(int(EDGE_TIME * rate), t.size - int(EDGE_TIME * rate), step)
    if min_speed > 0:
        keep = keep[np.all(np.abs(qd_m[keep]) >= min_speed, axis=1)]
    return Measurement(t[keep], q_m[keep], qd_m[keep], qdd_m[keep], tau_m[keep], q[keep], qd[keep], qdd[keep], tau[keep])


#: With Coulomb friction among the terms, samples where some joint moves slower than this (rad/s or m/s) are left
#: out: the plant's friction (MuJoCo's frictionloss, a soft constraint) is τ_c·sign(q̇) only while a joint slides,
#: and near rest it is not (on puma560's excitation every sample above 0.05 rad/s agrees with our τ to rounding,
#: while below 0.02 rad/s it can differ by the whole τ_c). A real arm's friction near rest (stiction, Stribeck) is
#: left out the same way.
SLIDING_SPEED = 0.05


def _load_quiet(name: str | Path) -> RobotModel:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InertiaWarning)          # published tables; `toolkit show` reports them
        return load_model(name)


def identify_robot(robot: str | Path | None = None, *, scenario: str | Path | None = None, noise: Noise = Noise(),
                   experiment: Experiment = Experiment(), progress: bool = False) -> Identification:
    """Run the identification experiment of the module docstring on a robot (a name under models/ or a model
    file) or on a scenario's plant (its payload and mass error; then `robot` may be None or must be its robot)."""
    from ..export.mjcf import as_exported
    from ..sim.control import computed_torque
    from ..sim.rollout import rollout

    if noise.cutoff >= experiment.rate / 2:
        raise ValueError(f"the filter cutoff must lie below half the rate, {experiment.rate / 2:g} Hz, got {noise.cutoff:g}")
    clock = time.perf_counter()
    timings: dict[str, float] = {}
    sc, plant, prior, label = _plant_and_prior(robot, scenario)
    truth = as_exported(plant)
    terms = experiment.terms
    if terms is None:
        terms = tuple(t for t, values in (("armature", plant.armature), ("viscous", plant.damping),
                                          ("coulomb", plant.coulomb_friction)) if np.any(values))
    rng = np.random.default_rng(experiment.seed)

    base = base_parameters(prior, terms, rng=experiment.seed)
    limits = excitation_limits(prior)
    excitation = optimize_excitation(prior, base, limits=limits, harmonics=experiment.harmonics,
                                     period=experiment.period, iterations=experiment.iterations, rng=experiment.seed)
    timings["excitation design"] = time.perf_counter() - clock
    best = excitation.trajectory
    motion = FourierTrajectory(best.q0, best.a, best.b, best.period, experiment.periods)
    controller = computed_torque(prior, natural_frequency=experiment.natural_frequency)

    def record(trajectory) -> Measurement:
        run = rollout(plant, controller, trajectory, rate=experiment.rate, progress=progress)
        return measure(run.t, run.q, run.qd, run.qacc, run.tau, experiment.rate, noise, rng,
                       min_speed=SLIDING_SPEED if "coulomb" in terms else 0.0)

    clock = time.perf_counter()
    data = record(motion)
    W = base.regressor(torque_regressor(prior, data.q, data.qd, data.qdd, terms=terms))
    estimate = weighted_least_squares(W, data.tau)
    true_parameters = standard_parameters(truth, terms)
    consistent = physically_consistent(W, data.tau, base, standard_parameters(prior, terms),
                                       joint_std=estimate.joint_std)
    identified = with_parameters(prior, consistent.parameters, terms).replace(
        name=f"{prior.name}_identified",
        source=f"identified by toolkit identify ({label}): {_noise_text(noise)}; from {prior.name}: "
               + " ".join(prior.source.split()))
    timings["experiment and identification"] = time.perf_counter() - clock

    clock = time.perf_counter()
    held = record(random_excitation(prior, limits, harmonics=experiment.harmonics, period=experiment.period,
                                    rng=experiment.seed + 1))
    heldout = _heldout(held, base, estimate, prior, terms)
    timings["held-out run"] = time.perf_counter() - clock
    tracking = None
    if sc is not None:
        clock = time.perf_counter()
        tracking = _tracking(sc, plant, {"prior": prior, "identified": identified, "exact": truth}, progress)
        timings["tracking runs"] = time.perf_counter() - clock
    return Identification(label=label, plant=truth, prior=prior, identified=identified, base=base,
                          excitation=excitation, condition=float(np.linalg.cond(W.reshape(-1, base.rank))),
                          estimate=estimate, consistent=consistent, true_parameters=true_parameters, noise=noise,
                          experiment=dataclasses.replace(experiment, terms=terms), samples=int(data.t.size),
                          torque_use=np.max(np.abs(data.tau_true), axis=0) / plant.tau_max,
                          heldout=heldout, tracking=tracking, timings=timings)


def _plant_and_prior(robot: str | Path | None, scenario: str | Path | None):
    """(the scenario or None, the plant, the prior model, the label) of `identify_robot`'s arguments: a scenario's
    plant and controller model, or the robot as both."""
    if scenario is not None:
        sc = load_scenario(find_scenario(scenario))
        if robot is not None and str(robot) != sc.robot:
            raise ValueError(f"scenario {sc.name} runs robot {sc.robot!r}, not {str(robot)!r}")
        models = build_models(sc)
        plant, prior, label = models.plant, models.controller, sc.name
    elif robot is None:
        raise ValueError("give a robot or a scenario")
    else:
        sc, plant = None, _load_quiet(robot)
        prior, label = plant, plant.name
    if prior.dh is None:
        raise ValueError(f"{prior.name} has no DH table: the identified model could not be written as a model file")
    return sc, plant, prior, label


def _tracking(sc: Scenario, plant: RobotModel, models: dict[str, RobotModel], progress: bool) -> dict[str, float]:
    """The proof by control: the max |error| of the scenario's controller built on each model, on the plant."""
    from ..sim.rollout import rollout

    reference = build_trajectory(sc, models["prior"])
    return {name: float(np.max(np.abs(rollout(plant, build_controller(sc, model), reference, rate=sc.rate,
                                               progress=progress).error)))
            for name, model in models.items()}


def _heldout(held: Measurement, base: BaseParameters, estimate: Estimate, prior: RobotModel,
             terms: tuple[str, ...]) -> HeldOut:
    def rms(x: np.ndarray) -> np.ndarray:
        return np.sqrt(np.mean(x**2, axis=0))

    measured_states = base.regressor(torque_regressor(prior, held.q, held.qd, held.qdd, terms=terms))
    exact_states = base.regressor(torque_regressor(prior, held.q_true, held.qd_true, held.qdd_true, terms=terms))
    prior_base = base.of(standard_parameters(prior, terms))
    predicted = measured_states @ estimate.parameters
    return HeldOut(held.t, held.tau, predicted, measured_states @ prior_base, rms(held.tau - predicted),
                   rms(held.tau_true - exact_states @ estimate.parameters), rms(held.tau_true - exact_states @ prior_base),
                   rms(held.tau_true))


def _noise_text(noise: Noise) -> str:
    if not noise.active:
        return "noise-free"
    return (f"noise σ_q = {noise.q_std:g} rad, σ_τ = {100 * noise.tau_fraction:g} % of RMS τ, "
            f"low-pass {noise.cutoff:g} Hz")


def summary(result: Identification) -> dict[str, Any]:
    """The numbers of an identification (summary.json's content; per-joint lists in joint order)."""
    h = result.heldout
    exc = result.excitation
    out: dict[str, Any] = {
        "label": result.label,
        "robot": result.prior.name,
        "noise": asdict(result.noise) | {"active": result.noise.active},
        "experiment": asdict(result.experiment),
        "joints": [j.name for j in result.prior.joints],
        "standard_parameters": len(result.base.names),
        "base_parameters": result.base.rank,
        "excitation": {"condition_initial": exc.initial_condition, "condition_optimised": exc.condition,
                       "limit_use": exc.limit_use, "iterations": exc.iterations, "converged": exc.success,
                       "message": exc.message},
        "condition_on_samples": result.condition,
        "torque_use": result.torque_use.tolist(),
        "samples": result.samples,
        "base_error_relative": result.relative_base_error,
        "base_error_largest_relative": result.largest_relative_error,
        "base_within_3_sigma": float(np.mean(np.abs(result.base_error) <= 3 * result.estimate.std)),
        "residual_rms": result.estimate.residual_rms.tolist(),
        "heldout": {"rms_measured_minus_predicted": h.rms_measured.tolist(),
                    "rms_identified_model_error": h.rms_identified.tolist(),
                    "rms_prior_model_error": h.rms_prior.tolist(), "rms_torque": h.rms_torque.tolist(),
                    "relative_measured_minus_predicted": float(np.linalg.norm(h.rms_measured) / np.linalg.norm(h.rms_torque)),
                    "relative_identified_model_error": float(np.linalg.norm(h.rms_identified) / np.linalg.norm(h.rms_torque)),
                    "relative_prior_model_error": float(np.linalg.norm(h.rms_prior) / np.linalg.norm(h.rms_torque))},
        "consistent": {"base_error_relative": float(np.linalg.norm(result.consistent.base - result.true_base)
                                                    / np.linalg.norm(result.true_base)),
                       "pseudo_inertia_min_eigenvalues": result.consistent.min_eigenvalues.tolist(),
                       "converged": result.consistent.success, "message": result.consistent.message},
        "timings_s": result.timings,
    }
    if result.tracking is not None:
        out["tracking_max_error"] = result.tracking
        out["tracking_identified_over_exact"] = result.tracking["identified"] / result.tracking["exact"]
    return out


def identification_folder(result_label: str, out_dir: str | Path = "out") -> Path:
    """``<out_dir>/<label>_identification``: the report folder of an identification (its name checked)."""
    return output_path(out_dir, f"{result_label}_identification")


def write_identification(result: Identification, out_dir: str | Path = "out", *, overwrite: bool = False) -> Path:
    """Write ``<out_dir>/<label>_identification/`` whole, like a scenario's report (`report.run_scenario`): built in
    a locked staging folder and published by one rename; an existing report is replaced only with ``overwrite``.
    Returns the folder."""
    out_dir = Path(out_dir)
    final = identification_folder(result.label, out_dir)
    created = prepare_folder(out_dir, final, overwrite, marker="summary.json")
    try:
        with staging(out_dir, final.name) as tmp:
            files = _write_files(tmp, result)
            numbers = summary(result) | {"files": files}
            output_path(tmp, "summary.json").write_text(json.dumps(numbers, indent=2) + "\n")
            output_path(tmp, "report.md").write_text(_report(result, numbers))
            publish(tmp, final, replace=overwrite)
    except BaseException:
        remove_if_empty(out_dir, created)
        raise
    return final


def _write_files(folder: Path, result: Identification) -> list[str]:
    """The model file, the two parameter tables and the two plots; returns their names."""
    model_file = f"{result.identified.name}.toml"
    output_path(folder, model_file).write_text(model_to_toml(result.identified))
    base, est = result.base, result.estimate
    with output_path(folder, "base_parameters.csv").open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["k", "combination", "true", "estimate", "error", "std", "relative_std"])
        for k in range(base.rank):
            writer.writerow([k, base.combination(k), repr(float(result.true_base[k])), repr(float(est.parameters[k])),
                             repr(float(result.base_error[k])), repr(float(est.std[k])), repr(float(est.relative_std[k]))])
    terms = result.experiment.terms or ()
    prior = standard_parameters(result.prior, terms)
    with output_path(folder, "standard_parameters.csv").open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["name", "true", "prior", "identified"])
        for row in zip(parameter_names(result.prior, terms), result.true_parameters, prior, result.consistent.parameters):
            writer.writerow([row[0]] + [repr(float(x)) for x in row[1:]])
    return [model_file, "base_parameters.csv", "standard_parameters.csv", "summary.json", "report.md",
            *_write_plots(folder, result)]


def _write_plots(folder: Path, result: Identification) -> list[str]:
    """heldout_torque.png (τ measured and predicted per joint) and excitation.png (one period of q per joint)."""
    from matplotlib.figure import Figure

    model, h = result.prior, result.heldout
    traj = result.excitation.trajectory
    t = np.linspace(0.0, traj.period, 1000)
    q = traj.at(t)[0]
    limits = excitation_limits(model)
    for filename in ("heldout_torque.png", "excitation.png"):
        fig = Figure(figsize=(8, 1.5 * model.n + 0.8), layout="constrained")
        axes = fig.subplots(model.n, 1, sharex=True, squeeze=False)[:, 0]
        for j, ax in enumerate(axes):
            if filename == "heldout_torque.png":
                ax.plot(h.t, h.tau_measured[:, j], c="tab:blue", lw=1.2, label="measured")
                ax.plot(h.t, h.tau_predicted[:, j], "--", c="tab:orange", lw=1.0, label="predicted (identified)")
                ax.plot(h.t, h.tau_prior[:, j], ":", c="tab:gray", lw=1.0, label="prior model")
                ax.set_ylabel(f"{model.joints[j].name}\nRMS Δ {h.rms_measured[j]:.2g}", fontsize=7)
            else:
                ax.plot(t, q[:, j], c="tab:blue")
                for bound in (limits.q_min[j], limits.q_max[j]):
                    if abs(bound) < 2 * np.abs(q[:, j]).max() + 1.0:
                        ax.axhline(bound, ls=":", c="k")
                ax.set_ylabel(model.joints[j].name, fontsize=7)
            ax.grid(alpha=0.3)
        if filename == "heldout_torque.png":
            axes[0].legend(fontsize=7, loc="upper right")
            axes[0].set_title(f"{result.label}: held-out motion, τ [N·m or N] measured, predicted by the identified "
                              f"base parameters, and by the prior", fontsize=9)
        else:
            axes[0].set_title(f"{result.label}: optimised excitation, one period (cond(W_b) = "
                              f"{result.excitation.condition:.3g}); allowed range dotted [rad or m]", fontsize=9)
        axes[-1].set_xlabel("t [s]")
        fig.savefig(output_path(folder, filename), dpi=80)
    return ["heldout_torque.png", "excitation.png"]


def _report(result: Identification, numbers: dict[str, Any]) -> str:
    """report.md: the experiment, the figures and the base-parameter table."""
    h = numbers["heldout"]
    lines = [f"# Identification: {result.label}", "",
             f"- plant: {result.plant.name} as MuJoCo simulates it; prior (nominal) model: {result.prior.name}",
             f"- {_noise_text(result.noise)}; {result.samples} samples at {2 * result.noise.cutoff:g} Hz; "
             f"joint terms identified: {list(result.experiment.terms or ()) or 'none'}",
             f"- {numbers['standard_parameters']} standard parameters, {numbers['base_parameters']} base parameters",
             f"- excitation: {result.experiment.harmonics} harmonics, period {result.experiment.period:g} s × "
             f"{result.experiment.periods}; cond(W_b) {result.excitation.initial_condition:.3g} → "
             f"{result.excitation.condition:.3g} (optimised), {result.condition:.3g} on the measured samples",
             f"- base parameters: relative error ‖Δ‖/‖π_b‖ = {result.relative_base_error:.2e}, largest per "
             f"parameter {result.largest_relative_error:.2e}; {100 * numbers['base_within_3_sigma']:.0f} % within 3σ",
             f"- held-out torque, RMS over joints relative to RMS τ: measured − predicted "
             f"{h['relative_measured_minus_predicted']:.2e}, identified model error "
             f"{h['relative_identified_model_error']:.2e}, prior model error {h['relative_prior_model_error']:.2e}",
             f"- physically consistent estimate: smallest pseudo-inertia eigenvalue "
             f"{result.consistent.min_eigenvalues.min():.2e} (every J_i positive definite), base part error "
             f"{numbers['consistent']['base_error_relative']:.2e}"]
    if result.tracking is not None:
        tr = result.tracking
        lines.append(f"- tracking (max |e|, rad or m): prior model {tr['prior']:.3g}, identified {tr['identified']:.3g}, "
                     f"exact {tr['exact']:.3g} (identified / exact = {numbers['tracking_identified_over_exact']:.3g})")
    lines.append(f"- largest |τ| / τ_max per joint during the experiment: {np.array2string(result.torque_use, precision=2)}")
    lines += ["", "| k | base parameter | true | estimate | error | σ |", "|---|---|---|---|---|---|"]
    for k in range(result.base.rank):
        lines.append(f"| {k} | {result.base.combination(k)} | {result.true_base[k]:.6g} | "
                     f"{result.estimate.parameters[k]:.6g} | {result.base_error[k]:.2e} | {result.estimate.std[k]:.2e} |")
    return "\n".join(lines) + "\n"
