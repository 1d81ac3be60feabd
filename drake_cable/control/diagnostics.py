"""The reactive controller's diagnostics vector and its status codes (one definition each).

:data:`ControllerDiagnostics` is a ``pydrake.common.containers.namedview`` over the vector the
controller outputs every tick (and over the columns of a trace: ``ControllerDiagnostics(
trace["diagnostics"].T).tick_time`` is the column of tick times). Avoidance terms fill their
own entries by name (see :class:`~drake_cable.control.avoidance.AvoidanceResult`).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from pydrake.common.containers import namedview

__all__ = [
    "DIAGNOSTIC_FIELDS",
    "DIAGNOSTIC_INDEX",
    "FAILED",
    "FIELD",
    "GEOMETRY",
    "INFEASIBLE",
    "NONFINITE",
    "OK",
    "STATUS_NAMES",
    "TIMING_FIELDS",
    "ControllerDiagnostics",
    "new_diagnostics",
]

#: Status codes of a tick.
OK, INFEASIBLE, FAILED, NONFINITE, GEOMETRY = 0, 1, 2, 3, 4
STATUS_NAMES = {
    OK: "ok",
    INFEASIBLE: "infeasible",
    FAILED: "solver failure",
    NONFINITE: "non-finite input",
    GEOMETRY: "undefined cable geometry",
}

#: Names of the entries of the diagnostics vector, in order.
DIAGNOSTIC_FIELDS = (
    "status",  # 0 ok, 1 infeasible QP, 2 solver failure, 3 non-finite input, 4 undefined cable geometry
    "solver_flag",  # the backend's raw exit flag
    "solve_time",  # s, QP solve alone (wall clock)
    "tick_time",  # s, the whole tick (wall clock)
    "manipulability",  # K(q) (NaN if the term is off)
    "delta_min",  # m, smallest cable-link distance (NaN if off)
    "interference_weight",  # w(q) of the interference term (0 if off)
    "joint_limit_margin",  # worst margin to a joint limit (NaN if off)
    "hard_rows_active",  # number of hard rows imposed
    "qp_iterations",
    "eom_residual",  # max |M q̈ + C + G − B a| of the solution
    "tracking_error",  # m, ‖e‖ of the position part
    "orientation_error",  # rad, ‖e_o‖ of the rotation-vector part (NaN for position spaces)
)
#: Entries that are wall-clock timings (left out when runs are compared for determinism).
TIMING_FIELDS = ("solve_time", "tick_time")
#: Entries that are NaN unless their term (or space) is there.
_NAN_FIELDS = ("manipulability", "delta_min", "joint_limit_margin", "orientation_error")

ControllerDiagnostics = namedview("ControllerDiagnostics", DIAGNOSTIC_FIELDS)
#: The index of each entry (``diag[FIELD.tick_time]``): the controller's tick writes by index,
#: which costs a fraction of a named view's attribute setter; readers use the named view.
FIELD = SimpleNamespace(**{name: i for i, name in enumerate(DIAGNOSTIC_FIELDS)})

#: The same as a dict (name → index), for writing entries named at run time.
DIAGNOSTIC_INDEX = dict(vars(FIELD))

_FRESH = np.zeros(len(DIAGNOSTIC_FIELDS))
_FRESH[[getattr(FIELD, name) for name in _NAN_FIELDS]] = np.nan


def new_diagnostics() -> np.ndarray:
    """A fresh diagnostics vector (plain array, indexed by :data:`FIELD`): zeros, NaN where a
    term is absent."""
    return _FRESH.copy()
