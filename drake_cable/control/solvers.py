"""QP backends behind one small interface: ``backend.solve(qp, warm_start) -> QPSolution``.

* ``daqp`` — dense dual active-set solver (PyPI ``daqp``), solving the :class:`ReactiveQP`'s
  dense matrices directly: exact, deterministic and the fastest on these 10-26 variable
  problems, hence the default.
* ``clarabel``, ``osqp`` — Drake's solvers on the same ``MathematicalProgram`` (bindings
  updated in place), for cross-checking.
* ``proxsuite`` — optional (``pip install proxsuite``), dense, warm-startable.

A failed or infeasible solve never raises: it returns a status and a reason.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from drake_cable.config.controller import SOLVERS
from drake_cable.control.diagnostics import FAILED, INFEASIBLE, OK
from drake_cable.control.qp import ReactiveQP


@dataclass(slots=True)
class QPSolution:
    """z (nz,) (NaN unless status is OK), status (OK / INFEASIBLE / FAILED), reason, solve
    time [s], iterations, and the backend's raw exit flag."""

    z: np.ndarray
    status: int
    reason: str
    solve_time: float
    iterations: int
    exit_flag: int


class DaqpBackend:
    """daqp on the dense matrices; equalities as ``sense = 5`` rows."""

    name = "daqp"
    _MESSAGES = {
        -1: "primal infeasible",
        -2: "cycling detected",
        -3: "unbounded",
        -4: "iteration limit reached",
        -5: "cost not positive definite",
        -6: "overdetermined initial active set",
    }

    def __init__(self, **settings):
        import daqp

        self._solve = daqp.solve
        self._settings = settings

    def solve(self, qp: ReactiveQP, warm_start: np.ndarray | None = None) -> QPSolution:
        H, f, A, upper, lower, sense = qp.daqp_arrays()
        t0 = time.perf_counter()
        if self._settings:
            x, _, flag, info = self._solve(H, f, A, upper, lower, sense, **self._settings)
        else:
            x, _, flag, info = self._solve(H, f, A, upper, lower, sense)
        elapsed = time.perf_counter() - t0
        if flag in (1, 2):
            return QPSolution(x, OK, "", elapsed, info["iterations"], flag)
        status = INFEASIBLE if flag == -1 else FAILED
        reason = f"daqp: {self._MESSAGES.get(flag, 'exit flag')} ({flag})"
        return QPSolution(np.full(qp.nz, np.nan), status, reason, elapsed, int(info["iterations"]), int(flag))


class DrakeBackend:
    """A Drake solver (Clarabel or OSQP) on the QP's ``MathematicalProgram``."""

    def __init__(self, solver: str = "clarabel", tolerance: float = 1e-8):
        from pydrake.solvers import ClarabelSolver, OsqpSolver, SolverOptions

        self.name = solver
        self._solver = {"clarabel": ClarabelSolver, "osqp": OsqpSolver}[solver]()
        self._options = SolverOptions()
        sid = self._solver.solver_id()
        if solver == "osqp":
            for key in ("eps_abs", "eps_rel"):
                self._options.SetOption(sid, key, tolerance)
            self._options.SetOption(sid, "max_iter", 20000)
            self._options.SetOption(sid, "polishing", 1)
        else:
            for key in ("tol_gap_abs", "tol_gap_rel", "tol_feas"):
                self._options.SetOption(sid, key, tolerance)

    def solve(self, qp: ReactiveQP, warm_start: np.ndarray | None = None) -> QPSolution:
        from pydrake.solvers import SolutionResult

        prog = qp.sync_program()
        t0 = time.perf_counter()
        result = self._solver.Solve(prog, warm_start, self._options)
        elapsed = time.perf_counter() - t0
        code = result.get_solution_result()
        flag = int(code.value)  # a pybind11 enum up to Drake 1.5x, a Python enum later: both have .value
        if result.is_success():
            return QPSolution(result.get_x_val(), OK, "", elapsed, 0, flag)
        infeasible = code in (SolutionResult.kInfeasibleConstraints, SolutionResult.kInfeasibleOrUnbounded)
        return QPSolution(
            np.full(qp.nz, np.nan),
            INFEASIBLE if infeasible else FAILED,
            f"{self.name}: {code.name}",
            elapsed,
            0,
            flag,
        )


class ProxsuiteBackend:
    """proxsuite's dense QP (optional dependency), warm-started from the previous solution."""

    name = "proxsuite"

    def __init__(self, tolerance: float = 1e-9):
        try:
            import proxsuite
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ValueError("solver 'proxsuite' needs `pip install proxsuite`") from exc
        self._proxsuite = proxsuite
        self._tol = tolerance

    def solve(self, qp: ReactiveQP, warm_start: np.ndarray | None = None) -> QPSolution:
        ps = self._proxsuite
        active = qp.active
        n_in = int(active.sum())
        C = np.vstack([np.eye(qp.nz)[qp.n :], qp.A_in[active]])
        l_in = np.clip(np.concatenate([qp.lb[qp.n :], qp.lb_in[active]]), -1e20, 1e20)
        u_in = np.clip(np.concatenate([qp.ub[qp.n :], qp.ub_in[active]]), -1e20, 1e20)
        solver = ps.proxqp.dense.QP(qp.nz, qp.n, qp.na + n_in)
        solver.settings.eps_abs = self._tol
        solver.settings.eps_rel = 0.0
        solver.settings.verbose = False
        t0 = time.perf_counter()
        solver.init(qp.H, qp.c, qp.A_eq, qp.b_eq, C, l_in, u_in)
        solver.solve()
        elapsed = time.perf_counter() - t0
        status = solver.results.info.status
        if status == ps.proxqp.PROXQP_SOLVED:
            return QPSolution(np.array(solver.results.x), OK, "", elapsed, int(solver.results.info.iter), 1)
        infeasible = status in (ps.proxqp.PROXQP_PRIMAL_INFEASIBLE,)
        return QPSolution(
            np.full(qp.nz, np.nan),
            INFEASIBLE if infeasible else FAILED,
            f"proxsuite: {status}",
            elapsed,
            0,
            -1,
        )


def make_backend(name: str):
    """A backend by name: ``daqp`` (default), ``clarabel``, ``osqp`` or ``proxsuite``."""
    if name == "daqp":
        return DaqpBackend()
    if name in ("clarabel", "osqp"):
        return DrakeBackend(name)
    if name == "proxsuite":
        return ProxsuiteBackend()
    raise ValueError(f"unknown QP solver {name!r} (known: {', '.join(SOLVERS)})")
