"""CableRobot: reference values, Jacobians against finite differences, dynamics terms."""

import numpy as np
import pytest

from tests.conftest import ROBOT_NAMES

REFERENCE = {
    "bmarm": ([0.2565, 0.2507, 0.2564, 0.2506, 0.4517, 0.4853], [0, 0.59527, 0.00089]),
    "spiderarm": (
        [1.8726, 1.4463, 1.5670, 1.2603, 1.3984, 1.6253, 1.7329, 1.7741],
        [2.0, 1.1, 1.14],
    ),
    "fastkit_planar": ([1.7322, 1.4547, 1.7322, 1.4547], [1.5, 0, 1.75]),
}
DIMENSIONS = {"bmarm": (4, 6, 0, 3), "spiderarm": (12, 8, 6, 6), "fastkit_planar": (7, 4, 4, 3)}


def all_robots(robots, branching):
    return list(robots.values()) + [branching]


def random_q(robot, rng, scale=0.15):
    return robot.q_initial + scale * rng.uniform(-1, 1, robot.n)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_reference_lengths_and_tip(robots, name):
    robot = robots[name]
    lengths, tip = REFERENCE[name]
    assert (robot.n, robot.m, robot.p, robot.r) == DIMENSIONS[name]
    np.testing.assert_allclose(robot.cable_lengths(robot.q_initial), lengths, atol=1e-4)
    np.testing.assert_allclose(robot.operational_coordinates(robot.q_initial)[:3], tip, atol=1e-4)


def test_spiderarm_tip_orientation(robots):
    robot = robots["spiderarm"]
    terms = robot.tick_terms(robot.q_initial, np.zeros(robot.n))
    rz = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # Rz(-pi/2)
    np.testing.assert_allclose(terms.R, rz, atol=1e-4)
    np.testing.assert_allclose(terms.x[3:], [0, 0, -np.pi / 2], atol=1e-4)


def test_cable_jacobian_matches_central_differences(robots, branching):
    rng = np.random.default_rng(1)
    h = 1e-6
    for robot in all_robots(robots, branching):
        for _ in range(3):
            q = random_q(robot, rng)
            L = robot.cable_jacobian(q)
            fd = np.column_stack(
                [
                    (robot.cable_lengths(q + h * e) - robot.cable_lengths(q - h * e)) / (2 * h)
                    for e in np.eye(robot.n)
                ]
            )
            scale = np.abs(fd).max()
            assert np.abs(L - fd).max() <= 1e-6 * scale, robot.name


def test_branching_model_has_multisegment_cable_and_permutation(branching):
    assert not branching.info.identity
    assert len(branching.cable_tables.segment_cable) == 7  # 1 + 4 + 1 + 1 segments
    # "routed" passes hub, arm_b (twice) and ends at a world point: it depends on hub and arm_b.
    L = branching.cable_jacobian(branching.q_initial)
    names = branching.coordinate_names
    assert abs(L[1, names.index("hub.Rz")]) > 1e-3 and abs(L[1, names.index("arm_b.Ry")]) > 1e-3
    assert np.all(L[1, :3] == 0.0)  # arm_a's coordinates do not move the routed cable


def _rotation(robot, q):
    return robot.tick_terms(q, np.zeros(robot.n), link_segments=False).R


def test_operational_jacobian_and_bias_match_finite_differences(robots, branching):
    rng = np.random.default_rng(2)
    h = 1e-6
    for robot in all_robots(robots, branching):
        q = random_q(robot, rng)
        v = rng.uniform(-0.5, 0.5, robot.n)
        J = robot.operational_jacobian(q)
        pos_rows = 3 if robot.r == 6 else robot.r
        fd = np.column_stack(
            [
                (robot.operational_coordinates(q + h * e) - robot.operational_coordinates(q - h * e))[
                    :pos_rows
                ]
                / (2 * h)
                for e in np.eye(robot.n)
            ]
        )
        np.testing.assert_allclose(J[:pos_rows], fd, atol=1e-7, err_msg=robot.name)
        if robot.r == 6:  # angular rows: world angular velocity from dR/dq
            R = _rotation(robot, q)
            for i, e in enumerate(np.eye(robot.n)):
                dR = (_rotation(robot, q + h * e) - _rotation(robot, q - h * e)) / (2 * h)
                W = dR @ R.T
                omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
                np.testing.assert_allclose(J[3:, i], omega, atol=1e-7)
        # J̇ q̇ = d/dt (J(q(t))) q̇ along q(t) = q + t q̇.
        Jdot = (robot.operational_jacobian(q + h * v) - robot.operational_jacobian(q - h * v)) / (2 * h)
        np.testing.assert_allclose(robot.operational_bias(q, v), Jdot @ v, atol=1e-6, err_msg=robot.name)


def test_mass_matrix_symmetric_positive_definite(robots, branching):
    rng = np.random.default_rng(3)
    for robot in all_robots(robots, branching):
        for _ in range(3):
            M = robot.mass_matrix(random_q(robot, rng))
            np.testing.assert_allclose(M, M.T, atol=1e-12)
            assert np.linalg.eigvalsh(M)[0] > 0


def test_dynamics_terms_in_model_order_match_energies(robots, branching):
    """KE = ½ vᵀ M v and G = ∂PE/∂q, with the plant's own energies: checks the order mapping."""
    rng = np.random.default_rng(4)
    h = 1e-6
    for robot in all_robots(robots, branching):
        plant, info = robot.plant, robot.info
        ctx = plant.CreateDefaultContext()
        q = random_q(robot, rng)
        v = rng.uniform(-1, 1, robot.n)
        plant.SetPositions(ctx, info.to_drake_q(q))
        plant.SetVelocities(ctx, info.to_drake_v(v))
        assert plant.CalcKineticEnergy(ctx) == pytest.approx(0.5 * v @ robot.mass_matrix(q) @ v, rel=1e-10)

        def potential(qq):
            plant.SetPositions(ctx, info.to_drake_q(qq))
            return plant.CalcPotentialEnergy(ctx)

        dV = np.array([(potential(q + h * e) - potential(q - h * e)) / (2 * h) for e in np.eye(robot.n)])
        np.testing.assert_allclose(robot.gravity(q), dV, atol=1e-6 * max(1.0, np.abs(dV).max()))


def test_bias_is_quadratic_in_velocity(robots, branching):
    rng = np.random.default_rng(5)
    for robot in all_robots(robots, branching):
        q = random_q(robot, rng)
        v = rng.uniform(-1, 1, robot.n)
        np.testing.assert_allclose(robot.bias(q, np.zeros(robot.n)), 0.0, atol=1e-12)
        np.testing.assert_allclose(robot.bias(q, 2 * v), 4 * robot.bias(q, v), rtol=1e-9, atol=1e-12)


def test_actuation_matrix_and_bounds(robots, branching):
    for robot in all_robots(robots, branching):
        q = robot.q_initial
        B = robot.actuation_matrix(q)
        assert B.shape == (robot.n, robot.m + robot.p)
        np.testing.assert_array_equal(B[:, : robot.m], -robot.cable_jacobian(q).T)
        A = B[:, robot.m :]
        assert np.array_equal(np.flatnonzero(A.sum(axis=1)), robot.actuated_coordinates)
        a_min, a_max = robot.actuation_bounds()
        assert a_min.shape == a_max.shape == (robot.m + robot.p,)
        assert np.all(a_min <= a_max)
    hybrid = robots["spiderarm"].actuation_bounds()
    assert np.all(np.isinf(hybrid[1][8:])) and np.all(hybrid[0][:8] == 1.0)
    assert np.array_equal(branching.actuation_bounds()[1][4:], [5.0])


def test_tick_terms_agree_with_single_calls(robots, branching):
    rng = np.random.default_rng(6)
    for robot in all_robots(robots, branching):
        q = random_q(robot, rng)
        v = rng.uniform(-1, 1, robot.n)
        t = robot.tick_terms(q, v)
        np.testing.assert_allclose(t.M, robot.mass_matrix(q), atol=1e-12)
        np.testing.assert_allclose(t.C, robot.bias(q, v), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(t.G, robot.gravity(q), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(t.B, robot.actuation_matrix(q), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(t.x, robot.operational_coordinates(q), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(t.J, robot.operational_jacobian(q), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(t.Jdot_v, robot.operational_bias(q, v), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(t.lengths, robot.cable_lengths(q), rtol=1e-9, atol=1e-12)
        assert t.link_segments.shape == (len(robot.link_segment_bodies), 2, 3)


def test_link_segments_of_spiderarm_at_q_initial(robots):
    robot = robots["spiderarm"]
    seg = robot.link_segments(robot.q_initial)
    origins = [
        (1.445, 1.0005, 0.9025),
        (1.445, 1.0005, 1.2435),
        (1.445, 1.1203, 1.2235),
        (1.700, 1.0278, 1.2235),
        (1.9245, 1.0208, 1.2235),
        (1.9245, 1.100, 1.1805),
        (1.9675, 1.100, 1.140),
    ]
    np.testing.assert_allclose(seg[:, 0], origins, atol=1e-4)


def test_bad_state_shapes_raise(robots):
    robot = robots["bmarm"]
    with pytest.raises(ValueError, match=r"q must have shape \(4,\)"):
        robot.cable_lengths(np.zeros(3))
    with pytest.raises(ValueError, match="v must have shape"):
        robot.bias(np.zeros(4), np.zeros(5))


def test_cable_jacobian_derivative_matches_central_differences(robots, branching):
    rng = np.random.default_rng(9)
    h = 1e-6
    for robot in all_robots(robots, branching):
        q = random_q(robot, rng, 0.1)
        D = robot.cable_jacobian_derivative(robot.tick_terms(q, np.zeros(robot.n)))
        fd = np.array(
            [
                (robot.cable_jacobian(q + h * e) - robot.cable_jacobian(q - h * e)) / (2 * h)
                for e in np.eye(robot.n)
            ]
        )
        assert np.abs(D - fd).max() < 1e-8 * max(1.0, np.abs(fd).max()), robot.name


def test_the_tick_uses_the_compiled_dynamics_where_they_cover_the_robot(robots, branching, monkeypatch):
    """M, C, G of a tick come from the compiled kernel, written into the workspace's own arrays
    (no Drake call); a robot the coverage check refuses keeps Drake's terms, with the reason."""
    import drake_cable as dc
    import drake_cable.model.robot as robot_module

    rng = np.random.default_rng(9)
    for robot in all_robots(robots, branching):
        assert robot.dynamics_problem is None, robot.name
        terms = robot.tick_workspace()
        arrays = (terms.M, terms.C, terms.G)
        for _ in range(3):
            q, v = random_q(robot, rng), rng.uniform(-1, 1, robot.n)
            robot.update_tick_terms(terms, q, v)
            assert all(a is b for a, b in zip((terms.M, terms.C, terms.G), arrays))
            np.testing.assert_allclose(terms.M, robot.mass_matrix(q), rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(terms.C, robot.bias(q, v), rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(terms.G, robot.gravity(q), rtol=1e-12, atol=1e-12)
    monkeypatch.setattr(robot_module, "dynamics_coverage", lambda *args: "not covered (test)")
    refused = dc.load_robot("bmarm")
    assert refused.dynamics_problem == "not covered (test)"
    q, v = random_q(refused, rng), rng.uniform(-1, 1, refused.n)
    t = refused.tick_workspace()
    buffer_M = t.M
    refused.update_tick_terms(t, q, v)
    assert t.M is buffer_M  # Drake's values, copied into the workspace's own array
    np.testing.assert_array_equal(t.M, refused.mass_matrix(q))
    np.testing.assert_array_equal(t.C, refused.bias(q, v))
    np.testing.assert_array_equal(t.G, refused.gravity(q))
