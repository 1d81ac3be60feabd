"""Rigid-body mass properties: which inertias are valid, and the inertia of welded bodies.

Validity is Drake's rule (``RotationalInertia::CouldBePhysicallyValid``, which
``SpatialInertia::MakeFromCentralInertia`` enforces), so that a model accepted here always
builds: with principal moments I₁ ≤ I₂ ≤ I₃ about the centre of mass and the tolerance
ε = 10·eps·max(1 kg·m², tr(I)/2) (eps the double-precision machine epsilon),

    I₁ ≥ −ε   (no negative moment)   and   I₁ + I₂ + ε ≥ I₃   (the triangle inequality).

So point masses (I = 0), thin rods (0, I, I) and other bodies with zero moments are valid, a
body with only the moment about one axis (0, 0, I) is not (it cannot exist: a flat body in
the x-y plane has Ixx + Iyy = Izz). A massless body must have zero inertia. Nothing here
touches Drake.
"""

from __future__ import annotations

import numpy as np

_PRECISION = 10.0 * np.finfo(float).eps


def principal_moments(inertia: np.ndarray) -> np.ndarray:
    """Sorted principal moments (3,) of a symmetric 3×3 inertia [kg·m²] (the diagonal itself
    when the products are zero, as Drake does)."""
    I = np.asarray(inertia, dtype=float)
    if I[0, 1] == 0.0 and I[0, 2] == 0.0 and I[1, 2] == 0.0:
        return np.sort(np.diag(I))
    return np.linalg.eigvalsh(I)


def inertia_problem(mass: float, inertia: np.ndarray) -> str | None:
    """What is wrong with a body's central inertia (3×3, kg·m²), or None if Drake accepts it."""
    I = np.asarray(inertia, dtype=float)
    if mass == 0.0:
        if np.any(I != 0.0):
            return "a body with zero mass must have zero inertia"
        return None
    p = principal_moments(I)
    eps = _PRECISION * max(1.0, 0.5 * float(np.trace(I)))
    moments = np.array2string(p, precision=6)
    if p[0] < -eps:
        return f"a principal moment is negative (principal moments {moments} kg m^2)"
    if p[0] + p[1] + eps < p[2]:
        return (
            f"violates the triangle inequality of principal moments ({p[0]:.6g} + {p[1]:.6g} < "
            f"{p[2]:.6g}); a body with only the moment about one axis does not exist: give all "
            "three (a flat body in the x-y plane has Ixx + Iyy = Izz)"
        )
    return None


def combine(
    mass_a: float,
    com_a: np.ndarray,
    inertia_a: np.ndarray,
    mass_b: float,
    com_b: np.ndarray,
    inertia_b: np.ndarray,
) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, centre of mass and central inertia of two bodies welded together, all expressed
    in one frame (centres of mass from its origin [m], inertias about each centre [kg·m²])."""
    mass = mass_a + mass_b
    if mass == 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    com = (mass_a * np.asarray(com_a) + mass_b * np.asarray(com_b)) / mass
    inertia = np.asarray(inertia_a, dtype=float) + np.asarray(inertia_b, dtype=float)
    for m_k, c_k in ((mass_a, com_a), (mass_b, com_b)):
        d = np.asarray(c_k, dtype=float) - com
        inertia = inertia + m_k * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def re_express(inertia: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """I_A = R_AB · I_B · R_ABᵀ: an inertia given in frame B expressed in frame A."""
    R = np.asarray(rotation, dtype=float)
    return R @ np.asarray(inertia, dtype=float) @ R.T
