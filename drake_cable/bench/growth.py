"""``bench growth``: how the part of a control tick that is not the QP solve grows with the number
of joints n and of cables m (issue 14, goal 5).

On the synthetic chains of :mod:`drake_cable.bench.growth_robots` (each written as a model file
and run from a scenario, as a user would), two sweeps: n ∈ :data:`N_SWEEP` with m =
:data:`M_FIXED` cables, and m ∈ :data:`M_SWEEP` with n = :data:`N_FIXED` joints. Each robot runs a
short closed loop: a spherical helix of :data:`HELIX_RADIUS` (one turn about z, rising as much)
with the generic controller of a first run (:func:`~drake_cable.first_run.generic_controller`:
100 Hz, the manipulability term, the null-space damping / posture term, the damped
pseudo-inverse). From the tick and QP-solve times the controller records (wall clock per tick,
:class:`~drake_cable.control.diagnostics.ControllerDiagnostics`), d = tick p50 − QP p50 is the
tick's own cost: kinematics, model terms, avoidance terms, the QP's assembly, Python glue.

Every robot is built once and its loop run once to warm up, then ``repeats`` times, the robots visited in turn on
every pass so that a change of the machine's load falls on all of them alike. Fits
(:func:`fit_growth`), on the median of d over the repeats (ranges are reported too):

* against n: d ≈ a + b n + c n² (least squares) and the log-log slope k_n of d against n;
* against m: d ≈ a + b m and the log-log slope k_m.

The log-log slope is that of a least-squares line through (log size, log d) over the whole sweep,
and ``end slope`` that of the last two sizes (the growth where it is largest). The verdict "no worse
than linear in m and quadratic in n" is k_m ≤ 1 + :data:`SLOPE_TOLERANCE` and k_n ≤ 2 +
:data:`SLOPE_TOLERANCE` (a fixed cost a > 0 only lowers a log-log slope, so a cost that grows as
mᵖ has k_m ≤ p). Wall-clock on a possibly shared machine: the figures come with the loop-speed
figure.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from drake_cable.bench.growth_robots import write_growth_model
from drake_cable.bench.timing import format_table, span
from drake_cable.closed_loop import build_closed_loop
from drake_cable.control.diagnostics import ControllerDiagnostics
from drake_cable.first_run import generic_controller
from drake_cable.model.robot import load_robot
from drake_cable.run_loop import simulate
from drake_cable.scenario import parse_scenario

__all__ = [
    "HELIX_RADIUS",
    "INTERFERENCE_BUFFER",
    "INTERFERENCE_HARD_LIMIT",
    "M_FIXED",
    "M_SWEEP",
    "N_FIXED",
    "N_SWEEP",
    "QUICK_SWEEPS",
    "SLOPE_TOLERANCE",
    "bench_growth",
    "avoidance_settings",
    "fit_growth",
    "format_growth",
    "growth_scenario",
    "summarize_growth",
]

N_SWEEP = (3, 6, 12, 18, 24)
#: Cables of the n sweep: the fewest that hold the 24-joint chain (one group of four per 3 joints).
M_FIXED = 32
M_SWEEP = (4, 8, 16, 32, 52, 76)
N_FIXED = 3
#: ``--quick``: small sweeps (for a smoke run and the tests).
QUICK_SWEEPS = {"n": ((3, 6), 8), "m": ((4, 8), 3)}
#: The helix's radius and rise [m].
HELIX_RADIUS = 0.005
#: ``--avoidance``: the interference term's buffer and hard limit [m] (non-neighbour links of the
#: chain are about one link length, 0.1 m, apart).
INTERFERENCE_BUFFER = 0.02
INTERFERENCE_HARD_LIMIT = 0.01
#: Noise allowance on the log-log slopes of the verdict.
SLOPE_TOLERANCE = 0.1


def avoidance_settings(n: int) -> dict:
    """``--avoidance``: the joint-limit term on every joint, and the interference term on every
    pair of links that are not neighbours (n(n−1)/2 − (n−1) pairs; the cables attach at link ends,
    where the next link starts, so cable-link pairs would be at distance 0)."""
    pairs = [[f"link{i + 1}", f"link{j + 1}"] for i in range(n) for j in range(i + 2, n)]
    section = {"joint_limits": {"enabled": True}}
    section["interference"] = {
        "enabled": True,
        "body_pairs": pairs,
        "buffer": INTERFERENCE_BUFFER,
        "hard_limit": INTERFERENCE_HARD_LIMIT,
        "hard_band": INTERFERENCE_HARD_LIMIT,
    }
    return section


def growth_scenario(model_path: str | Path, duration: float, avoidance: bool = False) -> str:
    """The scenario text of a growth run on the model file ``model_path`` (module docstring);
    ``avoidance``: with :func:`avoidance_settings` as well."""
    robot = load_robot(model_path)
    controller = generic_controller(robot)
    if avoidance:
        controller.update(avoidance_settings(robot.n))
    scenario = {
        "name": f"growth_{robot.name}",
        "robot": str(Path(model_path).resolve()),
        "trajectory": {
            "shape": "spherical_helix",
            "duration": float(duration),
            "radius": HELIX_RADIUS,
            "height": HELIX_RADIUS,
            "turns": 1,
            "plane": "xy",
        },
        "controller": controller,
        "theta": {"alpha": 1.0e-6, "beta": 0.0},
    }
    return yaml.safe_dump(scenario, sort_keys=False)


def _loglog(x, y) -> float:
    return float(np.polyfit(np.log(np.asarray(x, float)), np.log(np.asarray(y, float)), 1)[0])


def fit_growth(sizes, values, degree: int) -> dict:
    """Fits of ``values`` (d [any unit]) against ``sizes``: the polynomial of ``degree``
    (coefficients a, b[, c], constant first), the log-log slope over the whole sweep and that of
    its last two sizes (``end_slope``)."""
    x = np.asarray(sizes, dtype=float)
    y = np.asarray(values, dtype=float)
    if len(x) < 2 or len(x) != len(y) or np.any(x <= 0) or np.any(y <= 0):
        raise ValueError("fit_growth: needs at least two positive (size, value) pairs")
    coefficients = np.polynomial.polynomial.polyfit(x, y, min(degree, len(x) - 1))
    order = np.argsort(x)
    return {
        "coefficients": [float(c) for c in coefficients],
        "loglog_slope": _loglog(x, y),
        "end_slope": _loglog(x[order[-2:]], y[order[-2:]]),
    }


def _robots(sweeps) -> list[tuple[str, int, int]]:
    (ns, m_fixed), (ms, n_fixed) = sweeps["n"], sweeps["m"]
    return [("n", n, m_fixed) for n in ns] + [("m", n_fixed, m) for m in ms]


def bench_growth(
    repeats: int = 3, duration: float = 2.0, sweeps=None, folder=None, avoidance: bool = False
) -> list[dict]:
    """One row per sweep, robot and run: n, m, the run's tick and QP-solve p50 [ms] and
    d = tick − QP [ms] (module docstring). ``sweeps``: {"n": (ns, m), "m": (ms, n)} (default the
    full sweeps); ``folder``: where the model files go (default a temporary folder)."""
    sweeps = sweeps or {"n": (N_SWEEP, M_FIXED), "m": (M_SWEEP, N_FIXED)}
    with tempfile.TemporaryDirectory() as tmp:
        where = Path(folder or tmp)
        built = {}
        for _sweep, n, m in _robots(sweeps):
            if (n, m) not in built:
                path = write_growth_model(n, m, where)
                text = growth_scenario(path, duration, avoidance)
                built[(n, m)] = build_closed_loop(parse_scenario(text, str(where / f"growth_n{n}_m{m}.yaml")))
        samples = {key: [] for key in built}
        for loop in built.values():  # a warm-up run each: first-call costs out of the figures
            simulate(loop)
        for _ in range(repeats):
            for key, loop in built.items():
                t0 = time.perf_counter()
                result = simulate(loop)
                wall = time.perf_counter() - t0
                diag = ControllerDiagnostics(result.trace["diagnostics"].T)
                tick = float(np.median(diag.tick_time)) * 1e3
                qp = float(np.median(diag.solve_time)) * 1e3
                samples[key].append((tick, qp, wall, bool(result.summary["success"])))
        for loop in built.values():
            loop.close()
    rows = []
    for sweep, n, m in _robots(sweeps):
        for run, (tick, qp, wall, success) in enumerate(samples[(n, m)]):
            rows.append(
                {
                    "sweep": sweep,
                    "n": n,
                    "m": m,
                    "run": run + 1,
                    "tick_p50_ms": tick,
                    "qp_p50_ms": qp,
                    "d_ms": tick - qp,
                    "wall_s": wall,
                    "success": success,
                }
            )
    return rows


def summarize_growth(rows: list[dict]) -> dict:
    """Per sweep: a table (one line per robot: ranges over the runs of tick, QP and d p50s) and the
    fits of the median d against the swept size (n: degree 2, m: degree 1), with the verdict."""
    out = {}
    for sweep, degree, limit in (("n", 2, 2.0), ("m", 1, 1.0)):
        mine = [r for r in rows if r["sweep"] == sweep]
        if not mine:
            continue
        table, sizes, medians = [], [], []
        for n, m in dict.fromkeys((r["n"], r["m"]) for r in mine):
            runs = [r for r in mine if (r["n"], r["m"]) == (n, m)]
            d = [r["d_ms"] for r in runs]
            sizes.append(n if sweep == "n" else m)
            medians.append(float(np.median(d)))
            table.append(
                {
                    "robot": f"n={n} m={m}",
                    "runs": len(runs),
                    "tick_p50_ms": span(r["tick_p50_ms"] for r in runs),
                    "qp_p50_ms": span(r["qp_p50_ms"] for r in runs),
                    "tick_minus_qp_ms": span(d),
                    "d_median_ms": f"{medians[-1]:.3g}",
                    "tracked": "yes" if all(r["success"] for r in runs) else "no",
                }
            )
        fit = fit_growth(sizes, medians, degree) if len(sizes) >= 2 else None
        verdict = None
        if fit is not None:
            verdict = fit["loglog_slope"] <= limit + SLOPE_TOLERANCE
        out[sweep] = {"table": table, "fit": fit, "limit": limit, "within_goal": verdict}
    return out


def _fit_line(sweep: str, part: dict) -> str:
    fit = part["fit"]
    if fit is None:
        return f"{sweep}: one size only, no fit"
    names = ("a", "b", "c")
    poly = " + ".join(
        f"{c:.3g}{'' if i == 0 else ' ' + sweep if i == 1 else ' ' + sweep + '²'}"
        for i, c in enumerate(fit["coefficients"])
    )
    verdict = "within" if part["within_goal"] else "NOT within"
    word = "quadratic" if sweep == "n" else "linear"
    return (
        f"d against {sweep}: d ≈ {poly} ms ({', '.join(names[: len(fit['coefficients'])])}); log-log slope "
        f"{fit['loglog_slope']:.2f} (end slope {fit['end_slope']:.2f}); goal no worse than {word} in {sweep} "
        f"(slope ≤ {part['limit']:g} + {SLOPE_TOLERANCE:g}): {verdict}"
    )


def format_growth(summary: dict, title: str) -> str:
    """The tables and fit lines of :func:`summarize_growth` as text (``title`` first)."""
    lines = [title]
    for sweep, part in summary.items():
        fixed = "m" if sweep == "n" else "n"
        lines += [
            "",
            format_table(
                part["table"], f"sweep of {sweep} ({fixed} fixed): p50s per run, ranges over the runs", "ms"
            ),
        ]
        lines.append(_fit_line(sweep, part))
    return "\n".join(lines)
