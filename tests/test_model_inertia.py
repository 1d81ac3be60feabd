"""Inertia rules: the loader accepts exactly what Drake's SpatialInertia accepts; welded bodies
combine as Drake's spatial inertias do."""

import numpy as np
import pytest
from pydrake.multibody.tree import RotationalInertia, SpatialInertia

from drake_cable.model.inertia import combine, inertia_problem, principal_moments, re_express
from drake_cable.rotations import rpy_to_rotation

EPS = np.finfo(float).eps


def drake_accepts(mass, I) -> bool:
    rot = RotationalInertia(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])
    try:
        SpatialInertia.MakeFromCentralInertia(mass, [0.1, -0.2, 0.3], rot)
    except Exception:
        return False
    return True


def diag(*moments):
    return np.diag(np.array(moments, dtype=float))


CASES = {
    "point mass": (2.0, diag(0, 0, 0)),
    "thin rod": (0.5, diag(0.0, 0.0005, 0.0005)),
    "disc": (1.0, diag(0.25, 0.25, 0.5)),
    "planar, only Izz": (1.0, diag(0, 0, 0.3)),
    "triangle, just inside": (1.0, diag(1, 1, 2 + 1e-15)),
    "triangle, just outside": (1.0, diag(1, 1, 2 + 1e-13)),
    "small negative moment (rounding)": (1.0, diag(-1e-17, 0.5, 0.5)),
    "negative moment": (1.0, diag(-1e-3, 0.5, 0.5)),
    "tiny body, triangle violated": (1e-3, diag(1e-8, 1e-8, 3e-8)),
    "box": (3.0, diag(0.02, 0.03, 0.04)),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_rule_is_drakes(name):
    mass, I = CASES[name]
    assert (inertia_problem(mass, I) is None) == drake_accepts(mass, I), name


def test_rotated_inertias_are_judged_as_drake_does():
    rng = np.random.default_rng(0)
    for _ in range(200):
        p = np.sort(rng.uniform(0, 1, 3))
        # well inside, on the boundary, or clearly outside it (never within rounding of its edge)
        p[2] = p[0] + p[1] + rng.choice([-1e-3 * rng.uniform(), 0.0, 5e-17, 1e-12, 1e-3 * rng.uniform()])
        if rng.uniform() < 0.3:
            p[0] = 0.0
            p[2] = p[1]
        R = rpy_to_rotation(rng.uniform(-3, 3, 3))
        I = re_express(np.diag(p), R)
        I = 0.5 * (I + I.T)
        assert (inertia_problem(1.0, I) is None) == drake_accepts(1.0, I), p


def test_massless_bodies_need_zero_inertia():
    assert inertia_problem(0.0, np.zeros((3, 3))) is None
    assert "zero mass" in inertia_problem(0.0, diag(1e-6, 1e-6, 1e-6))


def test_messages_name_the_problem():
    assert "triangle inequality" in inertia_problem(1.0, diag(0, 0, 0.3))
    assert "Ixx + Iyy = Izz" in inertia_problem(1.0, diag(0, 0, 0.3))
    assert "negative" in inertia_problem(1.0, diag(-1, 1, 1))


def test_principal_moments_of_a_diagonal_inertia_are_its_sorted_diagonal():
    np.testing.assert_array_equal(principal_moments(diag(3, 1, 2)), [1, 2, 3])


def test_combine_matches_drakes_composite_spatial_inertia():
    rng = np.random.default_rng(1)
    R = rpy_to_rotation([0.2, -0.3, 0.9])
    Ia = re_express(diag(0.1, 0.2, 0.25), R)
    Ib = diag(0.01, 0.02, 0.025)
    ca, cb = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
    mass, com, inertia = combine(2.0, ca, Ia, 0.5, cb, Ib)
    drake = SpatialInertia.MakeFromCentralInertia(
        2.0, ca, RotationalInertia(Ia[0, 0], Ia[1, 1], Ia[2, 2], Ia[0, 1], Ia[0, 2], Ia[1, 2])
    )
    drake += SpatialInertia.MakeFromCentralInertia(
        0.5, cb, RotationalInertia(Ib[0, 0], Ib[1, 1], Ib[2, 2], Ib[0, 1], Ib[0, 2], Ib[1, 2])
    )
    assert mass == pytest.approx(drake.get_mass())
    np.testing.assert_allclose(com, drake.get_com(), atol=1e-14)
    central = drake.Shift(drake.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
    np.testing.assert_allclose(inertia, central, atol=1e-14)
    assert inertia_problem(mass, inertia) is None
