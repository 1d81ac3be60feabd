"""Run metrics: the summary numbers of one trajectory run (TCST 2023 Table IV's indicators
and more), computed from a trace.

* ``rmse``: per operational row √(mean_k e_k²): ``x, y, z`` [m] for point rows (``points[i].x``
  for stacked points); for orientation rows ``rot_x, rot_y, rot_z`` [rad], the components of the
  rotation-vector error log(R_d Rᵀ) (``robot.operational_space.error_labels``).
* ``max_tracking_error``: max_k ‖e_k‖ of the point rows [m] (None without point rows;
  ``max_orientation_error``: of the orientation rows [rad], spaces with orientation rows only).
* ``mean_cable_force_norm``: mean_k ‖f_k‖₂ [N]; ``mean_direct_actuation_norm``: mean_k ‖τ_k‖₂
  (mixed N and N·m, as in the paper), None for an MCDR.
* ``controller_time_ms``: mean, p50, p99, max of the controller's tick time (wall clock).
"""

from __future__ import annotations

import numpy as np

from drake_cable.control.diagnostics import ControllerDiagnostics
from drake_cable.control.tracking import tracking_errors as _tracking_errors


def _stat(values: np.ndarray) -> float | None:
    values = values[np.isfinite(values)]
    return None if values.size == 0 else float(values.min())


def tracking_errors(robot, x: np.ndarray, x_d: np.ndarray, rotations: np.ndarray | None) -> np.ndarray:
    """(N, r) errors e_k: x_d − x, with rotation-vector rows for the orientation rows."""
    return _tracking_errors(x, rotations, x_d, robot.operational_space.tracking_orientation)


def axis_names(robot) -> list[str]:
    return list(robot.operational_space.error_labels)


def summarize(robot, trace: dict) -> dict:
    """The metrics of one run from its trace (arrays of equal length N, one row per tick)."""
    e = trace["e"]
    a = trace["a"]
    diag = trace["diagnostics"]
    N = len(trace["t"])
    space = robot.operational_space
    summary: dict = {"ticks": N}
    if N == 0:
        summary.update(
            rmse=None,
            max_tracking_error=None,
            mean_cable_force_norm=None,
            mean_direct_actuation_norm=None,
            controller_time_ms=None,
            min_manipulability=None,
            min_cable_link_distance=None,
        )
        return summary
    names = axis_names(robot)
    summary["rmse"] = {name: float(np.sqrt(np.mean(e[:, i] ** 2))) for i, name in enumerate(names)}
    position = e[:, space.position_rows]
    summary["max_tracking_error"] = (
        float(np.max(np.linalg.norm(position, axis=1))) if len(space.position_rows) else None
    )
    if space.has_orientation:
        orientation = e[:, space.orientation_rows]
        summary["max_orientation_error"] = float(np.max(np.linalg.norm(orientation, axis=1)))
    f = a[:, : robot.m]
    summary["mean_cable_force_norm"] = float(np.mean(np.linalg.norm(f, axis=1)))
    summary["mean_direct_actuation_norm"] = (
        float(np.mean(np.linalg.norm(a[:, robot.m :], axis=1))) if robot.p else None
    )
    tick_ms = ControllerDiagnostics(diag.T).tick_time * 1e3
    solve_ms = ControllerDiagnostics(diag.T).solve_time * 1e3
    summary["controller_time_ms"] = {
        "mean": float(np.mean(tick_ms)),
        "p50": float(np.median(tick_ms)),
        "p99": float(np.percentile(tick_ms, 99)),
        "max": float(np.max(tick_ms)),
    }
    summary["qp_solve_time_ms"] = {
        "p50": float(np.median(solve_ms)),
        "p99": float(np.percentile(solve_ms, 99)),
    }
    summary["min_manipulability"] = _stat(ControllerDiagnostics(diag.T).manipulability)
    summary["min_cable_link_distance"] = _stat(ControllerDiagnostics(diag.T).delta_min)
    summary["min_joint_limit_margin"] = _stat(ControllerDiagnostics(diag.T).joint_limit_margin)
    summary["max_eom_residual"] = float(np.max(ControllerDiagnostics(diag.T).eom_residual))
    summary["ticks_with_hard_rows"] = int(np.sum(ControllerDiagnostics(diag.T).hard_rows_active > 0))
    return summary
