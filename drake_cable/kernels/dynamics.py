"""Compiled joint-space dynamics terms M(q), C(q, q̇)q̇ and G(q) of a cable robot's joint tree
(numba), from the joint world frames of :mod:`drake_cable.kernels.kinematics`.

All vectors are world-frame (W) components; every lever arm is a difference of nearby points
(a joint's child origin p_k, joint point o_k, a centre of mass), never a position from W's
origin, so bodies far from the origin (prismatic coordinates of metres) lose no digits. Joint k
(= coordinate k, model order) has the unit world axis a_k and joint point o_k [m]; its child
body has the origin p_k (= o_k for a revolute joint, o_k + a_k q_k for a prismatic one) and the
rotation R_k. With j its parent joint (none: the world, at rest), q̈ = 0 and r = p_k − p_j:

    ω_k = ω_j + a_k q̇_k·[revolute]                              [rad/s]
    α_k = α_j + ω_j × a_k q̇_k·[revolute]                        [rad/s²]
    v_k = v_j + ω_j × r + a_k q̇_k·[prismatic]                    [m/s]   (velocity of p_k)
    u_k = u_j + α_j × r + ω_j × (ω_j × r) + 2 ω_j × a_k q̇_k·[prismatic]   [m/s²] (its bias accel.)

A body of mass m [kg], world centre of mass c = p_k + R_k c_B and central inertia
I = R_k I_B R_kᵀ [kg·m²] (c_B, I_B in the body frame) has, with e = c − p_k, the bias
acceleration of its centre u_c = u_k + α_k × e + ω_k × (ω_k × e), hence the force f = m u_c [N]
and the moment about c, n = I α_k + ω_k × (I ω_k) [N·m] (Newton-Euler). The three terms (model
order; N·m in revolute rows, N in prismatic rows):

* **C(q, q̇)q̇** (recursive Newton-Euler with q̈ = 0, no gravity): the force F_k and moment N_k
  about p_k of every body moved by joint k, summed children first (a child's N_i + (p_i − p_k) × F_i);
  C_k = a_k · N_k (revolute, p_k = o_k) or a_k · F_k (prismatic).
* **M(q)** (composite rigid bodies): the bodies moved by joint k, combined into one of mass m_k,
  centre c_k and central inertia I_k (two bodies: m = m₁ + m₂, c = c₁ + (m₂/m)(c₂ − c₁),
  I = I₁ + I₂ + (m₁m₂/m)(|d|² 1 − d dᵀ), d = c₂ − c₁), moving with unit q̇_k have the momentum
  f = m_k a_k × (c_k − o_k) or m_k a_k, and the angular momentum about c_k, h = I_k a_k or 0;
  M[i, k] = M[k, i] = a_i · (h + (c_k − o_i) × f) (revolute i) or a_i · f (prismatic i) for every
  joint i on k's path to the world (i = k included), 0 for joints on other branches.
* **G(q)** = ∂U/∂q (the potential's gradient, = −Drake's generalized gravity forces), g the
  gravity vector [m/s²]: G_k = −a_k · (m_k (c_k − o_k) × g) (revolute) or −m_k a_k · g (prismatic).

Joints whose child is massless (inside a joint's stack) carry m = 0. Nothing is allocated in
:func:`dynamics_terms_into`; its scratch is one (n, :data:`WORK_COLUMNS`) array. Tests compare
M, C, G with Drake's ``CalcMassMatrix``, ``CalcBiasTerm`` and ``−CalcGravityGeneralizedForces``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: The robot's tables of :func:`dynamics_terms_into`, in order (``DynamicsTables.kernel_arguments``;
#: the control tick's bundle holds them, :data:`drake_cable.kernels.tick.TickStatic`).
DYNAMICS_ARGUMENTS = ["order", "parent", "revolute", "mass", "com", "inertia", "gravity"]

# Columns of the scratch array, per joint: ω, α, v, u (forward pass); F, N (backward pass);
# the composite body's mass, centre and central inertia (xx, yy, zz, xy, xz, yz).
_W, _AL, _VP, _UP, _F, _N, _MASS, _COM, _I = 0, 3, 6, 9, 12, 15, 18, 19, 22
#: Columns of the scratch array ``work`` of :func:`dynamics_terms_into`.
WORK_COLUMNS = 28


@njit(cache=True)
def dynamics_terms_into(order, parent, revolute, mass, com, inertia, gravity, R, p, a, o, v, work, M, C, G):
    """Write M (n, n), C (n,) = C(q, q̇)q̇ and G (n,) (model order, see the module docstring).

    Args:
        order, parent, revolute: the joint tree (``KinematicTree``: parents-first order, the
            joint carrying each parent body (−1: the world), revolute or prismatic).
        mass (n,) [kg], com (n, 3) [m], inertia (n, 3, 3) [kg·m²]: the child body of each joint
            (zero where it is massless): centre of mass and central inertia in the body frame.
        gravity: (3,) gravity vector in W [m/s²].
        R, p, a, o: the joints' child-body world rotations and positions, world axes and joint
            points at q (:func:`~drake_cable.kernels.kinematics.joint_kinematics_into`).
        v: (n,) q̇. work: (n, :data:`WORK_COLUMNS`) scratch (its contents do not matter).
    """
    n = v.shape[0]
    W = work
    g0, g1, g2 = gravity[0], gravity[1], gravity[2]
    # forward pass: ω, α, v, u per joint; each body's force, moment about p_k, mass properties
    for idx in range(n):
        k = order[idx]
        j = parent[k]
        X = W[k]
        qd = v[k]
        a0, a1, a2 = a[k, 0] * qd, a[k, 1] * qd, a[k, 2] * qd
        if j < 0:
            for r in range(12):
                X[r] = 0.0
            if revolute[k]:
                X[_W], X[_W + 1], X[_W + 2] = a0, a1, a2
            else:
                X[_VP], X[_VP + 1], X[_VP + 2] = a0, a1, a2
        else:
            P = W[j]
            w0, w1, w2 = P[_W], P[_W + 1], P[_W + 2]
            b0, b1, b2 = P[_AL], P[_AL + 1], P[_AL + 2]
            r0, r1, r2 = p[k, 0] - p[j, 0], p[k, 1] - p[j, 1], p[k, 2] - p[j, 2]
            x0, x1, x2 = w1 * r2 - w2 * r1, w2 * r0 - w0 * r2, w0 * r1 - w1 * r0  # ω_j × r
            X[_VP] = P[_VP] + x0
            X[_VP + 1] = P[_VP + 1] + x1
            X[_VP + 2] = P[_VP + 2] + x2
            X[_UP] = P[_UP] + b1 * r2 - b2 * r1 + w1 * x2 - w2 * x1
            X[_UP + 1] = P[_UP + 1] + b2 * r0 - b0 * r2 + w2 * x0 - w0 * x2
            X[_UP + 2] = P[_UP + 2] + b0 * r1 - b1 * r0 + w0 * x1 - w1 * x0
            y0, y1, y2 = w1 * a2 - w2 * a1, w2 * a0 - w0 * a2, w0 * a1 - w1 * a0  # ω_j × a_k q̇_k
            if revolute[k]:
                X[_W], X[_W + 1], X[_W + 2] = w0 + a0, w1 + a1, w2 + a2
                X[_AL], X[_AL + 1], X[_AL + 2] = b0 + y0, b1 + y1, b2 + y2
            else:
                X[_W], X[_W + 1], X[_W + 2] = w0, w1, w2
                X[_AL], X[_AL + 1], X[_AL + 2] = b0, b1, b2
                X[_VP] += a0
                X[_VP + 1] += a1
                X[_VP + 2] += a2
                X[_UP] += 2.0 * y0
                X[_UP + 1] += 2.0 * y1
                X[_UP + 2] += 2.0 * y2
        for r in range(_F, WORK_COLUMNS):
            X[r] = 0.0
        m = mass[k]
        if m == 0.0:
            continue
        # the body's centre c = p_k + e (e = R_k c_B) and central inertia I = R_k I_B R_kᵀ
        e0 = R[k, 0, 0] * com[k, 0] + R[k, 0, 1] * com[k, 1] + R[k, 0, 2] * com[k, 2]
        e1 = R[k, 1, 0] * com[k, 0] + R[k, 1, 1] * com[k, 1] + R[k, 1, 2] * com[k, 2]
        e2 = R[k, 2, 0] * com[k, 0] + R[k, 2, 1] * com[k, 1] + R[k, 2, 2] * com[k, 2]
        for s in range(6):
            r, c = (0, 1, 2, 0, 0, 1)[s], (0, 1, 2, 1, 2, 2)[s]
            acc = 0.0
            for x in range(3):
                acc += R[k, r, x] * (
                    inertia[k, x, 0] * R[k, c, 0]
                    + inertia[k, x, 1] * R[k, c, 1]
                    + inertia[k, x, 2] * R[k, c, 2]
                )
            X[_I + s] = acc
        X[_MASS] = m
        X[_COM], X[_COM + 1], X[_COM + 2] = p[k, 0] + e0, p[k, 1] + e1, p[k, 2] + e2
        Ixx, Iyy, Izz, Ixy, Ixz, Iyz = X[_I], X[_I + 1], X[_I + 2], X[_I + 3], X[_I + 4], X[_I + 5]
        w0, w1, w2 = X[_W], X[_W + 1], X[_W + 2]
        b0, b1, b2 = X[_AL], X[_AL + 1], X[_AL + 2]
        x0, x1, x2 = w1 * e2 - w2 * e1, w2 * e0 - w0 * e2, w0 * e1 - w1 * e0  # ω × e
        f0 = m * (X[_UP] + b1 * e2 - b2 * e1 + w1 * x2 - w2 * x1)
        f1 = m * (X[_UP + 1] + b2 * e0 - b0 * e2 + w2 * x0 - w0 * x2)
        f2 = m * (X[_UP + 2] + b0 * e1 - b1 * e0 + w0 * x1 - w1 * x0)
        h0 = Ixx * w0 + Ixy * w1 + Ixz * w2  # I ω
        h1 = Ixy * w0 + Iyy * w1 + Iyz * w2
        h2 = Ixz * w0 + Iyz * w1 + Izz * w2
        n0 = Ixx * b0 + Ixy * b1 + Ixz * b2 + w1 * h2 - w2 * h1
        n1 = Ixy * b0 + Iyy * b1 + Iyz * b2 + w2 * h0 - w0 * h2
        n2 = Ixz * b0 + Iyz * b1 + Izz * b2 + w0 * h1 - w1 * h0
        X[_F], X[_F + 1], X[_F + 2] = f0, f1, f2
        X[_N] = n0 + e1 * f2 - e2 * f1  # about p_k
        X[_N + 1] = n1 + e2 * f0 - e0 * f2
        X[_N + 2] = n2 + e0 * f1 - e1 * f0
    for i in range(n):
        for k in range(n):
            M[i, k] = 0.0
    # backward pass (children first): joint k's subtree is complete when k is reached
    for idx in range(n - 1, -1, -1):
        k = order[idx]
        X = W[k]
        ax0, ax1, ax2 = a[k, 0], a[k, 1], a[k, 2]
        m = X[_MASS]
        if revolute[k]:
            C[k] = ax0 * X[_N] + ax1 * X[_N + 1] + ax2 * X[_N + 2]
            d0, d1, d2 = m * (X[_COM] - o[k, 0]), m * (X[_COM + 1] - o[k, 1]), m * (X[_COM + 2] - o[k, 2])
            G[k] = -(ax0 * (d1 * g2 - d2 * g1) + ax1 * (d2 * g0 - d0 * g2) + ax2 * (d0 * g1 - d1 * g0))
        else:
            C[k] = ax0 * X[_F] + ax1 * X[_F + 1] + ax2 * X[_F + 2]
            G[k] = -m * (ax0 * g0 + ax1 * g1 + ax2 * g2)
        # column k of M: the composite's momentum (f, h about its centre) for unit q̇_k
        c0, c1, c2 = X[_COM], X[_COM + 1], X[_COM + 2]
        if revolute[k]:
            r0, r1, r2 = c0 - o[k, 0], c1 - o[k, 1], c2 - o[k, 2]
            f0, f1, f2 = m * (ax1 * r2 - ax2 * r1), m * (ax2 * r0 - ax0 * r2), m * (ax0 * r1 - ax1 * r0)
            h0 = X[_I] * ax0 + X[_I + 3] * ax1 + X[_I + 4] * ax2
            h1 = X[_I + 3] * ax0 + X[_I + 1] * ax1 + X[_I + 5] * ax2
            h2 = X[_I + 4] * ax0 + X[_I + 5] * ax1 + X[_I + 2] * ax2
        else:
            f0, f1, f2 = m * ax0, m * ax1, m * ax2
            h0, h1, h2 = 0.0, 0.0, 0.0
        i = k
        while i >= 0:
            if revolute[i]:
                r0, r1, r2 = c0 - o[i, 0], c1 - o[i, 1], c2 - o[i, 2]
                value = (
                    a[i, 0] * (h0 + r1 * f2 - r2 * f1)
                    + a[i, 1] * (h1 + r2 * f0 - r0 * f2)
                    + a[i, 2] * (h2 + r0 * f1 - r1 * f0)
                )
            else:
                value = a[i, 0] * f0 + a[i, 1] * f1 + a[i, 2] * f2
            M[i, k] = value
            M[k, i] = value
            i = parent[i]
        j = parent[k]
        if j < 0:
            continue
        # pass F, N (about p_j) and the composite body to the parent
        P = W[j]
        r0, r1, r2 = p[k, 0] - p[j, 0], p[k, 1] - p[j, 1], p[k, 2] - p[j, 2]
        F0, F1, F2 = X[_F], X[_F + 1], X[_F + 2]
        P[_F] += F0
        P[_F + 1] += F1
        P[_F + 2] += F2
        P[_N] += X[_N] + r1 * F2 - r2 * F1
        P[_N + 1] += X[_N + 1] + r2 * F0 - r0 * F2
        P[_N + 2] += X[_N + 2] + r0 * F1 - r1 * F0
        if m == 0.0:
            continue
        m1 = P[_MASS]
        total = m1 + m
        d0, d1, d2 = c0 - P[_COM], c1 - P[_COM + 1], c2 - P[_COM + 2]
        s = m / total
        P[_COM] += s * d0
        P[_COM + 1] += s * d1
        P[_COM + 2] += s * d2
        mu = m1 * s  # m₁m₂/m
        dd = d0 * d0 + d1 * d1 + d2 * d2
        P[_I] += X[_I] + mu * (dd - d0 * d0)
        P[_I + 1] += X[_I + 1] + mu * (dd - d1 * d1)
        P[_I + 2] += X[_I + 2] + mu * (dd - d2 * d2)
        P[_I + 3] += X[_I + 3] - mu * d0 * d1
        P[_I + 4] += X[_I + 4] - mu * d0 * d2
        P[_I + 5] += X[_I + 5] - mu * d1 * d2
        P[_MASS] = total


@njit(cache=True)
def dynamics_terms(order, parent, revolute, mass, com, inertia, gravity, R, p, a, o, v):
    """(M, C, G), see :func:`dynamics_terms_into` (allocates them and the scratch)."""
    n = v.shape[0]
    M = np.empty((n, n))
    C = np.empty(n)
    G = np.empty(n)
    work = np.empty((n, WORK_COLUMNS))
    dynamics_terms_into(order, parent, revolute, mass, com, inertia, gravity, R, p, a, o, v, work, M, C, G)
    return M, C, G
