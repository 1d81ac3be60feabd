"""Scene geometry (drake_cable.visualization.scene) against the plant and the cable model."""

import numpy as np
import pytest

from drake_cable.visualization.scene import robot_geometry, robot_layout, scene_bounds
from tests.conftest import ROBOT_NAMES


def all_robots(robots, branching):
    return {**robots, "branching": branching}


def random_poses(robot, k, seed=0):
    rng = np.random.default_rng(seed)
    return robot.q_initial + 0.15 * rng.standard_normal((k, robot.n))


@pytest.mark.parametrize("name", [*ROBOT_NAMES, "branching"])
def test_geometry_matches_the_plant(name, robots, branching):
    robot = all_robots(robots, branching)[name]
    layout = robot_layout(robot)
    Q = random_poses(robot, 3)
    g = robot_geometry(robot, layout, Q)
    assert g.frames == 3
    plant, ctx = robot.plant, robot.context
    for f, q in enumerate(Q):
        terms = robot.tick_terms(q, np.zeros(robot.n))
        np.testing.assert_allclose(g.cable_segments[f], terms.cable_segments, atol=1e-12)
        np.testing.assert_allclose(g.link_segments[f], terms.link_segments, atol=1e-12)
        np.testing.assert_allclose(g.op_point[f], robot.operational_point(q), atol=1e-12)
        robot.set_state(q)
        for b, body in enumerate(layout.body_names):
            X = plant.GetBodyByName(body).EvalPoseInWorld(ctx)
            np.testing.assert_allclose(g.body_origins[f, b], X.translation(), atol=1e-12, err_msg=body)
            if body == layout.operational_body:
                np.testing.assert_allclose(g.op_rotation[f], X.rotation().matrix(), atol=1e-12)
        # Every attachment on a body is where the model file puts it.
        k = 0
        for cable in robot.spec.cables:
            for a in cable.route:
                if a.kind == "body":
                    X = plant.GetBodyByName(a.body).EvalPoseInWorld(ctx)
                    np.testing.assert_allclose(g.attachments[f, k], X @ a.point, atol=1e-12)
                    k += 1
        assert k == g.attachments.shape[1]
        # A skeleton line ends at the joint point of a body whose parent is a body.
        with_parent = np.flatnonzero(layout.body_parent >= 0)
        np.testing.assert_allclose(g.skeleton[f, :, 0], g.body_origins[f, layout.body_parent[with_parent]])


@pytest.mark.parametrize("name", ["spiderarm", "branching"])
def test_pulley_wheels_hold_the_cable(name, robots, branching):
    robot = all_robots(robots, branching)[name]
    layout = robot_layout(robot)
    assert layout.pulleys
    Q = random_poses(robot, 4, seed=1)
    g = robot_geometry(robot, layout, Q)
    for f, q in enumerate(Q):
        lengths = robot.cable_lengths(q)
        for i, p in enumerate(layout.pulleys):
            segs = g.cable_segments[f, layout.segment_cable == p.cable]
            A, B = segs[0]
            C, u, w = g.pulley_centre[f, i], g.pulley_u[f, i], g.pulley_w[f, i]
            assert np.linalg.norm(p.point - C) == pytest.approx(p.radius, abs=1e-12)  # F on the wheel
            np.testing.assert_allclose(C + p.radius * u, p.point, atol=1e-12)  # φ = 0 is F
            assert np.linalg.norm(A - C) == pytest.approx(p.radius, abs=1e-12)  # A on the wheel
            assert abs(np.cross(u, w) @ (B - C)) < 1e-12  # the wheel's plane holds B
            wrap = g.pulley_wrap[f, i]
            end = C + p.radius * (np.cos(wrap) * u + np.sin(wrap) * w)
            np.testing.assert_allclose(end, A, atol=1e-12)  # φ = θ_A is A
            straight = np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1).sum()
            assert lengths[p.cable] - straight == pytest.approx(p.radius * wrap, abs=1e-9)  # the arc


def test_layout_counts_points_and_bounds(branching):
    layout = robot_layout(branching)
    routes = [a for c in branching.spec.cables for a in c.route]
    assert len(layout.world_points) == sum(a.kind in ("world", "pulley") for a in routes)
    assert len(layout.attachment_cable) == sum(a.kind == "body" for a in routes)
    assert layout.cable_names == tuple(branching.cable_names)
    a_min, a_max = branching.actuation_bounds()
    np.testing.assert_array_equal(layout.tension_max, a_max[: branching.m])
    g = robot_geometry(branching, layout, branching.q_initial)
    lo, hi = scene_bounds(layout, g)
    pts = np.concatenate([g.cable_segments.reshape(-1, 3), layout.world_points])
    assert np.all(pts >= lo - 1e-12) and np.all(pts <= hi + 1e-12)


def test_many_frames_equal_one_at_a_time(robots):
    robot = robots["spiderarm"]
    layout = robot_layout(robot)
    Q = random_poses(robot, 3, seed=2)
    g = robot_geometry(robot, layout, Q)
    for f, q in enumerate(Q):
        one = robot_geometry(robot, layout, q)
        for key, value in vars(one).items():
            np.testing.assert_array_equal(getattr(g.frame(f), key), value, err_msg=key)


def test_wrong_pose_size_is_an_error(robots):
    robot = robots["bmarm"]
    with pytest.raises(ValueError, match="4 entries"):
        robot_geometry(robot, robot_layout(robot), np.zeros(3))
