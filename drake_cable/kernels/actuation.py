"""The cable force system's output in one compiled call: the generalized force −Lᵀf + Aτ in
Drake's velocity order from the plant state (Drake order) and a = [f; τ] (model order)."""

from __future__ import annotations

import numpy as np
from numba import njit

from drake_cable.kernels.cables import cable_generalized_forces_at


@njit(cache=True)
def applied_generalized_forces(
    x, q_index, v_index, actuated_v, m, a, with_cables, tree, group_joint, group_on_path, tables, out
):
    """Write the (nv,) generalized force into ``out`` and return whether it is finite.

    −Lᵀf if ``with_cables`` (model coordinate i is Drake position q_index[i] and velocity
    v_index[i]; f ≤ 0 and NaN apply nothing), plus the finite efforts τ_k on Drake velocities
    actuated_v[k]. ``tree`` is ``KinematicTree.kernel_arguments``, ``tables``
    ``CableTables.geometry_arguments``."""
    for i in range(out.shape[0]):
        out[i] = 0.0
    if with_cables:
        q = np.empty(q_index.shape[0])
        for i in range(q_index.shape[0]):
            q[i] = x[q_index[i]]
        cable = cable_generalized_forces_at(q, tree, group_joint, group_on_path, tables, a[:m])
        for i in range(v_index.shape[0]):
            out[v_index[i]] += cable[i]
    for k in range(actuated_v.shape[0]):
        if np.isfinite(a[m + k]):
            out[actuated_v[k]] += a[m + k]
    for i in range(out.shape[0]):
        if not np.isfinite(out[i]):
            return False
    return True
