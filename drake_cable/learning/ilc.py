"""The iterative-learning outer loop (TCST 2023 §VI, Algorithm 1): tune
θ = [d_1..d_n, ln α, ln β] by re-running the whole trajectory.

Each iteration asks the optimiser (pattern search or particle swarm) for candidates, runs one
rollout per candidate through an executor, scores them with the trajectory performance P
(:mod:`drake_cable.learning.performance`) and tells the optimiser. Nothing is lost: after every
iteration the whole state (:class:`~drake_cable.learning.checkpoint.Checkpoint`: optimiser,
normalisers, every rollout record) is written to ``DIR/checkpoint.json`` and ``DIR/history.csv``
as one output set (:mod:`drake_cable.output_set`: the folder holds the previous iteration's pair
or the new one, never a mix), so a killed run resumes with at most its current iteration lost,
and a finished run is never recomputed. The final outputs (``ilc.json``, the replays, the plots)
and the finished checkpoint are one set too.

With ``normalization: separate`` the loop first runs the optimiser on P_E, P_C and (hybrid
robots) P_D alone for ``pre_iterations`` iterations each (the paper's three preliminary runs)
and normalises the main run by the minima found.

The ILC takes a :class:`~drake_cable.config.scenario.Scenario`; reading files is the caller's
(``drake_cable.scenario.load_scenario``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from drake_cable.config.learning import ILCSettings
from drake_cable.config.scenario import Scenario
from drake_cable.errors import ScenarioError
from drake_cable.learning.checkpoint import RESTART_HINT, Checkpoint, ILCError, read_checkpoint
from drake_cable.learning.executors import make_executor
from drake_cable.learning.optimizers import make_optimizer, optimizer_from_state
from drake_cable.learning.performance import Normalizer, phase_weights, phases, score
from drake_cable.learning.report import history_csv, is_ilc_file, replay, write_outputs, write_state
from drake_cable.model.robot import load_robot
from drake_cable.output_set import OutputSet, prepare_folder
from drake_cable.scenario import scenario_to_dict

__all__ = ["ILCError", "ILCResult", "executor_settings", "planned_rollouts", "run_ilc"]


@dataclass
class ILCResult:
    """The outcome of :func:`run_ilc` (the content of ``ilc.json``) and the output folder."""

    report: dict
    out_dir: Path
    resumed: bool = False


def fingerprint(scenario: Scenario) -> str:
    """A hash of the scenario's settings, without where it came from and how rollouts run."""
    data = scenario_to_dict(scenario)
    data.pop("source", None)
    data["ilc"].pop("executor", None)
    data["ilc"].pop("workers", None)
    text = json.dumps(data, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def executor_settings(scenario: Scenario, executor: str | None, workers: int | None) -> tuple[str, int]:
    """(executor, workers): the arguments, else the scenario's ``ilc`` settings; checked like
    the settings (raises ScenarioError)."""
    settings = scenario.ilc
    kind = executor or settings.executor
    n_workers = settings.workers if workers is None else workers
    for name, reason in dataclasses.replace(settings, executor=kind, workers=n_workers).problems():
        if name in ("executor", "workers"):
            raise ScenarioError(f"{scenario.name}: {name}: {reason}")
    return kind, n_workers


def planned_rollouts(settings: ILCSettings, parts: tuple[str, ...], n: int) -> int:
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


def _save(out: Path, state: Checkpoint, n: int) -> None:
    """history.csv and checkpoint.json, one set (the checkpoint names the history's rows)."""
    with OutputSet(out, "ilc", legacy=is_ilc_file) as outputs:
        write_state(outputs.path, state, n)


def _resumed(path: Path, scenario: Scenario, settings: ILCSettings, parts, stamp: str, n: int) -> Checkpoint:
    """The checkpoint at ``path``, checked to belong to ``scenario``."""
    state = read_checkpoint(path)
    if state.fingerprint != stamp:
        raise ILCError(
            f"{path}: an ILC run of {state.scenario!r} with different settings (fingerprint "
            f"{state.fingerprint}, {scenario.name}'s is {stamp})",
            hint="resume it with the scenario and settings it started with, or choose another --out",
        )
    widths = {len(r.theta) for r in state.records}
    dimension = (state.optimizer or {}).get("dimension", n + 2)
    if state.phases != phases(settings, parts) or widths - {n + 2} or dimension != n + 2:
        raise ILCError(
            f"{path}: the checkpoint's phases or θ size do not fit {scenario.name} "
            f"(phases {state.phases}, θ of {sorted(widths) or dimension} for {n + 2})",
            hint=RESTART_HINT,
        )
    _check_history(path.with_name("history.csv"), state, n)
    return state


def _check_history(history: Path, state: Checkpoint, n: int) -> None:
    """history.csv beside a checkpoint must be the one written with it (the two are one set):
    anything else means the folder was changed since, and resuming would extend a history that
    does not describe the run."""
    expected = history_csv(state.records, n).encode()
    problem = None
    if not history.is_file():
        problem = "missing (it is written with the checkpoint)" if not history.exists() else "not a file"
    elif history.stat().st_size != len(expected) or history.read_bytes() != expected:
        problem = f"does not agree with checkpoint.json ({len(state.records)} rollouts)"
    if problem:
        raise ILCError(
            f"{history}: {problem}; the folder was changed since drake-cable wrote it", hint=RESTART_HINT
        )


def _finished_report(out: Path) -> dict | None:
    path = out / "ilc.json"
    if not path.exists():
        return None
    try:
        report = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ILCError(f"{path}: not a readable report ({str(exc)[:120]})", hint=RESTART_HINT) from None
    if not isinstance(report, dict) or "best_theta" not in report:
        raise ILCError(f"{path}: not an ILC report", hint=RESTART_HINT)
    return report


def _start_or_resume(out: Path, scenario: Scenario, settings: ILCSettings, parts, resume: bool, n: int):
    """(state, resumed, finished report or None)."""
    path = out / "checkpoint.json"
    stamp = fingerprint(scenario)
    if path.exists() or path.is_symlink():
        if not resume:
            raise ILCError(
                f"{out} already holds an ILC run",
                hint="pass --resume to continue it, or choose another --out",
            )
        state = _resumed(path, scenario, settings, parts, stamp, n)
        if state.finished:
            report = _finished_report(out)
            if report is not None:
                return state, True, report
        return state, True, None
    if resume:
        raise ILCError(f"{out}: no ILC run to resume (no checkpoint.json)", hint="drop --resume to start one")
    state = Checkpoint(
        fingerprint=stamp,
        scenario=scenario.name,
        phases=phases(settings, parts),
        normalizer={"mode": settings.performance.normalization, "parts": list(parts), "values": {}},
    )
    return state, False, None


def run_ilc(
    scenario: Scenario,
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
        scenario: the scenario (its ``ilc`` section holds the settings).
        out_dir: output folder; it holds checkpoint.json, history.csv, ilc.json, traces, plots.
        resume: continue the run found in ``out_dir`` (required if there is one; an error if
            there is none).
        executor, workers, address: override ``scenario.ilc.executor`` / ``workers``; a Dask
            scheduler address (None: a private local cluster on 127.0.0.1).
        progress: show a progress bar (iteration, rollouts done, best P).
        animation: write rollout_best/animation.html.
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(
            f"scenario: expected a Scenario (drake_cable.scenario.load_scenario), got {type(scenario).__name__}"
        )
    scenario.check()
    settings = scenario.ilc
    kind, n_workers = executor_settings(scenario, executor, workers)
    robot = load_robot(scenario.robot_path())
    n = robot.n
    parts = ("E", "C", "D") if robot.p else ("E", "C")
    theta0 = scenario.theta0(n)
    if not np.all(np.isfinite(theta0)):
        raise ScenarioError(
            f"{scenario.name}: theta: the ILC needs a finite θ₀ (β > 0), got {theta0.tolist()}"
        )
    lower, upper = settings.bounds(n)
    out = prepare_folder(
        out_dir, "ilc", is_ilc_file
    )  # before any rollout: a bad folder must not cost the run
    state, resumed, finished = _start_or_resume(out, scenario, settings, parts, resume, n)
    if finished is not None:
        return ILCResult(finished, out, resumed=True)
    bar = None
    if progress:
        bar = tqdm(
            total=planned_rollouts(settings, parts, n),
            initial=len(state.records),
            desc=f"ILC {scenario.name}",
            unit="rollout",
        )
    wall0 = time.perf_counter()
    pool = None
    try:
        while state.phase_index < len(state.phases):
            phase = state.phases[state.phase_index]
            iterations = settings.pre_iterations if phase.startswith("pre_") else None
            if state.optimizer is None:
                opt = make_optimizer(settings, theta0, lower, upper, iterations)
            else:
                opt = optimizer_from_state(state.optimizer)
            if phase == "main":
                normalizer = Normalizer.from_state_dict(state.normalizer)
                if settings.performance.normalization == "separate":
                    normalizer = Normalizer("separate", parts, dict(state.pre_minima))
            else:
                normalizer = None
            weights = phase_weights(settings, parts, phase)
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
                    state.records.append(base.scored(phase="theta0", iteration=0, index=0, P=math.nan))
                    normalizer.observe(base.parts, base.success)
                    if not normalizer.ready():
                        raise ILCError(
                            f"the θ₀ rollout failed ({base.failure_reason}): no baseline to normalise by"
                        )
                records = pool.map(thetas)
                if normalizer is not None:
                    for t, rec in zip(thetas, records):  # the θ₀ baseline first, then the rest
                        if normalizer.mode == "baseline" and np.array_equal(t, theta0):
                            normalizer.observe(rec.parts, rec.success)
                    for rec in records:
                        if normalizer.mode == "running_min":
                            normalizer.observe(rec.parts, rec.success)
                    if normalizer.mode == "baseline" and not normalizer.ready():
                        raise ILCError("the θ₀ rollout failed: no baseline to normalise by")
                scores = [score(r.parts, r.success, weights, normalizer) for r in records]
                opt.tell(thetas, scores)
                it = opt.iteration
                for i, (rec, s) in enumerate(zip(records, scores)):
                    state.records.append(rec.scored(phase=phase, iteration=it, index=i, P=s))
                state.iterations.append(
                    {
                        "phase": phase,
                        "iteration": it,
                        "evaluations": len(thetas),
                        "best_P": opt.best_score,
                        "best_theta": None if opt.best_theta is None else opt.best_theta.tolist(),
                        "iteration_best_P": min(scores),
                    }
                )
                state.optimizer = opt.state_dict()
                if normalizer is not None and phase == "main":
                    state.normalizer = normalizer.state_dict()
                state.wall_time_s += time.perf_counter() - wall0
                wall0 = time.perf_counter()
                _save(out, state, n)
                if bar is not None:
                    bar.update(len(thetas))
                    bar.set_postfix_str(f"{phase} it {it} best P {opt.best_score:.4g}")
            if phase.startswith("pre_"):
                best = min(
                    (r.parts[phase[4:]] for r in state.records if r.phase == phase and r.success),
                    default=math.nan,
                )
                if not math.isfinite(best):
                    raise ILCError(f"preliminary run {phase}: every rollout failed")
                state.pre_minima[phase[4:]] = best
            state.phase_index += 1
            state.optimizer = None
            _save(out, state, n)
    finally:
        if pool is not None:
            pool.close()
        if bar is not None:
            bar.close()
    state.wall_time_s += time.perf_counter() - wall0
    replays, replay_robot = replay(scenario, state, theta0)
    state.finished = True
    with OutputSet(out, "ilc", legacy=is_ilc_file) as outputs:  # the outputs, the finished checkpoint
        report = write_outputs(
            outputs.path, scenario, state, theta0, replays, replay_robot, settings, kind, n_workers, animation
        )
        write_state(outputs.path, state, n)
    return ILCResult(report, out, resumed)
