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
    """(3, 3) ∂A/∂B of a swivel pulley's leaving point, analytic; NaN where undefined.

    With d = B − F, s = d·a, p = d − s a, r = |p|, e = p/r and θ, c₁ = R(1 − cos θ)/r as in
    :func:`pulley_exit_point`, A = F + c₁ p + R sin θ a, so

        ∂A/∂B = c₁ (I − a aᵀ − e eᵀ) + (R sin θ e + R cos θ a) ∂θ/∂B,
        ∂θ/∂B = (x_B/ρ² − k s) aᵀ + (s/ρ² + k x_B) eᵀ,

    with x_B = R − r, ρ² = x_B² + s² = |B − C|² and k = R / (ρ² √(ρ² − R²)) (the derivative
    of acos(R/ρ)). It agrees with Richardson-extrapolated central differences of
    :func:`pulley_exit_point` to 1e-9 relative (tested); plain central differences with
    h = 1e-6 m are off by up to 2.5e-8."""
    J = np.empty((3, 3))
    d0, d1, d2 = B[0] - F[0], B[1] - F[1], B[2] - F[2]
    s = d0 * a[0] + d1 * a[1] + d2 * a[2]
    p0, p1, p2 = d0 - s * a[0], d1 - s * a[1], d2 - s * a[2]
    r = math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
    xb = R - r
    rho2 = xb * xb + s * s
    if r == 0.0 or math.sqrt(rho2) <= R:
        J[:] = np.nan
        return J
    theta = math.atan2(s, xb) - math.acos(R / math.sqrt(rho2))
    sin_t, cos_t = math.sin(theta), math.cos(theta)
    c1 = R * (1.0 - cos_t) / r
    e = (p0 / r, p1 / r, p2 / r)
    k = R / (rho2 * math.sqrt(rho2 - R * R))
    dtheta_a = xb / rho2 - k * s  # ∂θ/∂B = dtheta_a aᵀ + dtheta_e eᵀ
    dtheta_e = s / rho2 + k * xb
    for i in range(3):
        w = R * sin_t * e[i] + R * cos_t * a[i]  # ∂A/∂θ
        for j in range(3):
            J[i, j] = c1 * ((1.0 if i == j else 0.0) - a[i] * a[j] - e[i] * e[j]) + w * (
                dtheta_a * a[j] + dtheta_e * e[j]
            )
    return J


def pulley_clearance(F, axis, radius: float, B) -> tuple[float, float]:
    """(distance of B from the swivel axis, |B − C| − R) [m]: the geometry is defined when both
    are positive."""
    d = np.asarray(B, dtype=float) - np.asarray(F, dtype=float)
    s = float(d @ axis)
    r_perp = float(np.linalg.norm(d - s * np.asarray(axis)))
    return r_perp, math.hypot(radius - r_perp, s) - radius
