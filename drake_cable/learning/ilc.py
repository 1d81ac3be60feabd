"""The iterative-learning outer loop (TCST 2023 §VI, Algorithm 1): tune
θ = [d_1..d_n, ln α, ln β] by re-running the whole trajectory.

Each iteration asks the optimiser (pattern search or particle swarm) for candidates, runs one
rollout per candidate through an executor, scores them with the trajectory performance P
(:mod:`drake_cable.learning.performance`) and tells the optimiser. Nothing is lost: after every
iteration the whole state (optimiser, normalisers, every rollout record) is written atomically
to ``DIR/checkpoint.json`` and ``DIR/history.csv``, so a killed run resumes with at most its
current iteration lost, and a finished run is never recomputed.

With ``normalization: separate`` the loop first runs the optimiser on P_E, P_C and (hybrid
robots) P_D alone for ``pre_iterations`` iterations each (the paper's three preliminary runs)
and normalises the main run by the minima found.
"""

import hashlib
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drake_cable.errors import DrakeCableError, ScenarioError
from drake_cable.learning.performance import Normalizer, PerformanceSettings, score


class ILCError(DrakeCableError):
    """An ILC run cannot start or resume (e.g. the output directory holds another run)."""


@dataclass
class PatternSearchSettings:
    """Compass pattern search (Algorithm 1 with the ±δ poll and the centre re-scored:
    2(n+2)+1 rollouts per iteration). ``rho`` is ρ_ILC (accept if P* < ρ_ILC·P_centre)."""

    step: float = 1.0
    iterations: int = 15
    rho: float = 1.0
    step_tolerance: float = 1e-2


@dataclass
class ParticleSwarmSettings:
    """Particle swarm (the paper's hardware ILC: 6 particles × 15 iterations, ω = 0.73,
    φ_p = φ_g = 1.5). ``iterations`` counts sweeps including the initial one."""

    particles: int = 6
    iterations: int = 15
    inertia: float = 0.73
    inertia_final: float | None = None
    phi_p: float = 1.5
    phi_g: float = 1.5
    seed: int = 0
    include_theta0: bool = False


@dataclass
class ILCSettings:
    """Settings of the ILC outer loop.

    Attributes:
        optimizer: ``pattern_search`` or ``particle_swarm``.
        lower, upper: the box Θ of θ (n + 2 values each); default d ∈ [−5, 5],
            ln α ∈ [ln 1e-9, ln 1e2], ln β ∈ [ln 1e-6, ln 10].
        performance: weights ρ and the normalisation mode of P.
        pre_iterations: iterations of each preliminary run (normalisation ``separate``).
        executor, workers: how rollouts run (``serial``, ``process``, ``dask``).
    """

    optimizer: str = "pattern_search"
    lower: list[float] | None = None
    upper: list[float] | None = None
    pattern_search: PatternSearchSettings = field(default_factory=PatternSearchSettings)
    particle_swarm: ParticleSwarmSettings = field(default_factory=ParticleSwarmSettings)
    performance: PerformanceSettings = field(default_factory=PerformanceSettings)
    pre_iterations: int = 5
    executor: str = "serial"
    workers: int = 1

    def bounds(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        lower = np.concatenate([np.full(n, -5.0), [math.log(1e-9), math.log(1e-6)]])
        upper = np.concatenate([np.full(n, 5.0), [math.log(1e2), math.log(10.0)]])
        if self.lower is not None:
            lower = np.asarray(self.lower, dtype=float)
        if self.upper is not None:
            upper = np.asarray(self.upper, dtype=float)
        if lower.shape != (n + 2,) or upper.shape != (n + 2,):
            raise ScenarioError(f"ilc.lower/ilc.upper: expected n + 2 = {n + 2} values each")
        if np.any(lower > upper):
            raise ScenarioError("ilc.lower: exceeds ilc.upper")
        return lower, upper


@dataclass
class ILCResult:
    """The outcome of :func:`run_ilc` (the content of ``ilc.json``) and the output folder."""

    report: dict
    out_dir: Path
    resumed: bool = False


# ----------------------------------------------------------------------------- helpers


def _fingerprint(scenario) -> str:
    from drake_cable.scenario import scenario_to_dict

    data = scenario_to_dict(scenario)
    data.pop("source", None)
    data["ilc"].pop("executor", None)
    data["ilc"].pop("workers", None)
    text = json.dumps(data, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _json_default(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def _dumps(data) -> str:
    return json.dumps(data, indent=1, default=_json_default)


def _make_optimizer(settings: ILCSettings, theta0: np.ndarray, lower, upper, iterations: int | None = None):
    from drake_cable.learning.particle_swarm import ParticleSwarm
    from drake_cable.learning.pattern_search import PatternSearch

    if settings.optimizer == "pattern_search":
        ps = settings.pattern_search
        return PatternSearch(
            np.clip(theta0, lower, upper),
            step=ps.step,
            lower=lower,
            upper=upper,
            max_iterations=iterations or ps.iterations,
            rho=ps.rho,
            step_tolerance=ps.step_tolerance,
        )
    if settings.optimizer == "particle_swarm":
        pso = settings.particle_swarm
        return ParticleSwarm(
            lower,
            upper,
            particles=pso.particles,
            iterations=iterations or pso.iterations,
            inertia=pso.inertia,
            phi_p=pso.phi_p,
            phi_g=pso.phi_g,
            seed=pso.seed,
            inertia_final=pso.inertia_final,
            initial=np.clip(theta0, lower, upper) if pso.include_theta0 else None,
        )
    raise ScenarioError(
        f"ilc.optimizer: unknown optimizer {settings.optimizer!r} (pattern_search, particle_swarm)"
    )


def _phases(settings: ILCSettings, parts: tuple[str, ...]) -> list[str]:
    if settings.performance.normalization == "separate":
        return [f"pre_{p}" for p in parts] + ["main"]
    return ["main"]


def _weights(settings: ILCSettings, parts: tuple[str, ...], phase: str) -> dict[str, float]:
    if phase.startswith("pre_"):
        return {phase[4:]: 1.0}
    perf = settings.performance
    rho = {"E": perf.rho_e, "C": perf.rho_c, "D": perf.rho_d}
    return {p: rho[p] for p in parts}


# ----------------------------------------------------------------------------- the loop


def run_ilc(
    scenario,
    out_dir: str | Path,
    *,
    resume: bool = False,
    executor: str | None = None,
    workers: int | None = None,
    address: str | None = None,
    progress: bool = False,
    animation: bool = True,
) -> ILCResult:
    """Run (or resume) the ILC of ``scenario`` and write its outputs into ``out_dir``.

    Args:
        scenario: a Scenario (its ``ilc`` section holds the settings) or a scenario path/name.
        out_dir: output folder; it holds checkpoint.json, history.csv, ilc.json, traces, plots.
        resume: continue the run found in ``out_dir`` (required if there is one).
        executor, workers, address: override ``scenario.ilc.executor`` / ``workers``; a Dask
            scheduler address (None: a private local cluster on 127.0.0.1).
        progress: show a progress bar (iteration, rollouts done, best P).
        animation: write rollout_best/animation.html.
    """
    from drake_cable.learning.executors import make_executor
    from drake_cable.learning.optimizer import optimizer_from_state
    from drake_cable.learning.report import write_outputs
    from drake_cable.model.robot import load_robot
    from drake_cable.scenario import load_scenario

    if not hasattr(scenario, "ilc"):
        scenario = load_scenario(scenario)
    settings: ILCSettings = scenario.ilc
    robot = load_robot(scenario.robot_path())
    n = robot.n
    parts = ("E", "C", "D") if robot.p else ("E", "C")
    theta0 = scenario.theta0(n)
    if not np.all(np.isfinite(theta0)):
        raise ScenarioError(
            f"{scenario.name}: theta: the ILC needs a finite θ₀ (β > 0), got {theta0.tolist()}"
        )
    lower, upper = settings.bounds(n)
    out = Path(out_dir)
    checkpoint = out / "checkpoint.json"
    fingerprint = _fingerprint(scenario)
    resumed = False
    if checkpoint.exists():
        if not resume:
            raise ILCError(
                f"{out} already holds an ILC run: pass --resume to continue it, or choose another --out"
            )
        state = json.loads(checkpoint.read_text())
        if state.get("fingerprint") != fingerprint:
            raise ILCError(f"{out} holds an ILC run of different settings; choose another --out")
        resumed = True
        if state.get("finished"):
            report_path = out / "ilc.json"
            if report_path.exists():
                return ILCResult(json.loads(report_path.read_text()), out, resumed=True)
    else:
        out.mkdir(parents=True, exist_ok=True)
        state = {
            "version": 1,
            "fingerprint": fingerprint,
            "scenario": scenario.name,
            "phases": _phases(settings, parts),
            "phase_index": 0,
            "optimizer": None,
            "normalizer": {"mode": settings.performance.normalization, "parts": list(parts), "values": {}},
            "pre_minima": {},
            "records": [],
            "iterations": [],
            "wall_time_s": 0.0,
            "finished": False,
        }
    kind = executor or settings.executor
    n_workers = workers or settings.workers
    total_planned = _planned_rollouts(settings, parts, n)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=total_planned, initial=len(state["records"]), desc=f"ILC {scenario.name}", unit="rollout"
        )
    wall0 = time.perf_counter()
    pool = None
    try:
        while state["phase_index"] < len(state["phases"]):
            phase = state["phases"][state["phase_index"]]
            iterations = settings.pre_iterations if phase.startswith("pre_") else None
            if state["optimizer"] is None:
                opt = _make_optimizer(settings, theta0, lower, upper, iterations)
            else:
                opt = optimizer_from_state(state["optimizer"])
            if phase == "main":
                normalizer = Normalizer.from_state_dict(state["normalizer"])
                if settings.performance.normalization == "separate":
                    normalizer = Normalizer("separate", parts, dict(state["pre_minima"]))
            else:
                normalizer = None
            weights = _weights(settings, parts, phase)
            while not opt.done:
                thetas = opt.ask()
                if pool is None:
                    pool = make_executor(kind, scenario, n_workers, address)
                if (
                    phase == "main"
                    and normalizer is not None
                    and normalizer.mode == "baseline"
                    and not normalizer.ready()
                    and not any(np.array_equal(t, theta0) for t in thetas)
                ):
                    base = pool.map([theta0])[0]
                    _add_record(state, base, phase="theta0", iteration=0, index=0, P=math.nan)
                    normalizer.observe(base["parts"], base["success"])
                    if not normalizer.ready():
                        raise ILCError(
                            f"the θ₀ rollout failed ({base['failure_reason']}): no baseline to normalise by"
                        )
                records = pool.map(thetas)
                if normalizer is not None:
                    for t, rec in zip(thetas, records):  # the θ₀ baseline first, then the rest
                        if normalizer.mode == "baseline" and np.array_equal(t, theta0):
                            normalizer.observe(rec["parts"], rec["success"])
                    for rec in records:
                        if normalizer.mode == "running_min":
                            normalizer.observe(rec["parts"], rec["success"])
                    if normalizer.mode == "baseline" and not normalizer.ready():
                        raise ILCError("the θ₀ rollout failed: no baseline to normalise by")
                scores = [score(r["parts"], r["success"], weights, normalizer) for r in records]
                opt.tell(thetas, scores)
                it = opt.iteration
                for i, (rec, s) in enumerate(zip(records, scores)):
                    _add_record(state, rec, phase=phase, iteration=it, index=i, P=s)
                state["iterations"].append(
                    {
                        "phase": phase,
                        "iteration": it,
                        "evaluations": len(thetas),
                        "best_P": opt.best_score,
                        "best_theta": None if opt.best_theta is None else opt.best_theta.tolist(),
                        "iteration_best_P": min(scores),
                    }
                )
                state["optimizer"] = opt.state_dict()
                if normalizer is not None and phase == "main":
                    state["normalizer"] = normalizer.state_dict()
                state["wall_time_s"] += time.perf_counter() - wall0
                wall0 = time.perf_counter()
                _checkpoint(out, state, n)
                if bar is not None:
                    bar.update(len(thetas))
                    bar.set_postfix_str(f"{phase} it {it} best P {opt.best_score:.4g}")
            if phase.startswith("pre_"):
                best = min(
                    (r["parts"][phase[4:]] for r in state["records"] if r["phase"] == phase and r["success"]),
                    default=math.nan,
                )
                if not math.isfinite(best):
                    raise ILCError(f"preliminary run {phase}: every rollout failed")
                state["pre_minima"][phase[4:]] = best
            state["phase_index"] += 1
            state["optimizer"] = None
            _checkpoint(out, state, n)
    finally:
        if pool is not None:
            pool.close()
        if bar is not None:
            bar.close()
    state["wall_time_s"] += time.perf_counter() - wall0
    report = write_outputs(out, scenario, state, theta0, settings, kind, n_workers, animation)
    state["finished"] = True
    _checkpoint(out, state, n)
    return ILCResult(report, out, resumed)


def _planned_rollouts(settings: ILCSettings, parts: tuple[str, ...], n: int) -> int:
    """Rollouts of a complete run (pattern search: 2(n+2)+1 per iteration; PSO: one per
    particle per sweep, plus the θ₀ baseline when it is not in the swarm)."""
    if settings.optimizer == "pattern_search":
        per, iters, extra = 2 * (n + 2) + 1, settings.pattern_search.iterations, 0
    else:
        pso = settings.particle_swarm
        per, iters = pso.particles, pso.iterations
        extra = 0 if pso.include_theta0 or settings.performance.normalization != "baseline" else 1
    pre = settings.pre_iterations * len(parts) if settings.performance.normalization == "separate" else 0
    return per * (iters + pre) + extra


def _add_record(state: dict, rec: dict, *, phase: str, iteration: int, index: int, P: float) -> None:
    entry = {k: v for k, v in rec.items() if k not in ("trace", "full_summary")}
    entry.update(phase=phase, iteration=iteration, index=index, P=P)
    state["records"].append(entry)


def _checkpoint(out: Path, state: dict, n: int) -> None:
    from drake_cable.learning.report import history_csv

    _write_atomic(out / "history.csv", history_csv(state["records"], n))
    _write_atomic(out / "checkpoint.json", _dumps(state))
