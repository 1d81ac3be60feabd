"""The base swivel pulley (CASPR's ``base_rotating_pulley``): leaving point and wrapped arc.

Fixed point F (world), entry/swivel axis v (unit), radius R, and the next attachment B. The
pulley plane contains v and B; its centre is C = F + R·e with e the unit component of B − F
perpendicular to v; the cable leaves the pulley tangentially at
A = C + ρ²(B − C) − ρ√(1 − ρ²)·(n̂ × (B − C)), ρ = R/|B − C|, n̂ = unit(v × (B − F)); the wrapped
arc is R·θ_A with θ_A the angle from F − C to A − C. The segment used for the Jacobian and for
interference is A → B, and ∂l/∂q = u_ABᵀ J_B exactly (the arc and the motion of A cancel to
first order).

The geometry is undefined when B lies on the swivel axis or inside the pulley (|B − C| ≤ R):
then NaN is returned (the model loader refuses such a pulley at ``q_initial``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def pulley_exit_point(F, a, R, B):
    """(A_x, A_y, A_z, arc) of one pulley, in world [m]; NaN where undefined.

    Works in the pulley plane with basis (−e, v) centred on C: B sits at (R − |d⊥|, d·v) and the
    leaving point at angle θ_A = atan2(d·v, R − |d⊥|) − acos(R/|B − C|) (mod 2π) from F, the
    same point as the closed form in the module docstring.
    """
    d0, d1, d2 = B[0] - F[0], B[1] - F[1], B[2] - F[2]
    s = d0 * a[0] + d1 * a[1] + d2 * a[2]
    p0, p1, p2 = d0 - s * a[0], d1 - s * a[1], d2 - s * a[2]
    r_perp = math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
    xb = R - r_perp
    dist = math.sqrt(xb * xb + s * s)
    if r_perp == 0.0 or dist <= R:
        return np.nan, np.nan, np.nan, np.nan
    theta = math.atan2(s, xb) - math.acos(R / dist)
    if theta < 0.0:
        theta += 2.0 * math.pi
    c1 = R * (1.0 - math.cos(theta)) / r_perp
    c2 = R * math.sin(theta)
    return F[0] + c1 * p0 + c2 * a[0], F[1] + c1 * p1 + c2 * a[1], F[2] + c1 * p2 + c2 * a[2], R * theta


@njit(cache=True)
def pulley_exit_jacobian(F, a, R, B):
    """(3, 3) ∂A/∂B of a swivel pulley's leaving point, by central differences (h = 1e-6 m)."""
    J = np.empty((3, 3))
    h = 1e-6
    Bh = np.empty(3)  # B ± h e_k, one perturbed copy reused
    for k in range(3):
        for r in range(3):
            Bh[r] = B[r]
        Bh[k] = B[k] + h
        p0, p1, p2, _ = pulley_exit_point(F, a, R, Bh)
        Bh[k] = B[k] - h
        m0, m1, m2, _ = pulley_exit_point(F, a, R, Bh)
        J[0, k] = (p0 - m0) / (2.0 * h)
        J[1, k] = (p1 - m1) / (2.0 * h)
        J[2, k] = (p2 - m2) / (2.0 * h)
    return J


def pulley_clearance(F, axis, radius: float, B) -> tuple[float, float]:
    """(distance of B from the swivel axis, |B − C| − R) [m]: the geometry is defined when both
    are positive."""
    d = np.asarray(B, dtype=float) - np.asarray(F, dtype=float)
    s = float(d @ axis)
    r_perp = float(np.linalg.norm(d - s * np.asarray(axis)))
    return r_perp, math.hypot(radius - r_perp, s) - radius
