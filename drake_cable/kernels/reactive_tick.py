"""The reactive controller's tick up to the QP solve, in one compiled call.

:func:`prepare_tick` runs, on the law's own arrays (:data:`TickPlan`): the inputs' finiteness
check and the model terms (:func:`~drake_cable.kernels.tick.tick_kinematics`), the tracking
target (:func:`~drake_cable.kernels.tracking.track`), each avoidance function into its slot
(interference, joint limits, manipulability, the order of
:attr:`~drake_cable.control.reactive.ReactiveLaw.avoidances`; an absent one is passed as None
and its branch is compiled out), the slots stacked into hard rows, q̈_A and diagnostics
(:func:`~drake_cable.kernels.avoidance.stack_avoidance`) and the QP's arrays
(:func:`~drake_cable.kernels.qp.assemble`). Every step is the function the separate calls used,
in the same order, so the arithmetic is theirs; what the single call saves is the Python
between them (measured: about 35 µs of a SpiderArm tick's ~75 µs inside a run, when these
were eight calls).
"""

from __future__ import annotations

from numba import njit

from drake_cable.kernels.avoidance import (
    interference_into,
    joint_limits_into,
    manipulability_into,
    stack_avoidance,
)
from drake_cable.kernels.qp import all_finite3, assemble
from drake_cable.kernels.structs import define_struct, use_constructor
from drake_cable.kernels.tick import tick_kinematics
from drake_cable.kernels.tracking import track

#: Status codes of :func:`prepare_tick`.
PREPARED, NONFINITE_INPUT, UNDEFINED_GEOMETRY = 0, 1, 2

#: The law's arrays for :func:`prepare_tick`: its copies of the inputs (q, q̇, the reference
#: [x_d; ẋ_d; ẍ_d], the null-space gains d), the rotation the tracking reads (the tick's R_op,
#: or the identity for spaces without orientation), the actuation bounds and weight W_a, q̈_A
#: (n,), the diagnostics vector it fills and the fresh one it starts from, the indices there of
#: ‖e_p‖, ‖e_o‖ and the number of hard rows, T_s and the avoidance form (``caspr``).
TICK_PLAN_FIELDS = [
    "q",
    "v",
    "reference",
    "d",
    "R",
    "a_min",
    "a_max",
    "W_a",
    "qdd_A",
    "diag",
    "fresh_diag",
    "diag_tracking",
    "diag_orientation",
    "diag_hard_rows",
    "period",
    "caspr",
]
TickPlanType, TickPlan = define_struct("TickPlan", TICK_PLAN_FIELDS, __name__)


@njit(cache=True)
def _new_tick_plan(*fields):
    """A TickPlan from Python (see :func:`~drake_cable.kernels.structs.use_constructor`)."""
    return TickPlan(*fields)


use_constructor(TickPlan, _new_tick_plan)


@njit(cache=True)
def prepare_tick(plan, st, tb, td, itf, lim, man, slots, qa, kinematics, alpha, beta):
    """One tick up to the solve. Returns (status, number of hard rows): ``PREPARED``,
    ``NONFINITE_INPUT`` or ``UNDEFINED_GEOMETRY`` (then nothing after the check is written).

    Args:
        plan: :data:`TickPlan`; st, tb: the robot's :data:`~drake_cable.kernels.tick.TickStatic`
            and the workspace's :data:`~drake_cable.kernels.tick.TickBuffers`; td: the tracking
            bundle; itf, lim, man: the interference, joint-limit and manipulability bundles, or
            None; slots: :data:`~drake_cable.kernels.avoidance.AvoidanceSlots`, one per bundle
            given; qa: the QP's :data:`~drake_cable.kernels.qp.QPArrays`.
        kinematics: check the inputs and compute the model terms here; False where the caller
            did (M, C, G from Drake's plant, written into ``tb``).
        alpha, beta: the cost weights α > 0, β ≥ 0.
    """
    diag = plan.diag
    for i in range(diag.shape[0]):
        diag[i] = plan.fresh_diag[i]
    q, v = plan.q, plan.v
    if kinematics:
        if not all_finite3(q, v, plan.reference):
            return NONFINITE_INPUT, 0
        if not tick_kinematics(st, tb, q, v):
            return UNDEFINED_GEOMETRY, 0
    err_p, err_o = track(td, tb.x, plan.R, tb.J, tb.Jdot_v, v, plan.reference, plan.d)
    diag[plan.diag_tracking] = err_p
    diag[plan.diag_orientation] = err_o
    # With β = 0 the avoiding accelerations do not enter the cost: their gradients are only
    # needed for hard rows (each function decides).
    need_gradient = beta > 0.0
    count = 0
    if itf is not None:
        interference_into(itf, tb, v, need_gradient, slots, count)
        count += 1
    if lim is not None:
        joint_limits_into(lim, q, v, slots, count)
        count += 1
    if man is not None:
        manipulability_into(man, tb, v, need_gradient, slots, count)
        count += 1
    k = stack_avoidance(slots, count, v, plan.period, plan.caspr, qa.hard_A, qa.hard_lower, plan.qdd_A, diag)
    diag[plan.diag_hard_rows] = k
    assemble(
        qa, tb.M, tb.B, tb.C, tb.G, plan.a_min, plan.a_max, td.qdd_T, plan.qdd_A, alpha, beta, plan.W_a, k
    )
    return PREPARED, k
