"""Cable-length commands from the controller's actuation (TCST 2023 §IV.C, hardware mode), free of
the systems framework so that it can be tested alone.

The reactive controller computes an actuation a* = [f; τ] (cable tensions [N], joint efforts
[N or N·m]). Position-controlled winches need cable **lengths**, so a* is turned into the lengths
the cables should have one control period later: from the measured state (q_k, q̇_k) the robot's
forward dynamics

    M(q) q̈ = B(q) a* − C(q, q̇) − G(q)        (a* held over the period)

is integrated over one period T with classical RK4 (``substeps`` equal steps), and

    l_cmd = s₁(q_{k+1})

are the commanded lengths. The commands are then limited (:func:`limit_lengths`): each length
moves at most ``max_length_rate``·T per period. The actuation is clipped to the robot's bounds
first (:func:`clip_actuation`), and the clipped a* is the one integrated and sent as feed-forward.

All vectors are in the robot model's coordinate order (``CableRobot``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_cable.model.robot import CableRobot

__all__ = [
    "LengthCommand",
    "clip_actuation",
    "forward_dynamics_acceleration",
    "forward_dynamics_step",
    "length_command",
    "limit_lengths",
]


def forward_dynamics_acceleration(
    robot: CableRobot, q: np.ndarray, v: np.ndarray, a: np.ndarray
) -> np.ndarray:
    """q̈ = M(q)⁻¹ (B(q) a − C(q, q̇) − G(q)) (n,), model order, with B a = −Lᵀ f + A τ (the
    cables pull only, as on the plant: f ≤ 0 applies nothing)."""
    m = robot.m
    M = robot.mass_matrix(q)  # sets q once; the other plant terms reuse it
    rhs = robot.cable_generalized_force(q, a[:m]) - robot.bias(q, v) - robot.gravity(q)
    if robot.p:
        rhs[robot.actuated_coordinates] += a[m:]
    return np.linalg.solve(M, rhs)


def forward_dynamics_step(
    robot: CableRobot, q, v, a, duration: float, substeps: int = 2
) -> tuple[np.ndarray, np.ndarray]:
    """(q, q̇) after ``duration`` [s] under the constant actuation ``a``, by RK4 with ``substeps``
    equal steps (4·substeps evaluations of M, C, G, B)."""
    if substeps < 1:
        raise ValueError(f"substeps must be >= 1, got {substeps}")
    q = np.array(q, dtype=float)
    v = np.array(v, dtype=float)
    a = np.asarray(a, dtype=float)
    h = float(duration) / substeps
    for _ in range(substeps):
        k1v = forward_dynamics_acceleration(robot, q, v, a)
        k1q = v
        k2q = v + 0.5 * h * k1v
        k2v = forward_dynamics_acceleration(robot, q + 0.5 * h * k1q, k2q, a)
        k3q = v + 0.5 * h * k2v
        k3v = forward_dynamics_acceleration(robot, q + 0.5 * h * k2q, k3q, a)
        k4q = v + h * k3v
        k4v = forward_dynamics_acceleration(robot, q + h * k3q, k4q, a)
        q = q + (h / 6.0) * (k1q + 2.0 * k2q + 2.0 * k3q + k4q)
        v = v + (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
    return q, v


def clip_actuation(a, a_min, a_max) -> tuple[np.ndarray, bool]:
    """a clipped to [a_min, a_max] (non-finite entries replaced by the nearest finite bound, or 0);
    returns (a, whether anything changed)."""
    a = np.asarray(a, dtype=float)
    safe = np.where(
        np.isfinite(a), a, np.where(np.isfinite(a_min), a_min, np.where(np.isfinite(a_max), a_max, 0.0))
    )
    out = np.clip(safe, a_min, a_max)
    return out, bool(np.any(out != a))


def limit_lengths(lengths, previous, max_step: float) -> tuple[np.ndarray, bool]:
    """``lengths`` with each change from ``previous`` clipped to ±``max_step`` [m]; returns
    (lengths, whether any was clipped)."""
    lengths = np.asarray(lengths, dtype=float)
    previous = np.asarray(previous, dtype=float)
    out = previous + np.clip(lengths - previous, -max_step, max_step)
    return out, bool(np.any(np.abs(lengths - previous) > max_step))


@dataclass
class LengthCommand:
    """One period's command (model order).

    Attributes:
        lengths: (m,) commanded cable lengths l_cmd [m] (after the rate limit).
        tensions: (m,) feed-forward tensions [N] (a*'s f, clipped to the bounds).
        efforts: (p,) joint efforts [N or N·m] (a*'s τ, clipped to the bounds).
        q_next, v_next: (n,) the predicted state one period ahead.
        limited: the actuation bounds or the rate limit changed the command.
    """

    lengths: np.ndarray
    tensions: np.ndarray
    efforts: np.ndarray
    q_next: np.ndarray
    v_next: np.ndarray
    limited: bool


def length_command(
    robot: CableRobot,
    q,
    v,
    a,
    period: float,
    *,
    previous_lengths,
    max_length_rate: float,
    substeps: int = 2,
    bounds: tuple[np.ndarray, np.ndarray] | None = None,
) -> LengthCommand:
    """The command of one control period from the state estimate (q, q̇) and the actuation a*
    (see the module docstring).

    Args:
        robot: the controller's robot model.
        q, v: (n,) state estimate at the tick [rad or m, rad/s or m/s].
        a: (m+p,) the controller's actuation a* = [f; τ].
        period: control period T [s].
        previous_lengths: (m,) the previous command (or the measured lengths before the first).
        max_length_rate: rate limit [m/s].
        substeps: RK4 substeps.
        bounds: (a_min, a_max); default ``robot.actuation_bounds()``.
    """
    a_min, a_max = robot.actuation_bounds() if bounds is None else bounds
    a, clipped = clip_actuation(a, a_min, a_max)
    q_next, v_next = forward_dynamics_step(robot, q, v, a, period, substeps)
    raw = robot.cable_lengths(q_next)
    lengths, rate_limited = limit_lengths(raw, previous_lengths, max_length_rate * period)
    if not np.all(np.isfinite(lengths)):  # undefined geometry: keep the previous command
        lengths, rate_limited = np.asarray(previous_lengths, dtype=float).copy(), True
    m = robot.m
    return LengthCommand(lengths, a[:m].copy(), a[m:].copy(), q_next, v_next, clipped or rate_limited)
