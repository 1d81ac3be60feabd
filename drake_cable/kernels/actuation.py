"""The cable force system's output in one compiled call: the generalized force −Lᵀf + Aτ in
Drake's velocity order from the plant state (Drake order) and a = [f; τ] (model order).

It runs at every integrator stage, so the robot's tables and the scratch arrays come in one
bundle (:data:`ActuationData`) and nothing is allocated; the arithmetic is that of
:func:`drake_cable.kernels.cables.cable_generalized_forces_at`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from drake_cable.kernels.cables import (
    ROUTING_ARGUMENTS,
    cable_geometry_into,
    cable_wrenches_into,
    project_wrenches_into,
)
from drake_cable.kernels.kinematics import JOINT_ARGUMENTS, body_poses_into, joint_kinematics_into
from drake_cable.kernels.structs import define_struct, use_constructor

#: The cable force system's bundle: model → Drake indices (q_index, v_index), the Drake
#: velocities of the direct actuators, m, whether cables act on this port (``with_cables``),
#: the joint tree (``KinematicTree.kernel_arguments``), the joints on some cable's path
#: parents-first (``path_order``: the others move no attachment, so their kinematics are
#: skipped), the cable routing (group_joint,
#: group_on_path, ``CableTables.geometry_arguments`` without m), and scratch.
ACTUATION_FIELDS = [
    "q_index",
    "v_index",
    "actuated_v",
    "m",
    "with_cables",
    *JOINT_ARGUMENTS,
    "path_order",
    "group_joint",
    "group_on_path",
    *ROUTING_ARGUMENTS,
    "q",
    "R",
    "p",
    "a",
    "o",
    "X",
    "P",
    "u",
    "seg_len",
    "lengths",
    "W",
    "tau",
]
ActuationDataType, ActuationData = define_struct("ActuationData", ACTUATION_FIELDS, __name__)


@njit(cache=True)
def _new_actuation_data(*fields):
    """A ActuationData from Python (see :func:`~drake_cable.kernels.structs.use_constructor`)."""
    return ActuationData(*fields)


use_constructor(ActuationData, _new_actuation_data)


@njit(cache=True)
def applied_generalized_forces(d, x, a, out):
    """Write the (nv,) generalized force into ``out`` and return whether it is finite.

    −Lᵀf if ``d.with_cables`` (model coordinate i is Drake position q_index[i] and velocity
    v_index[i]; f ≤ 0 and NaN apply nothing), plus the finite efforts τ_k on Drake velocities
    actuated_v[k]."""
    for i in range(out.shape[0]):
        out[i] = 0.0
    m = d.m
    if d.with_cables:
        q = d.q
        for i in range(d.q_index.shape[0]):
            q[i] = x[d.q_index[i]]
        joint_kinematics_into(q, d.path_order, d.parent, d.frame, d.axis, d.kind, d.R, d.p, d.a, d.o)
        body_poses_into(d.R, d.p, d.group_joint, d.X)
        cable_geometry_into(
            d.X,
            d.point_group,
            d.point_local,
            d.point_fixed,
            d.pulley_slot,
            d.pulley_next,
            d.pulley_F,
            d.pulley_axis,
            d.pulley_R,
            d.pulley_cable,
            d.seg_start,
            d.seg_end,
            d.seg_cable,
            d.P,
            d.u,
            d.seg_len,
            d.lengths,
        )
        cable_wrenches_into(d.P, d.u, d.point_group, d.seg_start, d.seg_end, d.seg_cable, a[:m], d.X, d.W)
        project_wrenches_into(d.W, d.X, d.group_on_path, d.a, d.o, d.kind, d.tau)
        for i in range(d.v_index.shape[0]):
            out[d.v_index[i]] += d.tau[i]
    for k in range(d.actuated_v.shape[0]):
        if np.isfinite(a[m + k]):
            out[d.actuated_v[k]] += a[m + k]
    for i in range(out.shape[0]):
        if not np.isfinite(out[i]):
            return False
    return True
