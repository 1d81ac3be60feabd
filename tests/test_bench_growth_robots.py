"""The synthetic chains of ``bench growth``: the requested n and m, written as a model file that
loads, a start pose that tensions within bounds hold, groups of four that cancel at equal tension."""

import numpy as np
import pytest

from drake_cable.bench.growth_robots import F_MAX, F_MIN, growth_model, minimum_cables, write_growth_model
from drake_cable.errors import DrakeCableError
from drake_cable.model.robot import load_robot
from drake_cable.model.statics import minimum_norm_actuation


@pytest.mark.parametrize("n, m", [(3, 4), (3, 76), (6, 8), (24, 32)])
def test_the_chain_loads_with_n_joints_and_m_cables_and_its_start_is_held(tmp_path, n, m):
    robot = load_robot(write_growth_model(n, m, tmp_path))
    assert (robot.n, robot.m, robot.p) == (n, m, 0)
    q0 = robot.q_initial
    assert np.linalg.matrix_rank(robot.operational_jacobian(q0)) == 3  # the tip moves in 3-D
    a = minimum_norm_actuation(robot, q0)
    assert a is not None
    assert np.all(a >= F_MIN - 1e-6) and np.all(a <= F_MAX + 1e-6)
    np.testing.assert_allclose(robot.actuation_matrix(q0) @ a, robot.gravity(q0), atol=1e-6)


def test_a_group_of_four_at_equal_tension_puts_no_force_on_the_chain(tmp_path):
    robot = load_robot(write_growth_model(6, 16, tmp_path))
    B = robot.actuation_matrix(robot.q_initial)
    np.testing.assert_allclose(B @ np.ones(robot.m), 0.0, atol=1e-8)  # anchors written to 1e-9 m
    assert np.abs(B).max() > 0.01
    assert np.linalg.matrix_rank(B) == 6


def test_the_groups_hold_every_third_link_from_the_tip_first():
    model = growth_model(7, 16)
    links = [c["route"][1]["body"] for c in model["cables"][::4]]
    assert links == ["link7", "link4", "link1", "link7"]
    anchors = [tuple(c["route"][0]["world"]) for c in model["cables"]]
    assert len(set(anchors)) == len(anchors)  # no two cables coincide


@pytest.mark.parametrize(
    "n, m, word", [(2, 8, "n must be"), (6, 6, "multiple of 4"), (24, 28, "at least 32")]
)
def test_sizes_it_cannot_hold_are_refused_by_name(n, m, word):
    with pytest.raises(DrakeCableError, match=word):
        growth_model(n, m)
    assert minimum_cables(24) == 32
