"""The reactive QP (TCST 2023, the reactive QP problem), assembled from its terms.

Decision z = [q̈ (n); a (m+p)]. Cost V = g_t + α g_f + β g_a with g_t = ‖q̈ − q̈_T‖²,
g_f = aᵀ W_a a, g_a = ‖q̈ − q̈_A‖², i.e. (up to a constant, halved)

    ½ zᵀ H z + cᵀ z,  H = blkdiag((1 + β) I_n, α W_a),  c = [−(q̈_T + β q̈_A); 0].

Further cost terms (``costs``: the null-space term of :mod:`~drake_cable.control.null_space`)
add their Hessian γ NᵀN to the q̈ block of H and their gradient to c; without any, H and c are
exactly the above.

Constraints: the EoM M q̈ − B a = −C − G (n rows), bounds a_min ≤ a ≤ a_max (q̈ free), and
``max_hard_rows`` general rows lb ≤ A_in z ≤ ub for the avoidance functions' hard rows
(∇h T_s q̈ ≥ ε − ∇h q̇; an unused row is 0 with lb = −∞).

:class:`ReactiveQP` keeps one ``MathematicalProgram`` built once, with its bindings updated in
place each tick (no new program per tick), and the same matrices as dense arrays for the
backends that take them directly (see :mod:`drake_cable.control.solvers`).
"""

from __future__ import annotations

import numpy as np
from pydrake.solvers import MathematicalProgram


class ReactiveQP:
    """The reactive QP of one robot: sizes fixed at construction, data updated per tick.

    Attributes (dense data, valid after :meth:`update`):
        H (nz, nz), c (nz,): cost. A_eq (n, nz), b_eq (n,): EoM rows. lb, ub (nz,): bounds.
        A_in (k, nz), lb_in, ub_in (k,): hard rows (k = max_hard_rows); active: (k,) bool.
    """

    def __init__(self, n: int, n_actuators: int, max_hard_rows: int):
        self.n = n
        self.na = n_actuators
        self.nz = n + n_actuators
        self.max_hard_rows = max_hard_rows
        nz = self.nz
        self.H = np.zeros((nz, nz))
        self.c = np.zeros(nz)
        self.A_eq = np.zeros((n, nz))
        self.b_eq = np.zeros(n)
        self.lb = np.full(nz, -np.inf)
        self.ub = np.full(nz, np.inf)
        self.A_in = np.zeros((max_hard_rows, nz))
        self.lb_in = np.full(max_hard_rows, -np.inf)
        self.ub_in = np.full(max_hard_rows, np.inf)
        self.active = np.zeros(max_hard_rows, dtype=bool)
        self._diag = np.arange(n)
        self._dense_qq = False  # the q̈ block holds off-diagonal entries from cost terms
        # The program: built once, bindings kept and updated in place.
        self.program = MathematicalProgram()
        self.z = self.program.NewContinuousVariables(nz, "z")
        self._cost = self.program.AddQuadraticCost(np.eye(nz), np.zeros(nz), self.z, is_convex=True)
        self._eom = self.program.AddLinearEqualityConstraint(np.zeros((n, nz)), np.zeros(n), self.z)
        self._bounds = self.program.AddBoundingBoxConstraint(self.lb, self.ub, self.z)
        self._hard = (
            self.program.AddLinearConstraint(self.A_in, self.lb_in, self.ub_in, self.z)
            if max_hard_rows
            else None
        )
        self._program_stale = True

    def update(
        self, *, M, B, C, G, a_min, a_max, qdd_T, qdd_A, alpha, beta, W_a, hard_rows, costs=()
    ) -> None:
        """Write one tick's data.

        Args:
            M (n, n), B (n, na), C (n,), G (n,): dynamics terms (EoM M q̈ + C + G = B a).
            a_min, a_max (na,): actuation bounds.
            qdd_T, qdd_A (n,): tracking target and avoiding acceleration.
            alpha, beta: the cost weights α > 0, β ≥ 0.
            W_a (na,): diagonal of the actuation weight.
            hard_rows: list of (row (n,), lower bound) for ∇h T_s q̈ ≥ lower (at most max_hard_rows).
            costs: further cost terms on q̈, each with ``hessian()`` (n, n) and ``gradient(H)`` (n,)
                (e.g. :class:`~drake_cable.control.null_space.NullSpaceCost`).
        """
        n = self.n
        H = self.H
        if self._dense_qq:
            H[:n, :n] = 0.0
            self._dense_qq = False
        H[self._diag, self._diag] = 1.0 + beta
        H[n:, n:] = np.diag(alpha * W_a)
        self.c[:n] = -(qdd_T + beta * qdd_A)
        for term in costs:
            Hk = term.hessian()
            H[:n, :n] += Hk
            self.c[:n] += term.gradient(Hk)
            self._dense_qq = True
        self.A_eq[:, :n] = M
        self.A_eq[:, n:] = -B
        self.b_eq[:] = -(C + G)
        self.lb[n:] = a_min
        self.ub[n:] = a_max
        self.active[:] = False
        self.A_in[:] = 0.0
        self.lb_in[:] = -np.inf
        for i, (row, lower) in enumerate(hard_rows):
            self.A_in[i, :n] = row
            self.lb_in[i] = lower
            self.active[i] = True
        self._program_stale = True

    def sync_program(self) -> MathematicalProgram:
        """Write the dense data into the program's bindings (in place) and return it."""
        if self._program_stale:
            self._cost.evaluator().UpdateCoefficients(self.H, self.c, 0.0, is_convex=True)
            self._eom.evaluator().UpdateCoefficients(self.A_eq, self.b_eq)
            self._bounds.evaluator().set_bounds(self.lb, self.ub)
            if self._hard is not None:
                self._hard.evaluator().UpdateCoefficients(self.A_in, self.lb_in, self.ub_in)
            self._program_stale = False
        return self.program

    def eom_residual(self, z: np.ndarray) -> float:
        """max |M q̈ − B a + C + G| of a solution [N or N·m]."""
        return float(np.max(np.abs(self.A_eq @ z - self.b_eq)))

    def bound_violation(self, z: np.ndarray) -> float:
        """Largest violation of the bounds and active hard rows by z (0 if none)."""
        v = max(0.0, float(np.max(self.lb - z)), float(np.max(z - self.ub)))
        if self.active.any():
            g = self.A_in[self.active] @ z
            v = max(v, float(np.max(self.lb_in[self.active] - g)))
        return v
