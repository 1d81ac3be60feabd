"""Timing helpers of the benchmarks: the machine's loop-speed figure, repeated timings, medians
and p99s, plain-text tables.

Timings are wall-clock on a possibly shared machine: always compare two things measured in
the same run, never against a number from elsewhere; the loop-speed figure printed beside
absolute times lets readers compare machines.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np


def loop_speed_figure() -> float:
    """Seconds for 10 M Python additions: the machine's speed under its current load, printed
    beside absolute times so that readers can compare machines."""
    t0 = time.perf_counter()
    s = 0
    for i in range(10_000_000):
        s += i
    return time.perf_counter() - t0


def time_calls(fn: Callable[[int], object], repeats: int, warmup: int = 50) -> np.ndarray:
    """Seconds per call of ``fn(i)`` over ``repeats`` calls (after ``warmup`` calls)."""
    for i in range(warmup):
        fn(i)
    out = np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        fn(i)
        out[i] = time.perf_counter() - t0
    return out


def stats_us(samples_s: np.ndarray) -> tuple[float, float]:
    """(median, p99) in microseconds."""
    return float(np.median(samples_s) * 1e6), float(np.percentile(samples_s, 99) * 1e6)


def format_table(rows: list[dict], title: str, unit: str = "µs") -> str:
    """A plain-text (markdown) table; tuple cells are (median, p99) pairs."""
    keys = [k for k in rows[0] if k != "robot"]
    header = ["robot"] + [f"{k} p50 / p99 [{unit}]" if isinstance(rows[0][k], tuple) else k for k in keys]
    lines = [title, " | ".join(header), " | ".join("---" for _ in header)]
    for r in rows:
        cells = [r["robot"]]
        for k in keys:
            v = r[k]
            cells.append(f"{v[0]:.3g} / {v[1]:.3g}" if isinstance(v, tuple) else str(v))
        lines.append(" | ".join(cells))
    return "\n".join(lines)


def percentiles(samples: np.ndarray, scale: float = 1.0) -> tuple[float, float]:
    """(median, p99) of ``samples`` times ``scale``."""
    samples = np.asarray(samples, dtype=float)
    return float(np.median(samples) * scale), float(np.percentile(samples, 99) * scale)


def span(values) -> str:
    """``lo-hi`` of repeated figures (one value: itself), 3 significant digits."""
    values = [float(v) for v in values]
    lo, hi = min(values), max(values)
    return f"{lo:.3g}" if np.isclose(lo, hi, rtol=5e-3) else f"{lo:.3g}-{hi:.3g}"
