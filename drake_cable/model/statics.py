"""Static actuation: the actuation that holds a robot at rest."""

from __future__ import annotations

import numpy as np
from pydrake.solvers import ClarabelSolver, MathematicalProgram

from drake_cable.errors import CableGeometryError
from drake_cable.model.robot import CableRobot


def minimum_norm_actuation(robot: CableRobot, q) -> np.ndarray | None:
    """The minimum-norm a with B(q) a = G(q) and a_min ≤ a ≤ a_max, or None if infeasible.

    Holding q at rest needs M q̈ + C + G = B a with q̈ = 0, q̇ = 0, i.e. B a = G. Solved as a
    small QP (Clarabel); used for initial tensions and as a test oracle.
    """
    B = robot.actuation_matrix(q)
    G = robot.gravity(q)
    a_min, a_max = robot.actuation_bounds()
    prog = MathematicalProgram()
    a = prog.NewContinuousVariables(B.shape[1], "a")
    prog.AddQuadraticCost(2.0 * np.eye(B.shape[1]), np.zeros(B.shape[1]), a, is_convex=True)
    prog.AddLinearEqualityConstraint(B, G, a)
    prog.AddBoundingBoxConstraint(a_min, a_max, a)
    result = ClarabelSolver().Solve(prog)
    if not result.is_success():
        return None
    return result.GetSolution(a)


def holding_actuation(robot: CableRobot, q) -> np.ndarray | None:
    """:func:`minimum_norm_actuation`, also None where a cable's geometry is undefined at q (a
    pose no cable can act on is not held): the check for poses a search visits."""
    try:
        return minimum_norm_actuation(robot, q)
    except CableGeometryError:
        return None


def static_imbalance(robot: CableRobot, q) -> float:
    """min ‖B(q) a − G(q)‖₂ over a_min ≤ a ≤ a_max [N or N·m, mixed as in G]: 0 (to the
    solver's tolerance) where the pose can be held at rest, else how much generalized force the
    best bounded actuation leaves unbalanced. Bounded least squares as a small QP (Clarabel)."""
    B = robot.actuation_matrix(q)
    G = robot.gravity(q)
    a_min, a_max = robot.actuation_bounds()
    prog = MathematicalProgram()
    a = prog.NewContinuousVariables(B.shape[1], "a")
    prog.AddQuadraticCost(2.0 * B.T @ B, -2.0 * B.T @ G, a, is_convex=True)
    prog.AddBoundingBoxConstraint(a_min, a_max, a)
    result = ClarabelSolver().Solve(prog)
    if not result.is_success():
        return float(np.linalg.norm(G))
    return float(np.linalg.norm(B @ result.GetSolution(a) - G))


def held_actuation_jacobian(robot: CableRobot, q, a, step: float = 1e-6) -> np.ndarray:
    """A = ∂q̈/∂q (n, n) [1/s²] about the rest pose q under a held actuation a, with
    q̈ = M⁻¹(B(q)a − G(q)) (velocities zero), by central differences of ``step``: the passive
    stiffness, per unit mass, that acts between two control ticks while a is held."""
    q = np.asarray(q, dtype=float)
    n = robot.n

    def accel(qq):
        return np.linalg.solve(robot.mass_matrix(qq), robot.actuation_matrix(qq) @ a - robot.gravity(qq))

    A = np.empty((n, n))
    for j in range(n):
        dq = np.zeros(n)
        dq[j] = step
        A[:, j] = (accel(q + dq) - accel(q - dq)) / (2.0 * step)
    return A


def passive_growth_rate(robot: CableRobot, q, a, step: float = 1e-6) -> float:
    """ω [1/s] of the fastest mode that grows as e^{ωt} about the rest pose q under a held
    actuation a (0 if none grows): the largest real eigenvalue of ∂q̈/∂q
    (:func:`held_actuation_jacobian`) as √λ. Between two control ticks such a mode grows by
    e^{ωT_s}; a per-tick correction with gains for a free mass holds it only while ωT_s stays
    about 1 or below (the null-space term's ``held_modes`` corrects its gains for such modes)."""
    largest = float(np.max(np.linalg.eigvals(held_actuation_jacobian(robot, q, a, step)).real))
    return float(np.sqrt(largest)) if largest > 0.0 else 0.0
