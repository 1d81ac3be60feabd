"""Avoidance of low manipulability: the unilateral dexterity K(q) (TCST 2023, eq. for K,
after Kurtz & Hayward 1994).

    K(q) = (σ_min / σ_max) · √(m+1) · η_min / √(η_min² + 1)

with σ the singular values of L_c, the cable Jacobian restricted to the **cable-driven
coordinates** (those without a direct actuator: all of BMArm's, SpiderArm's platform q1-q6,
FASTKIT's platform q5-q7), and η_min the smallest entry of n̂ = n/‖n‖, n = (I − L_c L_c⁺) 1_m,
the all-ones vector projected onto null(L_cᵀ) (the cable-force null space; the paper writes
"the null space of L"). On the full L of a hybrid robot K would be identically 0 (SpiderArm) or
undefined (FASTKIT), because directly actuated columns of L are zero or square it off. When the
projection vanishes (no cable redundancy) K = 0. When dim null(L_cᵀ) > 1 (BMArm: 2) this single
projected vector is used, as in the paper and CASPR.

∇K is analytic: ∂L/∂q from :mod:`drake_cable.kernels.cable_derivatives`, then the perturbation
of the singular values, of the range projector and of η
(:func:`drake_cable.kernels.avoidance.dexterity_and_gradient`, one compiled call per tick with
∂L/∂q); a test checks it against central differences of K.
"""

import numpy as np

from drake_cable.config.controller import ManipulabilitySettings
from drake_cable.control.avoidance import AvoidanceTerm, hard_row_fields
from drake_cable.kernels import avoidance as kernels
from drake_cable.kernels.entry import WorkspaceEntry


def unilateral_dexterity(L_c: np.ndarray) -> float:
    """K of a cable Jacobian restricted to the cable-driven coordinates, (m, n_c)."""
    return float(kernels.unilateral_dexterity(np.ascontiguousarray(L_c, dtype=float)))


class ManipulabilityAvoidance(AvoidanceTerm):
    """h(q) = K(q); see the module docstring."""

    name = "manipulability"
    diagnostic_h = "manipulability"

    def __init__(self, robot, settings: ManipulabilitySettings, period: float, form: str = "paper"):
        self.form = form  # "paper" or "caspr" (see drake_cable.control.avoidance)
        self.robot = robot
        self.settings = settings
        self.period = period
        self.columns = np.asarray(robot.cable_driven_coordinates, dtype=np.int64)
        if robot.m == 0 or len(self.columns) == 0:
            raise ValueError(
                f"manipulability: {robot.name} has no cables or no cable-driven coordinates, so K(q) is "
                "undefined; disable controller.manipulability"
            )
        t = robot.cable_tables.kernel
        tree = robot.kinematic_tree.kernel
        self.kernel_data = kernels.ManipulabilityData(
            t.point_kind,
            t.point_group,
            t.slot_next,
            t.slot_F,
            t.slot_axis,
            t.slot_radius,
            t.group_on_path,
            tree.revolute,
            tree.ancestor_or_self,
            t.segment_start,
            t.segment_end,
            t.segment_cable,
            self.columns,
            # ∂L/∂q_j vanishes for a joint on no cable's path: ∇K's other rows are left at 0
            t.path_joints,
            float(settings.k1),
            float(period),
            form == "caspr",
            *hard_row_fields(settings),
            np.zeros((robot.m, len(self.columns))),
        )
        self._kernel = WorkspaceEntry(kernels.manipulability)  # no numba dispatch per tick
        self._into = WorkspaceEntry(kernels.manipulability_into)

    def value(self, L: np.ndarray) -> float:
        """K from a full (m, n) cable Jacobian."""
        return float(kernels.dexterity_value(np.ascontiguousarray(L, dtype=float), self.columns))

    def value_and_gradient(self, terms) -> tuple[float, np.ndarray]:
        """K and the analytic ∇K at the tick's state (∂L/∂q from the tick's points and Jacobians)."""
        K, grad, _ = self._kernel(terms.buffers, terms.v, self.kernel_data, terms.buffers, terms.v, True)
        return float(K), grad

    def evaluate_into(self, terms, need_gradient: bool, slots, i: int) -> None:
        """K, weight 1, hard row, ∇K (only if ``need_gradient`` or a hard row is configured,
        else zeros) and q̈_a into slot ``i``."""
        self._into(
            terms.buffers, terms.v, self.kernel_data, terms.buffers, terms.v, bool(need_gradient), slots, i
        )
