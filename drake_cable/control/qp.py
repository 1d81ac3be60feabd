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
backends that take them directly (see :mod:`drake_cable.control.solvers`), daqp's stacked form
among them. One compiled call (:func:`drake_cable.kernels.qp.assemble`) writes them all.
"""

from __future__ import annotations

import numpy as np
from pydrake.solvers import MathematicalProgram

from drake_cable.kernels.qp import QPArrays, assemble, eom_residual, solution_check


class ReactiveQP:
    """The reactive QP of one robot: sizes fixed at construction, data updated per tick.

    Attributes (dense data, valid after :meth:`update`):
        H (nz, nz), c (nz,): cost. A_eq (n, nz), b_eq (n,): EoM rows. lb, ub (nz,): bounds.
        A_in (k, nz), lb_in, ub_in (k,): hard rows (k = max_hard_rows); active: (k,) bool.
        hard_A (k, n), hard_lower (k,): where the tick writes its hard rows before :meth:`update`.
        n_active: the number of hard rows imposed. ``daqp_arrays()``: daqp's (H, f, A, upper,
        lower, sense) of the current data (views).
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
        self.hard_A = np.zeros((max_hard_rows, n))
        self.hard_lower = np.zeros(max_hard_rows)
        self.n_active = 0
        # daqp: bounds of z, then the n EoM equalities, then the active hard rows
        self._A_daqp = np.zeros((n + max_hard_rows, nz))
        self._upper = np.zeros(nz + n + max_hard_rows)
        self._lower = np.zeros(nz + n + max_hard_rows)
        self._sense = np.zeros(nz + n + max_hard_rows, dtype=np.int32)
        self._arrays = QPArrays(
            self.H,
            self.c,
            self.A_eq,
            self.b_eq,
            self.lb,
            self.ub,
            self.A_in,
            self.lb_in,
            self.ub_in,
            self.active,
            self.hard_A,
            self.hard_lower,
            self._A_daqp,
            self._upper,
            self._lower,
            self._sense,
        )
        self._dense_qq = False  # the q̈ block holds off-diagonal entries from cost terms
        self._daqp_views = {}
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
        self, *, M, B, C, G, a_min, a_max, qdd_T, qdd_A, alpha, beta, W_a, hard_rows=None, costs=()
    ) -> None:
        """Write one tick's data.

        Args:
            M (n, n), B (n, na), C (n,), G (n,): dynamics terms (EoM M q̈ + C + G = B a).
            a_min, a_max (na,): actuation bounds.
            qdd_T, qdd_A (n,): tracking target and avoiding acceleration.
            alpha, beta: the cost weights α > 0, β ≥ 0.
            W_a (na,): diagonal of the actuation weight.
            hard_rows: list of (row (n,), lower bound) for ∇h T_s q̈ ≥ lower (at most
                max_hard_rows); None: the first ``n_active`` rows already in ``hard_A``,
                ``hard_lower``.
            costs: further cost terms on q̈, each with ``hessian()`` (n, n) and ``gradient(H)`` (n,)
                (e.g. :class:`~drake_cable.control.null_space.NullSpaceCost`).
        """
        if hard_rows is not None:
            for i, (row, lower) in enumerate(hard_rows):
                self.hard_A[i] = row
                self.hard_lower[i] = lower
            self.n_active = len(hard_rows)
        self.begin_assembly()
        assemble(
            self._arrays,
            M,
            B,
            C,
            G,
            a_min,
            a_max,
            qdd_T,
            qdd_A,
            float(alpha),
            float(beta),
            W_a,
            self.n_active,
        )
        self.finish_assembly(self.n_active, costs)

    @property
    def arrays(self):
        """The compiled bundle of this QP's arrays (:data:`drake_cable.kernels.qp.QPArrays`):
        what :func:`drake_cable.kernels.qp.assemble` writes."""
        return self._arrays

    def begin_assembly(self) -> None:
        """Before the arrays are assembled in place (:func:`drake_cable.kernels.qp.assemble`,
        which writes only the diagonal of the q̈ block of H): clear that block where the last
        tick's cost terms filled it."""
        if self._dense_qq:
            self.H[: self.n, : self.n] = 0.0
            self._dense_qq = False

    def finish_assembly(self, n_active: int, costs=()) -> None:
        """After the arrays were assembled with ``n_active`` hard rows: the cost terms' Hessians
        and gradients added to the q̈ block (see :meth:`update`), the program marked stale."""
        self.n_active = int(n_active)
        n = self.n
        for term in costs:  # after the paper's H and c, in the same order as before
            Hk = term.hessian()
            self.H[:n, :n] += Hk
            self.c[:n] += term.gradient(Hk)
            self._dense_qq = True
        self._program_stale = True

    def daqp_arrays(self):
        """(H, f, A, upper, lower, sense) for ``daqp.solve``: simple bounds of z first, then the
        EoM rows (sense 5, equalities) and the active hard rows; infinities clipped to 1e30."""
        arrays = self._daqp_views.get(self.n_active)
        if arrays is None:  # views of the stacked arrays, one set per number of active rows
            rows = self.n + self.n_active
            size = self.nz + rows
            arrays = (
                self.H,
                self.c,
                self._A_daqp[:rows],
                self._upper[:size],
                self._lower[:size],
                self._sense[:size],
            )
            self._daqp_views[self.n_active] = arrays
        return arrays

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
        return float(eom_residual(self.A_eq, self.b_eq, z))

    def check_solution(self, z: np.ndarray) -> tuple[bool, float]:
        """(every entry of z finite, :meth:`eom_residual` of z) in one call."""
        return solution_check(self.A_eq, self.b_eq, z)

    def bound_violation(self, z: np.ndarray) -> float:
        """Largest violation of the bounds and active hard rows by z (0 if none)."""
        v = max(0.0, float(np.max(self.lb - z)), float(np.max(z - self.ub)))
        if self.active.any():
            g = self.A_in[self.active] @ z
            v = max(v, float(np.max(self.lb_in[self.active] - g)))
        return v
